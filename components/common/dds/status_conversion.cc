#include "components/common/dds/status_conversion.h"

namespace ralc::dds {

ralc_msgs::ComponentState ToMsg(common::ComponentState state) {
  switch (state) {
    case common::ComponentState::kStarting: return ralc_msgs::COMPONENT_STARTING;
    case common::ComponentState::kActive: return ralc_msgs::COMPONENT_ACTIVE;
    case common::ComponentState::kStopping: return ralc_msgs::COMPONENT_STOPPING;
    case common::ComponentState::kStopped: return ralc_msgs::COMPONENT_STOPPED;
  }
  return ralc_msgs::COMPONENT_STARTING;
}

ralc_msgs::Severity ToMsg(common::Severity severity) {
  switch (severity) {
    case common::Severity::kOk: return ralc_msgs::SEVERITY_OK;
    case common::Severity::kWarn: return ralc_msgs::SEVERITY_WARN;
    case common::Severity::kError: return ralc_msgs::SEVERITY_ERROR;
    case common::Severity::kFatal: return ralc_msgs::SEVERITY_FATAL;
  }
  return ralc_msgs::SEVERITY_OK;
}

common::ComponentState FromMsg(ralc_msgs::ComponentState state) {
  switch (state) {
    case ralc_msgs::COMPONENT_STARTING: return common::ComponentState::kStarting;
    case ralc_msgs::COMPONENT_ACTIVE: return common::ComponentState::kActive;
    case ralc_msgs::COMPONENT_STOPPING: return common::ComponentState::kStopping;
    case ralc_msgs::COMPONENT_STOPPED: return common::ComponentState::kStopped;
  }
  return common::ComponentState::kStarting;
}

common::Severity FromMsg(ralc_msgs::Severity severity) {
  switch (severity) {
    case ralc_msgs::SEVERITY_OK: return common::Severity::kOk;
    case ralc_msgs::SEVERITY_WARN: return common::Severity::kWarn;
    case ralc_msgs::SEVERITY_ERROR: return common::Severity::kError;
    case ralc_msgs::SEVERITY_FATAL: return common::Severity::kFatal;
  }
  return common::Severity::kOk;
}

}  // namespace ralc::dds
