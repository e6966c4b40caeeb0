#pragma once

// `ralc node list`: the components of a domain from their heartbeats (system/status, 1 Hz of wall time).
// One row per name and host; a new pid under the same name and host is a restart (a launcher restarted it).

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace ralc::monitor {

struct HeartbeatSample {
  std::string name;
  std::string host;
  std::uint32_t pid = 0;
  std::string state;     // starting, active, stopping, stopped
  std::string severity;  // ok, warn, error, fatal
  std::string message;
  double uptime_s = 0;
  std::uint64_t rejected = 0;  // received samples refused as bad data (ComponentStatus.rejected_messages)
  std::string last_rejected;
  std::int64_t received_ns = 0;  // the tool's steady clock
};

struct NodeRow {
  HeartbeatSample last;
  int restarts = 0;     // pid changes seen while watching
  bool silent = false;  // no heartbeat for longer than the silence bound at the time of the query
};

class NodeTable {
 public:
  // `silent_after_s`: a node whose last heartbeat is older is shown as silent.
  explicit NodeTable(double silent_after_s = 3.0) : silent_after_s_(silent_after_s) {}
  void Add(const HeartbeatSample& h);
  // Sorted by name, then host.
  std::vector<NodeRow> Rows(std::int64_t now_ns) const;

 private:
  double silent_after_s_;
  std::map<std::pair<std::string, std::string>, NodeRow> rows_;
};

}  // namespace ralc::monitor
