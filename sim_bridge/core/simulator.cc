#include "sim_bridge/core/simulator.h"

#include <cmath>
#include <cstdio>

#include "components/common/core/errors.h"

namespace ralc::sim {

using common::config::Range;
using common::config::Violation;

const common::config::Schema<SimOptions>& SimOptions::Schema() {
  static const auto schema =
      common::config::Schema<SimOptions>()
          .Field("seed", &SimOptions::seed, "seed of every random stream (noise, landmarks)")
          .Field("tick_s", &SimOptions::tick_s, "simulated time per tick", Range<double>{0.001, 1.0})
          .Field("substeps", &SimOptions::substeps, "physics steps per tick", Range<int>{1, 1000})
          .Field("cmd_timeout_s", &SimOptions::cmd_timeout_s, "stop when no command for this long (sim time)",
                 Range<double>{0.01, 3600.0})
          .Field("dock", &SimOptions::dock, "dock pose [x, y, yaw] in the map frame ([]: far from walls)")
          .Field("ground_truth_rate_hz", &SimOptions::ground_truth_rate_hz, "ground-truth pose rate",
                 Range<double>{0.1, 1000.0})
          .Field("start_time_s", &SimOptions::start_time_s,
                 "the clock's first reading (a resumed run goes on from the end of the earlier one)",
                 Range<double>{0.0, 1e8})
          .Nested("robot", &SimOptions::robot, RobotOptions::Schema(), "robot body and drive")
          .Nested("depth", &SimOptions::depth, DepthOptions::Schema(), "depth camera")
          .Nested("wheels", &SimOptions::wheels, WheelOptions::Schema(), "wheel encoders")
          .Nested("imu", &SimOptions::imu, ImuOptions::Schema(), "IMU")
          .Nested("features", &SimOptions::features, FeatureOptions::Schema(), "visual landmarks and camera")
          .Check([](const SimOptions& o) -> std::optional<Violation> {
            if (!o.dock.empty() && o.dock.size() != 3) return Violation{"dock", "expected [] or [x, y, yaw]"};
            const double sub_hz = o.substeps / o.tick_s;
            for (const auto& [key, hz] : {std::pair<const char*, double>{"depth.rate_hz", o.depth.rate_hz},
                                          {"wheels.rate_hz", o.wheels.rate_hz},
                                          {"imu.rate_hz", o.imu.rate_hz},
                                          {"features.rate_hz", o.features.rate_hz},
                                          {"ground_truth_rate_hz", o.ground_truth_rate_hz}}) {
              if (hz > sub_hz + 1e-9) {
                char rate[32];
                std::snprintf(rate, sizeof(rate), "%g", sub_hz);
                return Violation{key, std::string("faster than the physics substep rate (") + rate +
                                          " Hz): raise substeps or lower the rate"};
              }
            }
            return std::nullopt;
          });
  return schema;
}

namespace {

Pose2 DockFor(const FloorPlan& plan, const SimOptions& o) {
  if (o.dock.size() == 3) return Pose2{o.dock[0], o.dock[1], o.dock[2]};
  return ChooseDock(plan);
}

}  // namespace

Simulator::Schedule Simulator::MakeSchedule(bool enabled, double rate_hz, TimeNs start_ns) {
  const TimeNs period = static_cast<TimeNs>(std::llround(1e9 / rate_hz));
  return Schedule{enabled, period, start_ns + period};
}

Simulator::Simulator(const FloorPlan& plan, const SimOptions& options)
    : options_(options),
      start_ns_(common::SecondsToNs(options.start_time_s)),
      dock_(DockFor(plan, options)),
      world_(plan, options.robot, dock_),
      depth_(options.depth, static_cast<std::uint64_t>(options.seed)),
      wheels_(options.wheels, static_cast<std::uint64_t>(options.seed)),
      imu_(options.imu, static_cast<std::uint64_t>(options.seed)),
      features_(options.features, PlaceLandmarks(plan, options.features, static_cast<std::uint64_t>(options.seed)),
                static_cast<std::uint64_t>(options.seed)),
      depth_s_(MakeSchedule(options.depth.enabled, options.depth.rate_hz, start_ns_)),
      wheels_s_(MakeSchedule(options.wheels.enabled, options.wheels.rate_hz, start_ns_)),
      imu_s_(MakeSchedule(options.imu.enabled, options.imu.rate_hz, start_ns_)),
      features_s_(MakeSchedule(options.features.enabled, options.features.rate_hz, start_ns_)),
      gt_s_(MakeSchedule(true, options.ground_truth_rate_hz, start_ns_)),
      tick_ns_(common::SecondsToNs(options.tick_s)),
      now_ns_(start_ns_) {}

void Simulator::Command(double v_m_s, double w_rad_s) {
  world_.SetCommand(v_m_s, w_rad_s);
  last_command_ns_ = now_ns_;
}

TickOutput Simulator::Tick() {
  TickOutput out;
  const int n = options_.substeps;
  const TimeNs h_ns = tick_ns_ / n;
  const double h_s = common::NsToSeconds(h_ns);
  for (int i = 0; i < n; ++i) {
    if (last_command_ns_ < 0 || now_ns_ - last_command_ns_ > common::SecondsToNs(options_.cmd_timeout_s)) {
      world_.SetCommand(0.0, 0.0);
    }
    world_.Step(h_s, 1);
    now_ns_ += (i == n - 1) ? tick_ns_ - h_ns * (n - 1) : h_ns;
    auto due = [&](Schedule& s) {
      if (!s.enabled || s.next_ns > now_ns_) return false;
      while (s.next_ns <= now_ns_) s.next_ns += s.period_ns;
      return true;
    };
    if (due(imu_s_)) out.imu.push_back(imu_.Measure(world_, now_ns_));
    if (due(wheels_s_)) out.wheels.push_back(wheels_.Measure(world_, now_ns_));
    if (due(depth_s_)) out.depth.push_back(depth_.Measure(world_, now_ns_));
    if (due(features_s_)) out.features.push_back(features_.Measure(world_, now_ns_));
    if (due(gt_s_)) out.ground_truth.push_back(GroundTruthData{now_ns_, world_.RobotPose()});
  }
  out.tick = ++tick_;
  out.sim_time_ns = now_ns_;
  return out;
}

}  // namespace ralc::sim
