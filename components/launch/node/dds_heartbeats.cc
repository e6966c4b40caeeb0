#include "components/launch/node/dds_heartbeats.h"

#include <limits>

#include "components/common/dds/status_conversion.h"

namespace ralc::launch {

DdsHeartbeatSource::DdsHeartbeatSource(dds::Participant& participant)
    : sub_(std::make_unique<dds::Subscriber<ralc_msgs::ComponentStatus>>(
          participant, common::topics::kStatus, [this](const ralc_msgs::ComponentStatus& m) { OnStatus(m); })) {}

void DdsHeartbeatSource::OnStatus(const ralc_msgs::ComponentStatus& msg) {
  Heartbeat hb;
  hb.state = dds::FromMsg(msg.state());
  hb.severity = dds::FromMsg(msg.severity());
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

std::optional<Heartbeat> DdsHeartbeatSource::LatestNamed(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<Heartbeat> latest;
  for (auto it = latest_.lower_bound({name, std::numeric_limits<int>::min()});
       it != latest_.end() && it->first.first == name; ++it) {
    if (!latest || it->second.received_ns > latest->received_ns) latest = it->second;
  }
  return latest;
}

std::vector<std::pair<std::string, int>> DdsHeartbeatSource::Seen() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::pair<std::string, int>> seen;
  for (const auto& [key, hb] : latest_) seen.push_back(key);
  return seen;
}

void DdsHeartbeatSource::Close() { sub_.reset(); }

}  // namespace ralc::launch
