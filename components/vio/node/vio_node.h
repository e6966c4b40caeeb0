#pragma once

// The vio process: sensors/imu, sensors/wheel_ticks and sensors/features in, slam/odometry (each wheel
// sample) and slam/keyframe out. The inputs are put back into time order (InputSequencer) before the
// estimator sees them, so a lockstep run gives the same odometry whatever the delivery order.

#include <chrono>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "components/common/core/topics.h"
#include "components/common/runtime/node_context.h"
#include "components/common/runtime/rejoin_wait.h"
#include "components/vio/core/estimator.h"
#include "components/vio/core/input_sequencer.h"

namespace ralc::vio {

struct VioNodeOptions {
  VioOptions estimator;
  double max_input_wait_s = 0.5;  // a silent stream stops holding the others back after this long
  std::string odometry_csv;       // every odometry estimate to this file ("": not recorded)
  bool odometry_append = false;   // append to odometry_csv (a resumed run's), the header only if new
  // Publish the simulator's ground truth (sim/ground_truth, relative to where the run started) instead of
  // the estimate, with keyframes at the estimator's times: the localization of the reference map
  // (docs/evaluation.md). For evaluation only.
  bool ground_truth = false;
  // The last keyframes with the encoders' counts and the gyro bias there, rewritten at every keyframe; a
  // restarted vio goes on exactly from the newest the pose graph has (docs/faults.md). "": not kept.
  std::string state_file;

  static const common::config::Schema<VioNodeOptions>& Schema();
};

class VioNode : public runtime::Node {
 public:
  VioNode(runtime::NodeContext& ctx, const VioNodeOptions& options);
  ~VioNode() override;

 private:
  void Release();
  void PublishOdometry(const OdometryEstimate& o);
  void PublishKeyframe(const KeyframeData& k);
  // Ground-truth mode: what waits for the ground truth at its stamp.
  void FlushGroundTruthPending();
  std::optional<pose_graph::Pose2> TruthAt(common::TimeNs t) const;
  // A restarted vio (docs/faults.md): true while it drops the sensors' samples, waiting (at most
  // kRejoinWaitS of their time; under lockstep the run waits, kRejoinWallWaitS) for the pose graph's
  // newest keyframe to go on from.
  bool Rejoining(common::TimeNs stamp);
  // Goes on from the graph's newest keyframe, or (null: none came) starts a new piece of the graph.
  void Rejoin(const ralc_msgs::PoseGraph* graph);
  // state_file (above).
  struct SavedKeyframe {
    std::uint64_t id = 0;
    pose_graph::Pose2 T_odom_base;
    WheelTicksAt wheels;
    double gyro_bias = 0, gyro_bias_sigma = 0;
    double gyro_scale = 0, gyro_scale_sigma = 0;  // 0 sigma: not known (a state file from before)
  };
  void SaveState(const KeyframeData& k);
  std::deque<SavedKeyframe> LoadState();
  // The last kSavedKeyframes keyframes, newest last: the pose graph may not have the newest yet when the
  // vio dies (published, not yet delivered), so a restart goes on from the newest one it has.
  static constexpr std::size_t kSavedKeyframes = 8;
  std::deque<SavedKeyframe> saved_;
  bool state_write_failed_ = false;

  runtime::NodeContext& ctx_;
  VioNodeOptions options_;
  VioEstimator vio_;
  InputSequencer sequencer_;
  std::FILE* csv_ = nullptr;
  std::uint64_t odom_seq_ = 0, keyframe_seq_ = 0;
  std::unique_ptr<dds::Publisher<ralc_msgs::Odometry>> odom_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::Keyframe>> keyframe_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Imu>> imu_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::WheelTicks>> wheel_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::FeatureFrame>> features_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::DepthScan>> depth_sub_;
  static constexpr std::size_t kDepthRowsKept = 30;  // 3 s at 10 Hz (ground-truth mode waits for the truth)
  std::deque<DepthRow> depth_rows_;  // the latest, to pair with the camera frame (and keyframe) of the same stamp
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseStamped2D>> truth_sub_;
  std::map<common::TimeNs, pose_graph::Pose2> truth_;  // recent ground truth (ground_truth mode)
  std::optional<pose_graph::Pose2> truth_origin_;
  std::optional<pose_graph::Pose2> last_keyframe_truth_;
  std::deque<OdometryEstimate> pending_odometry_;
  std::deque<KeyframeData> pending_keyframes_;

  static constexpr double kRejoinWaitS = 2.0;       // of the sensors' time, running free
  static constexpr double kRejoinWallWaitS = 10.0;  // of wall time, holding the lockstep
  // Keyframe ids of a restarted vio start this far past the newest the pose graph published: keyframes
  // the earlier run published after that graph keep theirs.
  static constexpr std::uint64_t kRejoinIdGap = 1000;
  bool rejoining_ = false;
  runtime::RejoinWait rejoin_wait_{{std::string(common::topics::kPoseGraph.name)}, kRejoinWallWaitS};
  common::TimeNs rejoin_first_stamp_ = -1;
  std::optional<ralc_msgs::PoseGraph> rejoin_graph_;  // the newest received while rejoining
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseGraph>> graph_sub_;
};

}  // namespace ralc::vio
