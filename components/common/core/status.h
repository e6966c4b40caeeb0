#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>

namespace ralc::common {

// Life-cycle state of a component process, as its heartbeat reports it.
enum class ComponentState { kStarting, kActive, kStopping, kStopped };

// Health of a component. kFatal asks a launcher to restart the process.
enum class Severity { kOk, kWarn, kError, kFatal };

const char* ToString(ComponentState state);
const char* ToString(Severity severity);

// The health a component reports in its heartbeat: set from any thread, read by the heartbeat.
class HealthReport {
 public:
  struct Snapshot {
    Severity severity = Severity::kOk;
    std::string message;
  };

  void Set(Severity severity, std::string message);
  Snapshot Get() const;

  // Received messages refused (bad data: NaN, sizes, enums, stamps; or a handler that threw), for the
  // heartbeat: how many in all and the latest, "TOPIC: reason". Returns the new count.
  std::uint64_t Rejected(std::string_view topic, const std::string& reason);
  struct Rejections {
    std::uint64_t count = 0;
    std::string last;
  };
  Rejections rejections() const;

 private:
  mutable std::mutex mutex_;
  Snapshot current_;
  Rejections rejections_;
};

}  // namespace ralc::common
