#include "components/common/core/status.h"

namespace ralc::common {

const char* ToString(ComponentState state) {
  switch (state) {
    case ComponentState::kStarting: return "starting";
    case ComponentState::kActive: return "active";
    case ComponentState::kStopping: return "stopping";
    case ComponentState::kStopped: return "stopped";
  }
  return "unknown";
}

const char* ToString(Severity severity) {
  switch (severity) {
    case Severity::kOk: return "ok";
    case Severity::kWarn: return "warn";
    case Severity::kError: return "error";
    case Severity::kFatal: return "fatal";
  }
  return "unknown";
}

void HealthReport::Set(Severity severity, std::string message) {
  std::lock_guard<std::mutex> lock(mutex_);
  current_.severity = severity;
  current_.message = std::move(message);
}

HealthReport::Snapshot HealthReport::Get() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return current_;
}

std::uint64_t HealthReport::Rejected(std::string_view topic, const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  rejections_.last = std::string(topic) + ": " + reason;
  return ++rejections_.count;
}

HealthReport::Rejections HealthReport::rejections() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return rejections_;
}

}  // namespace ralc::common
