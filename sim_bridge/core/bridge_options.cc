#include "sim_bridge/core/bridge_options.h"

#include "sim_bridge/core/floor_plan.h"

namespace ralc::sim {

using common::config::Range;
using common::config::Violation;

const common::config::Schema<LockstepOptions>& LockstepOptions::Schema() {
  static const auto schema =
      common::config::Schema<LockstepOptions>()
          .Field("enabled", &LockstepOptions::enabled, "advance only when every component acknowledged the tick")
          .Field("components", &LockstepOptions::components, "components that must acknowledge each tick")
          .Field("warn_after_s", &LockstepOptions::warn_after_s, "warn when acks are missing this long (wall)",
                 Range<double>{0.1, 3600.0})
          .Check([](const LockstepOptions& o) -> std::optional<Violation> {
            if (o.enabled && o.components.empty())
              return Violation{"components", "lockstep needs at least one component"};
            return std::nullopt;
          });
  return schema;
}

const common::config::Schema<BridgeOptions>& BridgeOptions::Schema() {
  static const auto schema =
      common::config::Schema<BridgeOptions>()
          .Field("plan", &BridgeOptions::plan, "built-in plan (home, office, two_rooms) or a .yaml / .json floor plan")
          .Field("real_time_factor", &BridgeOptions::real_time_factor,
                 "free running: sim seconds per wall second (0: as fast as possible)", Range<double>{0.0, 100000.0})
          .Field("max_sim_time_s", &BridgeOptions::max_sim_time_s,
                 "stop after this much sim time from the start (sim.start_time_s; 0: never)", Range<double>{0.0, 1e9})
          .Field("ground_truth_csv", &BridgeOptions::ground_truth_csv,
                 "write every ground-truth pose here (stamp_ns,x,y,yaw; docs/evaluation.md)")
          .Field("ground_truth_append", &BridgeOptions::ground_truth_append,
                 "append to ground_truth_csv (a resumed run's), the header only into a new or empty file")
          .Field("report_json", &BridgeOptions::report_json,
                 "write sim time, wall time, collisions, dock and plan here when the process ends")
          .Nested("lockstep", &BridgeOptions::lockstep, LockstepOptions::Schema(), "lockstep protocol")
          .Nested("sim", &BridgeOptions::sim, SimOptions::Schema(), "the simulated world and sensors");
  return schema;
}

void BridgeOptions::ValidateInputs(const BridgeOptions& options) {
  const FloorPlan plan = LoadPlan(options.plan, DefaultPlansDir());
  const Simulator check(plan, options.sim);
  (void)check;
}

}  // namespace ralc::sim
