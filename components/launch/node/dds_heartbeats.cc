#include "components/launch/node/dds_heartbeats.h"

namespace ralc::launch {

namespace {

common::ComponentState FromMsg(ralc_msgs::ComponentState s) {
  switch (s) {
    case ralc_msgs::COMPONENT_STARTING: return common::ComponentState::kStarting;
    case ralc_msgs::COMPONENT_ACTIVE: return common::ComponentState::kActive;
    case ralc_msgs::COMPONENT_STOPPING: return common::ComponentState::kStopping;
    case ralc_msgs::COMPONENT_STOPPED: return common::ComponentState::kStopped;
  }
  return common::ComponentState::kStarting;
}

common::Severity FromMsg(ralc_msgs::Severity s) {
  switch (s) {
    case ralc_msgs::SEVERITY_OK: return common::Severity::kOk;
    case ralc_msgs::SEVERITY_WARN: return common::Severity::kWarn;
    case ralc_msgs::SEVERITY_ERROR: return common::Severity::kError;
    case ralc_msgs::SEVERITY_FATAL: return common::Severity::kFatal;
  }
  return common::Severity::kOk;
}

}  // namespace

DdsHeartbeatSource::DdsHeartbeatSource(dds::Participant& participant)
    : sub_(std::make_unique<dds::Subscriber<ralc_msgs::ComponentStatus>>(
          participant, common::topics::kStatus, [this](const ralc_msgs::ComponentStatus& m) { OnStatus(m); })) {}

void DdsHeartbeatSource::OnStatus(const ralc_msgs::ComponentStatus& msg) {
  Heartbeat hb;
  hb.state = FromMsg(msg.state());
  hb.severity = FromMsg(msg.severity());
  hb.message = msg.message();
  hb.received_ns = clock_.Now();
  std::lock_guard<std::mutex> lock(mutex_);
  latest_[{msg.name(), static_cast<int>(msg.pid())}] = std::move(hb);
}

std::optional<Heartbeat> DdsHeartbeatSource::Latest(const std::string& name, int pid) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = latest_.find({name, pid});
  if (it == latest_.end()) return std::nullopt;
  return it->second;
}

}  // namespace ralc::launch
