#pragma once

// Options of the sim_bridge component (deploy/config/sim_bridge*.yaml): which plan, how time runs, and the
// simulator itself.

#include <string>
#include <vector>

#include "components/common/core/config.h"
#include "sim_bridge/core/simulator.h"

namespace ralc::sim {

struct LockstepOptions {
  bool enabled = false;
  std::vector<std::string> components;  // heartbeat names of the components that must acknowledge each tick
  double warn_after_s = 5.0;            // wall seconds without all acks before warning (and marking health)

  static const common::config::Schema<LockstepOptions>& Schema();
};

struct BridgeOptions {
  std::string plan = "home";         // built-in plan name, or a map_server .yaml / HouseExpo .json file
  double real_time_factor = 1.0;     // free running: sim seconds per wall second (0: as fast as possible)
  double max_sim_time_s = 0.0;       // stop (exit 0) after this much sim time from the start (0: never)
  std::string ground_truth_csv;      // every ground-truth pose (stamp_ns,x,y,yaw) to this file ("": not written)
  bool ground_truth_append = false;  // append to ground_truth_csv (a resumed run's), the header only if new
  std::string report_json;           // sim time, wall time, collisions, dock, plan when the process ends
  LockstepOptions lockstep;
  SimOptions sim;

  static const common::config::Schema<BridgeOptions>& Schema();
  // Loads the plan and builds the world once, so that a missing or malformed plan or a blocked dock is
  // reported before anything starts (and by --check-config).
  static void ValidateInputs(const BridgeOptions& options);
};

}  // namespace ralc::sim
