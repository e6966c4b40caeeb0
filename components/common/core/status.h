#pragma once

#include <mutex>
#include <string>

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

 private:
  mutable std::mutex mutex_;
  Snapshot current_;
};

}  // namespace ralc::common
