#pragma once

// The explorer process: one planning cycle per cycle_period_s of sim time. exploration/proposals/frontier
// (and /alc, /pgs and exploration/regions for the methods that use them),
// navigation/status, mapping/global_map (explored area), slam/odometry and slam/pose_graph in;
// exploration/goal (on decision) and exploration/state (every cycle: the planners' request for
// proposals and the navigator's heartbeat) out. control/command (the operator's `ralc ctl`, `ralc teleop`)
// in: each is answered by an exploration/state at once (control_command_id); a navigator that reports an
// e-stop this explorer did not handle (it restarted, or missed the command) latches it here too. When the
// exploration ends it publishes the final state, writes report_json and, with exit_when_done, ends the process (0
// finished, 1 failed) so that a stack with shutdown_on_exit stops.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "components/checkpointer/node/snapshot_responder.h"
#include "components/common/core/recent_ids.h"
#include "components/common/runtime/node_context.h"
#include "components/explorer/core/explorer.h"
#include "components/grid/node/map_inputs.h"

namespace ralc::explorer {

struct ExplorerNodeOptions {
  ExplorerOptions explorer;
  bool exit_when_done = true;
  std::string report_json;  // the outcome when the process ends ("": not written)
  // Recovery: how a return by hand is carried out — "teleport" (the simulator's sim/teleport to its dock)
  // or "operator" (a warning asks for it; return_wait_cycles gives the time).
  std::string return_by = "teleport";

  static const common::config::Schema<ExplorerNodeOptions>& Schema();
};

class ExplorerNode : public runtime::Node {
 public:
  ExplorerNode(runtime::NodeContext& ctx, const ExplorerNodeOptions& options);
  ~ExplorerNode() override;

 private:
  void OnCycle();
  void PublishState();
  void PublishGoal(const Goal& goal);
  void OnControl(const ralc_msgs::ControlCommand& m);

  runtime::NodeContext& ctx_;
  ExplorerNodeOptions options_;
  Explorer explorer_;
  grid::MapPose pose_;
  std::optional<Pose2> last_pose_;
  double distance_m_ = 0, explored_m2_ = 0;
  // A restarted explorer (docs/faults.md): what it takes over once the exploration started (TakeOver).
  void TakeOver();
  bool taking_over_ = false;
  std::optional<Pose2> origin_;                      // the pose graph's first (fixed) keyframe
  std::vector<std::uint32_t> completed_by_manager_;  // the region manager's completed regions
  // [elapsed s, explored area m^2, distance m] every kTimelinePeriodS of exploration (the report's
  // timeline; `ralc bench explore` plots coverage over time from it).
  nlohmann::json timeline_ = nlohmann::json::array();
  double next_timeline_s_ = 0;
  Phase last_phase_ = Phase::kWaiting;
  std::uint32_t last_region_ = 0;
  int done_cycles_ = 0;
  std::string final_message_;
  std::uint64_t goal_seq_ = 0, state_seq_ = 0;
  std::unique_ptr<dds::Publisher<ralc_msgs::ExplorationGoal>> goal_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::ExplorationState>> state_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PlannerProposal>> proposal_sub_, alc_sub_, pgs_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::RegionArray>> regions_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::NavigationStatus>> nav_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::OccupancyGrid>> map_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Odometry>> odom_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseGraph>> graph_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ControlCommand>> control_sub_;
  common::RecentIds handled_;  // control command ids acted on (and e-stops adopted from the navigator)
  std::unique_ptr<checkpointer::SnapshotResponder> snapshots_;  // methods with regions
  std::unique_ptr<dds::Publisher<ralc_msgs::SimTeleport>> teleport_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::CheckpointRecover>> recover_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::CheckpointEvent>> checkpoint_sub_;
  // Wall seconds since the first cycle (the start's timeout counts them too).
  double WallSinceFirstCycle();
  common::MonotonicClock wall_;
  std::optional<common::TimeNs> first_cycle_wall_;
  std::uint32_t returns_done_ = 0, restores_asked_ = 0;
  std::uint64_t teleport_seq_ = 0, recover_seq_ = 0;
  void CarryOutRecovery();
};

}  // namespace ralc::explorer
