#pragma once

// The mapper process: mapping/submap and slam/pose_graph in, mapping/global_map out (at most once per
// publish_period_s, and only when something changed); the map is exported as map_server files when the
// process ends (export_stem).

#include <map>
#include <memory>
#include <optional>
#include <string>

#include "components/checkpointer/node/snapshot_responder.h"
#include "components/common/runtime/node_context.h"
#include "components/common/runtime/rejoin_wait.h"
#include "components/mapper/core/global_map.h"

namespace ralc::mapper {

struct MapperNodeOptions {
  MapperOptions map;
  double publish_period_s = 1.0;
  std::string export_stem;  // <stem>.pgm + <stem>.yaml when the process ends ("": not written)
  // ... and every this long (component clock) while the map changes (0: only at the end), so that a
  // process that dies leaves its map (Fast DDS 2.9 aborted a mapper once at a run's end).
  double export_period_s = 30.0;
  // Where the submaps are placed: "pose_graph" (slam/pose_graph, the map frame) or "ground_truth" (the
  // simulator's pose at each keyframe's stamp, the plan frame): the latter is the evaluation's reference
  // map of the same run (docs/evaluation.md); it does not publish mapping/global_map.
  std::string pose_source = "pose_graph";
  std::string keyframes_csv;  // ground_truth: the keyframe poses used, with every export and at the end ("": none)
  // Where the keyframes are (GlobalMap::SnapshotPlacement), rewritten whenever keyframes were
  // marginalized; a restarted process ($RALC_RESTARTS > 0) takes it back, and its submaps from
  // mapping/submap's history (docs/faults.md). "": not kept.
  std::string state_file;

  static const common::config::Schema<MapperNodeOptions>& Schema();
};

class MapperNode : public runtime::Node {
 public:
  MapperNode(runtime::NodeContext& ctx, const MapperNodeOptions& options);
  ~MapperNode() override;

 private:
  void OnTimer();
  void WriteKeyframesCsv() const;

  runtime::NodeContext& ctx_;
  MapperNodeOptions options_;
  GlobalMap map_;
  std::uint64_t seq_ = 0, renders_ = 0, submaps_in_ = 0, graphs_in_ = 0;
  std::unique_ptr<dds::Publisher<ralc_msgs::OccupancyGrid>> map_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Submap>> submap_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseGraph>> graph_sub_;
  // pose_source ground_truth: keyframe stamps waiting for the ground truth, the ground truth since the
  // oldest of them, and the poses found.
  std::map<std::uint64_t, common::TimeNs> pending_;
  std::map<common::TimeNs, Pose2> truth_;
  std::map<std::uint64_t, Pose2> poses_;
  std::map<std::uint64_t, common::TimeNs> stamps_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Keyframe>> keyframe_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseStamped2D>> truth_sub_;
  void ResolvePending();
  std::optional<common::TimeNs> last_export_ns_;                // the last periodic export
  std::unique_ptr<checkpointer::SnapshotResponder> snapshots_;  // pose_source pose_graph only
  bool republish_ = false;                                      // a restored map to publish
  // The checkpoint restore the map comes from (its request id): pose graphs of an older one are dropped.
  std::uint64_t restore_id_ = 0;
  std::uint64_t stale_graphs_ = 0;  // dropped since that restore
  // A restarted mapper (docs/faults.md): under lockstep, the wait for the submaps' history.
  void StartRejoin();
  void SavePlacement();
  void LoadPlacement();
  std::size_t saved_attached_ = 0;
  static constexpr double kRejoinWallWaitS = 10.0;
  std::optional<runtime::RejoinWait> rejoin_wait_;
};

}  // namespace ralc::mapper
