#pragma once

// The pose-graph back end of the SLAM system, without middleware: keyframes from vio become nodes linked
// by their odometry edges; each new keyframe is checked for loop closures against older ones —
//
//   1. candidates: keyframes at least min_separation keyframes old whose predicted distance from the new
//      one, less gate_sigmas standard deviations of that distance (from the joint marginal covariance of
//      the two poses), is within view_overlap_m (the cameras can have seen the same landmarks);
//   2. descriptor matching: each feature of the new keyframe with the nearest feature of the same
//      descriptor in the candidate, where the predicted relative pose puts it, inside a gate that grows
//      with the pose uncertainty; each used once;
//   3. geometric verification: RANSAC 2D rigid alignment with at least min_inliers inliers, an inlier RMS
//      below max_rms_sigmas of their noise, a precise enough result (max_sigma_m, max_sigma_rad), and
//      consistent with the prediction (Mahalanobis, chi2 gate);
//   4. refinement by the depth rows (scan_refinement): the two keyframes' depth-camera rows aligned by
//      point-to-line ICP from the feature alignment's pose; when it converges and agrees with it
//      (chi2), the two are fused (information-weighted); with the option, a closure they do not
//      confirm must be more precise (max_sigma_unconfirmed_m; off by default). Stereo features carry the camera's
//      calibration (a range scale, a focal length error) into the relative pose; the depth rows do not
//      share it, and where they constrain the pose (walls in two directions) they decide it;
//   5. a loop-closure factor with the relative pose and information, under a Cauchy kernel —
//
// and the graph is optimized when a closure is accepted, or every optimize_every keyframes. Every
// optimization's time is kept. Marginal covariances and region marginalization are served from the graph.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "components/common/core/clock.h"
#include "components/common/core/config.h"
#include "components/common/core/depth_row.h"
#include "components/pose_graph/core/graph.h"
#include "components/pose_graph/core/marginalization.h"
#include "components/pose_graph/core/optimizer.h"
#include "components/vio/core/estimator.h"

namespace ralc::checkpoint {
class PoseGraphState;
}

namespace ralc::pose_graph {

// Refining a verified closure by aligning the two keyframes' depth rows (vio/core/scan_matching.h).
struct ScanRefinementOptions {
  bool enabled = true;
  std::vector<double> depth_mount{0.12, 0.0, 0.0};  // the depth camera in the base frame: x, y, yaw
  double depth_sigma_base_m = 0.002;                // its range noise: base + quad * r^2
  double depth_sigma_quad_per_m = 0.0025;
  int min_pairs = 30;
  double max_rms_m = 0.03;
  double gate_m = 0.15;  // first association gate around the feature alignment's pose
  // The ICP covariance assumes independent point errors; the line model and the rows' shared noise make
  // it optimistic: it is multiplied by this.
  double covariance_scale = 4.0;
  double consistency_chi2 = 16.27;  // scan against feature alignment (3 dof, 99.9%); beyond: features only

  static const common::config::Schema<ScanRefinementOptions>& Schema();
};

struct LoopClosureOptions {
  int min_separation = 15;      // keyframes between the new one and a candidate
  double view_overlap_m = 2.5;  // candidates whose cameras may have seen the same landmarks
  double gate_sigmas = 3.0;
  int max_candidates = 3;                 // the best ranked ones are tried: predicted distance plus
  double heading_weight_m_per_rad = 1.0;  // this times the heading difference (0: distance only)
  // Errors the odometry's covariance does not model (a wheel slip, a bump): standard deviations added to
  // every candidate's predicted relative pose, for its association gate and its consistency check. On
  // by default since 2026-12-24: over seeds 1 and 2 of up to seven plans, R-ALC and ALCv2 mode, 8 of 21
  // explorations failed without it and 1 of 22 with it (a navigator fault, fixed since), none with a
  // false closure; mIoU −0.047…+0.029 where both finished, −0.010 on average (docs/slam.md).
  double unmodelled_sigma_m = 0.4;
  double unmodelled_sigma_rad = 0.04;
  // Of the verified closures of one keyframe, the max_accepted most precise ones (smallest covariance
  // determinant) are added. They share the keyframe's observations, so their errors are correlated
  // (Explore-Bench corner: three closures to one keyframe 9-16 cm off the same way, the optimized
  // trajectory worse than the odometry); but over nine plans neither 1 nor 3 with a third of the
  // information each did better than all of them (docs/slam.md), so all are added by default.
  int max_accepted = 3;
  // Closures against marginalized keyframes (R-ALC's completed regions). A marginalized keyframe keeps
  // its features and depth row; a closure to it becomes a factor to the graph node it is attached to,
  // through the relative pose frozen at marginalization, whose error attachment_sigma_m / _rad model.
  // Without them a later pass through a completed region can close only against its few anchors:
  // Explore-Bench corridor, seed 2: none of the 2,000 keyframes after region 1 closed with it, and the
  // region stayed 4 degrees off. Off by default: on five plans it raised the mean mIoU of seeds 1 and 2
  // (+0.016, +0.021) but lost on the EB room (seed 2 0.777 against 0.799, seed 3 0.679 against 0.852),
  // and the recovery scenario failed in 2 runs of 37 (CI's recovered twice), not understood (docs/results.md).
  bool marginalized_candidates = false;
  double attachment_sigma_m = 0.08;
  double attachment_sigma_rad = 0.04;
  double match_gate_m = 0.3;  // association gate around the prediction, plus gate_sigmas sigma
  int ransac_iterations = 300;
  double inlier_sigmas = 3.0;
  int min_inliers = 8;
  double max_rms_sigmas = 1.5;  // largest inlier RMS, in units of each pair's sigma
  double max_sigma_m = 0.10;    // weak closures (few, far features) are not worth their risk: largest
  double max_sigma_rad = 0.05;  // standard deviation of a closure's translation and rotation
  // A closure its depth rows do not confirm (rows missing, not aligned, or disagreeing: the features
  // alone decide) must be this precise (scan refinement on). Off by default (= max_sigma_m). The three
  // false closures seen in 85 explorations (0.29, 0.49 and 0.52 m off; the last two the same view of a
  // wall 4 m ahead, where a turn and a sideways shift look alike) stood on features alone at a
  // translation sigma of 0.093-0.096 m, inside every other bound. At 0.08 m the nine-room plan's false
  // closure went and both methods mapped it better (3 seeds), but the open Explore-Bench rooms, short of
  // closures, lost badly (room 0.775 -> 0.552, room_with_corner 0.838 -> 0.702, seed 1) and the home
  // ended at coverage 0.888 (docs/slam.md).
  double max_sigma_unconfirmed_m = 0.10;
  double consistency_chi2 = 16.27;  // the measured relative pose against the prediction (3 dof, 99.9%)
  double information_scale = 0.5;   // on the alignment's information (correlated feature errors)
  double cauchy_width = 1.0;        // robust kernel of loop closures, in whitened units
  std::vector<double> camera_mount{0.1, 0.0, 0.0};
  double range_sigma_base_m = 0.01;
  double range_sigma_prop = 0.02;
  double range_sigma_quad_per_m = 0.004;
  double bearing_sigma_rad = 0.005;
  ScanRefinementOptions scan_refinement;

  static const common::config::Schema<LoopClosureOptions>& Schema();
};

struct BackendOptions {
  LoopClosureOptions loop_closure;
  OptimizerOptions optimizer;
  int optimize_every = 10;  // keyframes without closure between scheduled optimizations (0: never)
  // Relocalization after a recovery. The robot is brought back to the dock and a checkpoint restored;
  // the first keyframe joins the graph where the robot was put (Rejoin), and the look-around there should
  // close with the restored map. The dock's keyframes are marginalized with region 1, though, and its
  // anchors may lie metres away: home, seed 3, a robot driven back on an estimate already 0.35 m off
  // joined there, found no closure in the next 80 s and failed again in the same doorway (the exploration
  // failed after two recoveries). So the dock's views, the marginalized keyframes within
  // dock_views_radius_m of the first keyframe (the dock, where the graph has it now), keep their features
  // (about 1 KB each), and for relocalize_keyframes keyframes after a rejoin (until a closure to one of
  // them) they are loop-closure candidates through their attachments, as every marginalized keyframe is
  // with loop_closure.marginalized_candidates. The first such closure relocalizes the robot: the rejoin's
  // factor is dropped (stats relocalizations), because the rejoin is the robot's own estimate, the one the
  // failure grew on; kept, it outweighed the robust closure (a rejoin 0.3 m off left the robot 0.17 m off
  // instead of 0.01 m, BackendRelocalization test; the likely cause of CI's clutter scenario failing again
  // at region 2's door once with the first version). Otherwise they change nothing; 0: off (and no
  // features kept for it).
  double dock_views_radius_m = 0.5;
  int relocalize_keyframes = 30;

  static const common::config::Schema<BackendOptions>& Schema();
};

struct KeyframeInput {
  std::uint64_t id = 0;
  common::TimeNs stamp_ns = 0;
  Pose2 T_odom_base;
  bool has_edge = false;
  std::uint64_t from_id = 0;  // the edge's other end (the previous keyframe)
  Pose2 delta;
  // Of delta, in the error's frame as every factor's (g2o's convention; see ErrorFrameCovariance).
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
  std::vector<vio::Feature> features;
  common::DepthRow depth;  // the depth camera's row at the keyframe's frame (no ranges: none)
};

// What the depth rows said about a verified closure (scan refinement): confirmed and fused in, or why not.
// The rows saw too little (no rows, few returns, few pairs within the gate), saw walls that do not line up
// (poor fit), or aligned somewhere the features' estimate does not allow (inconsistent).
enum class ScanOutcome { kOff, kNoRows, kFewReturns, kFewPairs, kPoorFit, kInconsistent, kRefined };
const char* ScanOutcomeName(ScanOutcome outcome);

struct LoopClosureRecord {
  NodeId from = 0, to = 0;  // older keyframe (perhaps marginalized) -> new keyframe
  Pose2 measurement;
  int inliers = 0;
  double rms_m = 0;
  double rms_sigmas = 0;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of the measurement (x, y, theta), as weighted
  bool scan_refined = false;  // the depth rows' alignment is fused into measurement and covariance
  int scan_pairs = 0;         // the rows' point pairs at the alignment's last iteration (also when it failed)
  ScanOutcome scan_outcome = ScanOutcome::kOff;
  double scan_rms_m = 0;  // of the rows' point-to-line distances (when aligned)
  double scan_chi2 = 0;   // the rows' pose against the features' under both covariances (when it fit)
  // Free-space consistency of the two rows under the accepted measurement (vio::CheckFreeSpace): returns
  // inside the other row's view, and those in space the other row saw empty. A diagnostic for now.
  int free_in_view = 0;
  int free_violations = 0;
};

// The largest standard deviation of a relative pose's translation (in any direction) under its (x, y,
// theta) covariance: what max_sigma_m and max_sigma_unconfirmed_m bound.
double TranslationSigma(const Eigen::Matrix3d& covariance);

struct BackendStats {
  std::uint64_t keyframes = 0;
  std::uint64_t candidates_tried = 0;
  std::uint64_t closures_accepted = 0;
  std::uint64_t rejected_few_inliers = 0;
  std::uint64_t rejected_rms = 0;
  std::uint64_t rejected_inconsistent = 0;
  std::uint64_t rejected_weak = 0;
  std::uint64_t rejected_unconfirmed = 0;   // not confirmed by the depth rows and above max_sigma_unconfirmed_m
  std::uint64_t rejected_redundant = 0;     // verified, but another closure of the same keyframe was more precise
  std::uint64_t closures_marginalized = 0;  // accepted closures to a marginalized keyframe (via its anchor)
  std::uint64_t relocalizations = 0;        // rejoins that closed with the dock's views (their rejoin factor dropped)
  std::uint64_t scan_refined = 0;           // closures refined by their depth rows
  std::uint64_t scan_failed = 0;            // rows missing, too few pairs or a poor fit: features only
  std::uint64_t scan_inconsistent = 0;      // the rows' alignment disagreed with the features': features only
  std::uint64_t optimizations = 0;
  double last_optimization_s = 0;
  double total_optimization_s = 0;
  double total_optimization_cpu_s = 0;  // the solving thread's CPU time (load-independent)
  double last_chi2 = 0;
  int last_iterations = 0;
  std::uint64_t marginalized = 0;
};

class Backend {
 public:
  explicit Backend(const BackendOptions& options);

  // Adds the keyframe (and its odometry edge), looks for loop closures, optimizes when due. Returns the
  // closures accepted for it. std::invalid_argument for a keyframe id already in the graph.
  std::vector<LoopClosureRecord> AddKeyframe(const KeyframeInput& k);

  // Optimizes now (warm start).
  OptimizationReport Optimize();

  const PoseGraph& graph() const { return graph_; }
  const BackendStats& stats() const { return stats_; }
  const std::vector<LoopClosureRecord>& closures() const { return closures_; }
  // T_map_odom: where the odometry frame sits in the map, from the newest keyframe.
  Pose2 MapFromOdom() const;
  std::size_t features_of(NodeId id) const;
  // Of the graph nodes `among`, those within BackendOptions::dock_views_radius_m of the dock.
  std::set<NodeId> DockViews(const std::set<NodeId>& among) const;
  // Keyframes left in which the dock's views are candidates (after a rejoin; 0: not relocalizing).
  int relocalizing() const { return relocalize_left_; }
  common::TimeNs stamp_of(NodeId id) const;  // -1 when unknown

  // Marginalizes the keyframes inside [min, max] (map frame), keeping `anchors` chosen by spread and
  // feature count, and every node of `protect` (earlier regions' anchors), the fixed (gauge) node and the
  // newest keyframe (the dock's views among the removed keep their features: DockViews). `kept`: the anchors chosen.
  // Each removed keyframe stays attached, rigidly, to the anchor nearest to it (of `kept` and `protect`; without any,
  // the nearest node left) (AllKeyframePoses): a completed region moves as a whole with its anchors, as the paper has
  // it.
  MarginalizationReport MarginalizeRegion(double min_x, double min_y, double max_x, double max_y, int anchors,
                                          std::vector<NodeId>* kept, const std::set<NodeId>& protect = {});

  struct KeyframePose {
    common::TimeNs stamp_ns = 0;
    Pose2 pose;  // T_map_base: optimized, or through its attachment when marginalized
    bool in_graph = true;
  };
  // Every keyframe ever added, in id order: the graph's nodes and the marginalized ones.
  std::map<NodeId, KeyframePose> AllKeyframePoses() const;

  // The robot is at T_map_base now, its odometry at T_odom_base (a checkpoint was restored under it at the
  // dock it was driven or carried back to). The next keyframe whose edge's other end is not in the graph
  // is placed there, plus its odometry since, tied to the graph's nearest node by a relative factor of
  // `information` (over x, y, theta; the map keeps its gauge), instead of where the odometry alone would
  // put it: the new trajectory joins the restored graph and loop closures at the dock then tighten it.
  // Transient (not in a snapshot); a later call replaces it.
  void Rejoin(const Pose2& T_map_base, const Pose2& T_odom_base, const Eigen::Matrix3d& information);
  bool rejoin_pending() const { return rejoin_.has_value(); }
  void CancelRejoin() { rejoin_.reset(); }

  // The whole state, for a checkpoint (components/checkpointer/proto/checkpoint.proto): a Backend with
  // the same options restored from it goes on exactly as this one (backend_checkpoint.cc).
  void Snapshot(checkpoint::PoseGraphState* out) const;
  // Replaces the state with `s`. std::invalid_argument, the state unchanged, when `s` is inconsistent
  // (a factor or attachment naming a node that is not there, a malformed matrix, a repeated id).
  void Restore(const checkpoint::PoseGraphState& s);

 private:
  struct VerifiedClosure {
    LoopClosureRecord record;
    RelativeFactor factor;
  };
  // A loop-closure candidate: keyframe `id`, whose features are matched, placed at node's pose times
  // `relative` (the node is `id` itself, or the node a marginalized `id` is attached to).
  struct Candidate {
    NodeId id = 0, node = 0;
    Pose2 relative;
  };
  // The candidates for keyframe `k` by the current estimate, the best ranked first (at most 10).
  std::vector<std::pair<Candidate, double>> NearCandidates(const KeyframeInput& k) const;
  // Where marginalized keyframe `id` hangs: the graph node at the end of its attachments, and the pose
  // of `id` in that node's frame (loop-closure candidates, AllKeyframePoses); nullopt when the chain is
  // broken (not for a consistent state).
  std::optional<Candidate> Resolve(NodeId id) const;
  // Of a marginalized keyframe's frozen relative pose (loop_closure.attachment_sigma_m / _rad).
  Eigen::Matrix3d AttachmentCovariance() const;
  std::optional<VerifiedClosure> TryClosure(const Candidate& candidate, NodeId current, const Eigen::Matrix3d& rel_cov);
  // Fuses the depth rows' alignment into `record` (step 4), or leaves it as it is (counted).
  void RefineByDepthRows(const common::DepthRow& reference, const common::DepthRow& current, LoopClosureRecord* record);

  BackendOptions options_;
  PoseGraph graph_;
  // Features, depth rows and odometry poses for matching: of the graph's nodes, and of the marginalized
  // keyframes too when loop_closure.marginalized_candidates is on.
  std::map<NodeId, KeyframeInput> keyframes_;
  struct Attachment {
    NodeId to = 0;   // a node kept when this one was marginalized (itself perhaps marginalized later)
    Pose2 relative;  // this keyframe in the frame of `to`, at the time
    common::TimeNs stamp_ns = 0;
  };
  std::map<NodeId, Attachment> marginalized_;
  struct RejoinAt {
    Pose2 T_map_base, T_odom_base;
    Eigen::Matrix3d information;
  };
  std::optional<RejoinAt> rejoin_;
  int relocalize_left_ = 0;  // BackendOptions::relocalize_keyframes
  // The rejoin's factor (from, to) while relocalizing: dropped when a closure to the dock's views holds
  // the new piece instead (the rejoin is the robot's own estimate, which the recovery doubts).
  std::optional<std::pair<NodeId, NodeId>> rejoin_factor_;
  std::vector<NodeId> order_;  // insertion order
  std::vector<LoopClosureRecord> closures_;
  BackendStats stats_;
  int since_optimization_ = 0;
  NodeId last_ = 0;
};

}  // namespace ralc::pose_graph
