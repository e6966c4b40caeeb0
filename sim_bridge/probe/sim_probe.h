#pragma once

// ralc_sim_probe: a small client of the simulator for tests, demos and benchmarks. It drives the robot
// with a scripted command (a function of sim time, so a lockstep run is reproducible), records the ground
// truth trajectory to a CSV file, counts what the sensors deliver, and stops after a given sim time.

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "components/common/core/config.h"
#include "components/common/runtime/node_context.h"
#include "idl/ralc_msgs.h"
#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/core/tour.h"

namespace ralc::sim {

struct ProbeOptions {
  std::string drive = "weave";  // none | weave (v 0.3 m/s, w = 0.6 sin(t / 3 s)) | tour (sim::Tour on `plan`)
  std::string plan = "home";    // for the tour: a built-in plan name or a map_server YAML / HouseExpo JSON
  std::int64_t tour_seed = 1;
  std::vector<double> route;  // for the tour: [x0, y0, x1, y1, ...] visited in order, repeatedly ([]: random)
  double command_rate_hz = 20.0;
  double duration_s = 0.0;     // stop at this sim time (0: never)
  std::string trajectory_csv;  // ground truth to this file ("": not recorded)

  static const common::config::Schema<ProbeOptions>& Schema();
};

class SimProbeNode : public runtime::Node {
 public:
  SimProbeNode(runtime::NodeContext& ctx, const ProbeOptions& options);
  ~SimProbeNode() override;

 private:
  void OnTimer();
  std::unique_ptr<FloorPlan> plan_;
  std::unique_ptr<Tour> tour_;
  bool have_pose_ = false;
  Pose2 pose_;

  runtime::NodeContext& ctx_;
  ProbeOptions options_;
  std::FILE* csv_ = nullptr;
  std::uint64_t cmd_seq_ = 0;
  std::uint64_t gt_ = 0, imu_ = 0, wheel_ = 0, depth_ = 0, features_ = 0, observations_ = 0;
  bool done_ = false;
  std::unique_ptr<dds::Publisher<ralc_msgs::TwistStamped2D>> cmd_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseStamped2D>> gt_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Imu>> imu_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::WheelTicks>> wheel_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::DepthScan>> depth_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::FeatureFrame>> features_sub_;
};

}  // namespace ralc::sim
