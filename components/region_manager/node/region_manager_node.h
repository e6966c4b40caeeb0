#pragma once

// The region_manager process (R-ALC methods): follows the explorer's flow chart and keeps the regions
// (core/region_manager.h). exploration/state, exploration/proposals/frontier (the frontier the next region
// opens towards), slam/odometry + slam/pose_graph (robot pose, keyframe positions) and
// slam/marginalize_result in; exploration/regions (on change, and once per explorer cycle) and
// slam/marginalize_request (on completion) out.
//
//   the explorer's first cycle in discovery     -> region 1 opens around the robot
//   the explorer in refinement of region k      -> region k's phase is refinement
//   the explorer's completed_regions reaches k  -> region k completed; one marginalize request for it and
//                                                  one for each earlier completed region (transitional
//                                                  keyframes made in them since); the checkpointer
//                                                  (issue #8) saves on the completed phase
//   a frontier proposal outside every region, for a cycle after the completion -> region k+1 opens
//   the explorer finished                       -> every completed region is marginalized once more
//                                                  (what the global tour and the return added)

#include <memory>
#include <set>
#include <string>

#include "components/checkpointer/node/snapshot_responder.h"
#include "components/common/runtime/node_context.h"
#include "components/grid/node/map_inputs.h"
#include "components/region_manager/core/checkpoint_requests.h"
#include "components/region_manager/core/region_manager.h"
#include "components/region_manager/node/region_inputs.h"

namespace ralc::region_manager {

struct RegionManagerNodeOptions {
  RegionManagerOptions regions;
  CheckpointRequestOptions checkpoint;
  std::string report_json;  // the regions when the process ends ("": not written)
  // The regions and what the node waits for, rewritten (atomically) at every change; a restarted process
  // ($RALC_RESTARTS > 0) takes them back from it ("": not kept; a restart starts anew).
  std::string state_file;

  static const common::config::Schema<RegionManagerNodeOptions>& Schema();
};

class RegionManagerNode : public runtime::Node {
 public:
  RegionManagerNode(runtime::NodeContext& ctx, const RegionManagerNodeOptions& options);
  ~RegionManagerNode() override;

 private:
  void OnState(const ralc_msgs::ExplorationState& m);
  void OnProposal(const ralc_msgs::PlannerProposal& m);
  void OnGraph(const ralc_msgs::PoseGraph& m);
  void MarginalizeCompleted(const char* why);
  void RequestCheckpoint(std::uint32_t region_id, const char* why);
  void Publish();
  void SaveState();
  void LoadState();

  runtime::NodeContext& ctx_;
  RegionManagerNodeOptions options_;
  RegionManager manager_;
  grid::MapPose pose_;
  std::set<std::uint64_t> seen_keyframes_;
  std::uint64_t restore_id_ = 0;        // the checkpoint restore the regions come from (PoseGraphStats.restore_id)
  std::uint32_t completion_cycle_ = 0;  // the explorer cycle the last region completed in
  std::uint32_t last_cycle_ = 0;
  bool final_marginalized_ = false;
  std::uint64_t seq_ = 0, marg_seq_ = 0;
  std::uint32_t marginalize_requests_ = 0, marginalize_ok_ = 0;
  std::uint64_t removed_total_ = 0;
  std::unique_ptr<dds::Publisher<ralc_msgs::RegionArray>> regions_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::MarginalizeRequest>> marg_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ExplorationState>> state_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PlannerProposal>> proposal_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Odometry>> odom_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseGraph>> graph_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::MarginalizeResult>> result_sub_;
  // Checkpoints: the region completed last waits for its marginalization's result, then the checkpointer
  // is asked to save (at once without marginalization).
  // A save asked for is asked again until the checkpointer reports it (checkpoint_requests.h).
  std::uint32_t checkpoint_pending_ = 0;
  std::uint64_t save_seq_ = 0;
  CheckpointRequests saves_;
  void PublishSave(std::uint32_t region_id);
  void OnSaveTimer();
  std::unique_ptr<dds::Publisher<ralc_msgs::CheckpointSave>> save_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::CheckpointEvent>> events_sub_;
  std::unique_ptr<checkpointer::SnapshotResponder> snapshots_;
  // options_.state_file (docs/faults.md): what was written last, and a restart's pending asks.
  std::string saved_state_;
  bool state_write_failed_ = false;
  bool rejoin_pending_ = false;
  std::uint32_t rejoin_save_ = 0;
};

}  // namespace ralc::region_manager
