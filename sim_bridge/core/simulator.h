#pragma once

// The simulator without middleware: a world, its sensors and a clock that advances in ticks. Each tick
// runs `substeps` physics steps; every sensor fires when simulated time reaches its next due time (stamps
// are the substep times, so rates that divide the substep rate are exact). The same plan, options, seed
// and command sequence always give the same outputs, bit for bit.

#include <cstdint>
#include <vector>

#include "sim_bridge/core/sensors.h"
#include "sim_bridge/core/world.h"

namespace ralc::sim {

struct SimOptions {
  std::int64_t seed = 1;
  double tick_s = 0.05;        // simulated time per tick
  int substeps = 5;            // physics steps per tick
  double cmd_timeout_s = 0.5;  // the robot stops when no command arrived for this long (sim time)
  std::vector<double> dock;    // [x, y, yaw] in the map frame; empty: chosen far from walls
  double ground_truth_rate_hz = 50.0;
  // Where the clock starts. A resumed run (`ralc explore --resume`) goes on from the end of the one it
  // resumes, so that every stamp of the run, restored or new, names one moment of its ground truth.
  double start_time_s = 0.0;
  RobotOptions robot;
  DepthOptions depth;
  WheelOptions wheels;
  ImuOptions imu;
  FeatureOptions features;

  static const common::config::Schema<SimOptions>& Schema();
};

struct GroundTruthData {
  TimeNs stamp_ns = 0;
  Pose2 pose;  // T_map_base
};

// Everything one tick produced, in time order per stream.
struct TickOutput {
  std::uint64_t tick = 0;
  TimeNs sim_time_ns = 0;  // at the end of the tick
  std::vector<DepthScanData> depth;
  std::vector<ImuData> imu;
  std::vector<WheelTicksData> wheels;
  std::vector<FeatureFrameData> features;
  std::vector<GroundTruthData> ground_truth;
};

class Simulator {
 public:
  // InputError when the dock is blocked or the options do not fit together.
  Simulator(const FloorPlan& plan, const SimOptions& options);

  // The twist to follow from now on (sim time); it expires after cmd_timeout_s.
  void Command(double v_m_s, double w_rad_s);
  TickOutput Tick();

  TimeNs now_ns() const { return now_ns_; }
  TimeNs start_ns() const { return start_ns_; }
  std::uint64_t tick() const { return tick_; }
  SimWorld& world() { return world_; }
  const SimWorld& world() const { return world_; }
  const Pose2& dock() const { return dock_; }
  const std::vector<Landmark>& landmarks() const { return features_.landmarks(); }
  const SimOptions& options() const { return options_; }

 private:
  struct Schedule {
    bool enabled;
    TimeNs period_ns;
    TimeNs next_ns;
  };
  static Schedule MakeSchedule(bool enabled, double rate_hz, TimeNs start_ns);

  SimOptions options_;
  TimeNs start_ns_;  // before the schedules, which start from it
  Pose2 dock_;
  SimWorld world_;
  DepthCamera depth_;
  WheelEncoders wheels_;
  Imu imu_;
  FeatureCamera features_;
  Schedule depth_s_, wheels_s_, imu_s_, features_s_, gt_s_;
  TimeNs tick_ns_;
  TimeNs now_ns_;
  std::uint64_t tick_ = 0;
  TimeNs last_command_ns_ = -1;
};

}  // namespace ralc::sim
