#pragma once

// Wires the simulator to topics: publishes sensors/*, sim/ground_truth and sim/clock; reads
// control/cmd_vel, sim/teleport, sim/obstacles and (under lockstep) sim/lockstep_ack. The simulation runs
// on its own thread, free running at a real-time factor or in lockstep; inputs received by callbacks are
// applied at the next tick boundary.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "components/common/runtime/node_context.h"
#include "sim_bridge/core/bridge_options.h"
#include "sim_bridge/core/simulator.h"

namespace ralc::sim {

class SimBridgeNode : public runtime::Node {
 public:
  SimBridgeNode(runtime::NodeContext& ctx, const BridgeOptions& options, const FloorPlan& plan);
  ~SimBridgeNode() override;

 private:
  struct ObstacleRequest {
    ralc_msgs::ObstacleAction action;
    std::uint32_t id;
    Pose2 pose;
    double half_w, half_h;
  };

  void Loop();
  void ApplyInputs();
  void Publish(const TickOutput& out);
  void PublishClock(std::uint64_t tick, common::TimeNs t);
  // Lockstep: true once every component acknowledged `tick` and what they published before is here.
  bool AllAcked(std::uint64_t tick) const;
  std::vector<std::string> MissingAcks(std::uint64_t tick) const;
  void WaitForAcks(std::uint64_t tick, common::TimeNs t);

  runtime::NodeContext& ctx_;
  BridgeOptions options_;
  Simulator sim_;
  int collisions_logged_ = 0;
  std::unique_ptr<dds::Publisher<ralc_msgs::DepthScan>> depth_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::Imu>> imu_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::WheelTicks>> wheel_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::FeatureFrame>> features_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::PoseStamped2D>> gt_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::SimClock>> clock_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::TwistStamped2D>> cmd_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::SimTeleport>> teleport_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::SimObstacle>> obstacle_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::LockstepAck>> ack_sub_;
  std::map<std::string, std::uint64_t> seq_;  // next Header.seq per published topic (sim thread only)
  std::map<std::uint32_t, int> obstacle_ids_;
  std::FILE* gt_csv_ = nullptr;  // ground_truth_csv (sim thread)
  std::uint64_t ticks_run_ = 0;  // statistics (sim thread, read after join)
  std::chrono::steady_clock::duration ack_wait_{0};
  std::chrono::steady_clock::duration loop_wall_{0};  // requester obstacle id -> world obstacle id (sim thread only)

  mutable std::mutex mutex_;  // guards everything below: callbacks write, the sim thread reads
  std::condition_variable cv_;
  std::optional<std::pair<double, double>> command_;
  std::vector<Pose2> teleports_;
  std::vector<ObstacleRequest> obstacle_requests_;
  std::map<std::string, std::uint64_t> inputs_received_;  // topic -> last seq received
  struct Ack {
    std::uint64_t tick;
    std::map<std::string, std::uint64_t> published;
    std::set<std::string> advertised;  // with nothing sent yet
  };
  std::set<std::string> shared_topics_warned_;  // topics two lockstep components publish (a misconfiguration)
  std::map<std::string, Ack> acks_;             // component -> latest ack
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace ralc::sim
