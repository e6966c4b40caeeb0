#pragma once

// The pose_graph process: slam/keyframe in, slam/pose_graph out (after every optimization, and for every
// keyframe otherwise at most each publish_period_s); answers slam/covariance_request with
// slam/covariance_reply and slam/marginalize_request with slam/marginalize_result (ids echoed).

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "components/checkpointer/node/snapshot_responder.h"
#include "components/common/runtime/node_context.h"
#include "components/pose_graph/backend/backend.h"

namespace ralc::pose_graph {

struct PoseGraphNodeOptions {
  BackendOptions backend;
  double publish_period_s = 1.0;
  std::string graph_out;      // the final graph as g2o when the process ends ("": not written)
  std::string keyframes_csv;  // the keyframe poses with their stamps: while running and when the process ends
  std::string report_json;    // counts and the accepted loop closures: while running and when the process ends
  // keyframes_csv and report_json are rewritten (atomically) at most this often in wall time while running,
  // so that a process killed at shutdown leaves its latest outputs; 0: only when the process ends.
  double outputs_period_s = 5.0;
  // The whole graph (the checkpoint section, PoseGraphState), rewritten atomically every state_period_s of
  // component time when it changed, and after each marginalization; a restarted process
  // ($RALC_RESTARTS > 0) takes it back and joins the keyframes that come next to its newest by their
  // odometry (docs/faults.md). "": not kept.
  std::string state_file;
  double state_period_s = 5.0;

  static const common::config::Schema<PoseGraphNodeOptions>& Schema();
};

class PoseGraphNode : public runtime::Node {
 public:
  PoseGraphNode(runtime::NodeContext& ctx, const PoseGraphNodeOptions& options);
  ~PoseGraphNode() override;

 private:
  void OnKeyframe(const ralc_msgs::Keyframe& m);
  void OnCovarianceRequest(const ralc_msgs::CovarianceRequest& m);
  void OnMarginalizeRequest(const ralc_msgs::MarginalizeRequest& m);
  void PublishGraph(common::TimeNs stamp);
  void WriteOutputs() const;  // keyframes_csv and report_json
  void WriteReport() const;
  std::string TakeSnapshot() const;
  // state_file (above).
  void SaveState(bool force);
  void LoadState();
  std::uint64_t state_key_ = 0;  // what the state saved last had (keyframes, closures, optimizations, marginalized)
  std::uint64_t state_writes_ = 0;
  double state_write_s_ = 0;
  bool state_write_failed_ = false;
  bool rejoin_after_restart_ = false;  // a restart's Rejoin waits for the first keyframe
  // A checkpoint's restore (`restore_id`: its request's) or a restart's (nullopt: the id the state holds).
  void RestoreSnapshot(const std::string& bytes, const ralc_msgs::RobotAt& robot,
                       std::optional<std::uint64_t> restore_id);
  std::uint64_t restore_id_ = 0;  // PoseGraphStats.restore_id

  runtime::NodeContext& ctx_;
  PoseGraphNodeOptions options_;
  Backend backend_;
  std::set<NodeId> anchors_;
  nlohmann::json marginalizations_ = nlohmann::json::array();  // one entry per request served
  // Every optimization: [sim time s, nodes, ms] (the report's optimization_log; `ralc bench explore`
  // plots PGO time over explored area from it).
  void LogOptimizations(common::TimeNs stamp);
  nlohmann::json optimization_log_ = nlohmann::json::array();
  std::uint64_t logged_optimizations_ = 0;
  double logged_optimization_s_ = 0;
  NodeId newest_keyframe_ = 0;  // T_map_odom comes from it
  Pose2 newest_T_odom_base_;
  std::optional<Pose2> map_from_odom_after_restore_;  // from a restore's robot pose until the next keyframe
  std::uint64_t graph_seq_ = 0, cov_seq_ = 0, marg_seq_ = 0, optimizations_published_ = 0;
  common::TimeNs last_publish_ = -1;
  common::MonotonicClock wall_;
  common::TimeNs last_outputs_wall_ns_ = 0;
  std::unique_ptr<dds::Publisher<ralc_msgs::PoseGraph>> graph_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::CovarianceReply>> cov_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::MarginalizeResult>> marg_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Keyframe>> keyframe_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::CovarianceRequest>> cov_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::MarginalizeRequest>> marg_sub_;
  std::unique_ptr<checkpointer::SnapshotResponder> snapshots_;
};

}  // namespace ralc::pose_graph
