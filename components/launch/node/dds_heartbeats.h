#pragma once

// Feeds the launcher with the heartbeats (system/status) of the processes it started.

#include <map>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "components/common/dds/pubsub.h"
#include "components/launch/core/launcher.h"

namespace ralc::launch {

class DdsHeartbeatSource : public HeartbeatSource {
 public:
  explicit DdsHeartbeatSource(dds::Participant& participant);
  std::optional<Heartbeat> Latest(const std::string& name, int pid) const override;
  std::optional<Heartbeat> LatestNamed(const std::string& name) const override;
  // Every process (name, pid) a heartbeat came from so far.
  std::vector<std::pair<std::string, int>> Seen() const;
  // Deletes the reader (before the participant goes): no heartbeat arrives after it; what came stays.
  void Close();

 private:
  void OnStatus(const ralc_msgs::ComponentStatus& msg);

  common::MonotonicClock clock_;
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int>, Heartbeat> latest_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ComponentStatus>> sub_;
};

}  // namespace ralc::launch
