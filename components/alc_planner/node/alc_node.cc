#include "components/alc_planner/node/alc_node.h"

#include <algorithm>
#include <cmath>

#include "components/common/core/topics.h"

namespace ralc::alc_planner {

namespace topics = common::topics;
using common::config::Range;

const common::config::Schema<AlcNodeOptions>& AlcNodeOptions::Schema() {
  static const auto candidates = common::config::Schema<CandidateOptions>()
                                     .Field("min_features", &CandidateOptions::min_features,
                                            "a keyframe this rich in features can seed or join", Range<int>{1, 10000})
                                     .Field("cluster_radius_m", &CandidateOptions::cluster_radius_m,
                                            "keyframes within this of the seed join it", Range<double>{0.05, 20})
                                     .Field("cluster_heading_rad", &CandidateOptions::cluster_heading_rad,
                                            "and whose heading is within this of the seed's", Range<double>{0.01, 3.2})
                                     .Field("min_keyframes", &CandidateOptions::min_keyframes,
                                            "a group this large is a candidate", Range<int>{1, 1000});
  static const auto target =
      common::config::Schema<TargetOptions>()
          .Field("du_threshold", &TargetOptions::du_threshold,
                 "Delta U at the target above which the planner is active", Range<double>{1.0, 1e12})
          .Field("distance_weight", &TargetOptions::distance_weight, "reward lost per metre of travel",
                 Range<double>{0, 100})
          .Field("richness_weight", &TargetOptions::richness_weight, "reward per log(mean feature count)",
                 Range<double>{0, 100})
          .Field("min_distance_m", &TargetOptions::min_distance_m, "candidates nearer than this are skipped",
                 Range<double>{0, 100});
  static const auto schema =
      common::config::Schema<AlcNodeOptions>()
          .Nested("candidates", &AlcNodeOptions::candidates, candidates, "ALC candidates (core/candidates.h)")
          .Nested("target", &AlcNodeOptions::target, target, "the target's reward and the activation threshold")
          .Field("closure_sigma_m", &AlcNodeOptions::closure_sigma_m, "R: expected closure noise, translation",
                 Range<double>{1e-4, 10})
          .Field("closure_sigma_rad", &AlcNodeOptions::closure_sigma_rad, "R: expected closure noise, rotation",
                 Range<double>{1e-4, 3})
          .Field("restrict_to_region", &AlcNodeOptions::restrict_to_region,
                 "only candidates inside the explorer's region (R-ALC); false: the whole graph (ALCv2)")
          .Field("tried_radius_m", &AlcNodeOptions::tried_radius_m,
                 "a candidate within this of one the robot was sent to is not proposed again", Range<double>{0, 20})
          .Nested("costmap", &AlcNodeOptions::costmap, grid::CostmapOptions::Schema(), "travel distances (A*)");
  return schema;
}

AlcNode::AlcNode(runtime::NodeContext& ctx, const AlcNodeOptions& options) : ctx_(ctx), options_(options) {
  options_.target.closure_noise = Eigen::Vector3d(options.closure_sigma_m * options.closure_sigma_m,
                                                  options.closure_sigma_m * options.closure_sigma_m,
                                                  options.closure_sigma_rad * options.closure_sigma_rad)
                                      .asDiagonal();
  proposal_pub_ = ctx_.Advertise<ralc_msgs::PlannerProposal>(topics::kAlcProposals);
  request_pub_ = ctx_.Advertise<ralc_msgs::CovarianceRequest>(topics::kCovarianceRequest);
  reply_sub_ = ctx_.Subscribe<ralc_msgs::CovarianceReply>(topics::kCovarianceReply,
                                                          [this](const ralc_msgs::CovarianceReply& m) { OnReply(m); });
  map_sub_ = ctx_.Subscribe<ralc_msgs::OccupancyGrid>(topics::kGlobalMap, [this](const ralc_msgs::OccupancyGrid& m) {
    if (auto g = grid::FromMsg(m)) map_ = std::move(g);
  });
  odom_sub_ = ctx_.Subscribe<ralc_msgs::Odometry>(topics::kOdometry,
                                                  [this](const ralc_msgs::Odometry& m) { pose_.OnOdometry(m); });
  graph_sub_ = ctx_.Subscribe<ralc_msgs::PoseGraph>(topics::kPoseGraph, [this](const ralc_msgs::PoseGraph& m) {
    pose_.OnPoseGraph(m);
    keyframes_.clear();
    keyframes_.reserve(m.nodes().size());
    for (const auto& n : m.nodes()) {
      keyframes_.push_back(KeyframeInfo{n.id(), Pose2{n.T_map_base().x(), n.T_map_base().y(), n.T_map_base().yaw()},
                                        static_cast<int>(n.feature_count())});
    }
    newest_ = m.T_map_odom_keyframe_id();
  });
  regions_sub_ = ctx_.Subscribe<ralc_msgs::RegionArray>(
      topics::kRegions, [this](const ralc_msgs::RegionArray& m) { regions_ = region_manager::RegionsFromMsg(m); });
  goal_sub_ = ctx_.Subscribe<ralc_msgs::ExplorationGoal>(topics::kGoal, [this](const ralc_msgs::ExplorationGoal& m) {
    if (m.source() == ralc_msgs::PLANNER_ALC) goals_[m.goal_id()] = Pose2{m.target().x(), m.target().y(), 0};
  });
  nav_sub_ = ctx_.Subscribe<ralc_msgs::NavigationStatus>(
      topics::kNavigationStatus, [this](const ralc_msgs::NavigationStatus& m) {
        const auto it = goals_.find(m.goal_id());
        if (it == goals_.end()) return;
        if (m.state() == ralc_msgs::NAV_REACHED || m.state() == ralc_msgs::NAV_FAILED ||
            m.state() == ralc_msgs::NAV_CANCELED) {
          tried_.push_back(it->second);
          ctx_.log().info("ALC target ({:.2f}, {:.2f}) {}: not proposed again", it->second.x, it->second.y,
                          m.state() == ralc_msgs::NAV_REACHED ? "reached" : "given up");
          goals_.erase(it);
        }
      });
  state_sub_ = ctx_.Subscribe<ralc_msgs::ExplorationState>(
      topics::kExplorationState, [this](const ralc_msgs::ExplorationState& m) { OnState(m); });
}

AlcNode::~AlcNode() {
  ctx_.log().info("{} proposals ({} active), {} covariance replies, {} candidates tried", proposals_, active_, replies_,
                  tried_.size());
}

void AlcNode::Publish(std::uint32_t cycle, std::uint32_t region, const std::optional<Evaluated>& target, bool active,
                      const std::string& reason) {
  ralc_msgs::PlannerProposal p;
  p.header().stamp_ns(ctx_.Now());
  p.header().frame_id("map");
  p.header().seq(seq_++);
  p.planner(ralc_msgs::PLANNER_ALC);
  p.cycle(cycle);
  p.region_id(region);
  p.valid(active);
  if (target) {
    const Pose2& t = target->candidate.pose;
    p.target().x(t.x);
    p.target().y(t.y);
    p.target().yaw(t.theta);
    p.place(p.target());
    p.keyframe_id(target->candidate.keyframe_id);
    p.utility(target->delta_u);
    p.cost(target->distance_m);
  }
  p.reason(reason);
  proposal_pub_->Write(p);
  ++proposals_;
  active_ += active ? 1 : 0;
  // Logged when the target or the activation changes, else every 20th.
  const std::string key = (active ? "1:" : "0:") + std::to_string(target ? target->candidate.keyframe_id : 0);
  if (key != last_reason_ || proposals_ % 20 == 1) ctx_.log().info("cycle {}: {}", cycle, reason);
  last_reason_ = key;
}

void AlcNode::OnState(const ralc_msgs::ExplorationState& m) {
  if (m.cycle() <= last_cycle_) return;
  last_cycle_ = m.cycle();
  if (m.phase() != ralc_msgs::EXPLORATION_REGION_DISCOVERY) {
    pending_.reset();
    return;
  }
  if (pending_) {
    Publish(pending_->cycle, pending_->region, std::nullopt, false, "no covariance reply from the pose graph");
    pending_.reset();
  }
  const std::uint32_t region = m.active_region_id();
  const auto robot = pose_.T_map_base();
  if (!robot || keyframes_.empty() || newest_ == 0) {
    Publish(m.cycle(), region, std::nullopt, false, "no pose graph yet");
    return;
  }
  std::optional<region_manager::Rect> box;
  if (options_.restrict_to_region) {
    const auto it = regions_.find(region);
    if (region == 0 || it == regions_.end()) {
      Publish(m.cycle(), region, std::nullopt, false, "no region: candidates count only inside one");
      return;
    }
    box = it->second.bounds;
  }
  Pending p;
  p.cycle = m.cycle();
  p.region = region;
  p.robot = *robot;
  std::size_t tried_count = 0;
  for (Candidate& c : BuildCandidates(keyframes_, options_.candidates)) {
    if (box && !box->Contains({c.pose.x, c.pose.y})) continue;  // outside the region (not listed: most are)
    if (c.keyframe_id == newest_) continue;
    const bool tried = std::any_of(tried_.begin(), tried_.end(), [&](const Pose2& t) {
      return std::hypot(t.x - c.pose.x, t.y - c.pose.y) <= options_.tried_radius_m;
    });
    if (tried) {
      ++tried_count;
      continue;
    }
    p.candidates.push_back(std::move(c));
  }
  if (p.candidates.empty()) {
    Publish(m.cycle(), region, std::nullopt, false,
            "no ALC candidate" + std::string(box ? " in the region" : "") +
                (tried_count == 0 ? "" : " (" + std::to_string(tried_count) + " tried already)"));
    return;
  }
  ralc_msgs::CovarianceRequest q;
  q.header().stamp_ns(ctx_.Now());
  q.header().frame_id("map");
  q.header().seq(req_seq_++);
  q.request_id(m.cycle());
  q.requester(ctx_.name());
  for (const Candidate& c : p.candidates) {
    ralc_msgs::NodePair pair;
    pair.a(newest_);
    pair.b(c.keyframe_id);
    q.pairs().push_back(pair);
  }
  request_pub_->Write(q);
  pending_ = std::move(p);
}

void AlcNode::OnReply(const ralc_msgs::CovarianceReply& m) {
  if (m.requester() != ctx_.name()) return;  // another requester's
  // A reply to a request this planner never made (ids are its cycles): bad data. A late reply to an
  // earlier one is normal and dropped quietly.
  if (m.request_id() > last_cycle_) {
    ctx_.Rejected(common::topics::kCovarianceReply.name, "request_id " + std::to_string(m.request_id()) +
                                                             ": never requested (the latest is " +
                                                             std::to_string(last_cycle_) + ")");
    return;
  }
  if (!pending_ || m.request_id() != pending_->cycle) return;
  ++replies_;
  Pending p = std::move(*pending_);
  pending_.reset();
  std::map<std::uint64_t, Eigen::Matrix<double, 6, 6>> joints;
  for (const auto& jc : m.covariances()) {
    if (!jc.valid()) continue;
    Eigen::Matrix<double, 6, 6> s;
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) s(i, j) = jc.covariance()[6 * i + j];
    }
    if (s.allFinite()) joints[jc.b()] = s;
  }
  // Travel distances: one Dijkstra wavefront from the robot (A*'s path lengths to every cell).
  // Both kept across replies: rebuilt in place, no fresh megabytes per cycle on a large map.
  bool searched = false;
  if (map_) {
    costmap_.Assign(*map_, options_.costmap);
    const int start = costmap_.NearestTraversable(costmap_.CellAt(p.robot.x, p.robot.y), 0.5);
    if (start >= 0) grid::Dijkstra(costmap_, start, &wavefront_), searched = true;
  }
  const grid::Costmap& costmap = costmap_;
  const grid::Wavefront& wf = wavefront_;
  const auto joint = [&](std::uint64_t id) -> std::optional<Eigen::Matrix<double, 6, 6>> {
    const auto it = joints.find(id);
    if (it == joints.end()) return std::nullopt;
    return it->second;
  };
  const auto path_length = [&](const Pose2& t) -> std::optional<double> {
    if (!searched) return std::nullopt;
    const int cell = costmap.NearestTraversable(costmap.CellAt(t.x, t.y), 0.3);
    if (!wf.Reached(cell)) return std::nullopt;
    return static_cast<double>(wf.length[cell]);
  };
  const TargetChoice choice = SelectTarget(p.candidates, p.robot, joint, path_length, nullptr, options_.target);
  char buf[200];
  if (!choice.target) {
    std::snprintf(buf, sizeof buf, "no usable ALC candidate (%zu candidates: %s)", p.candidates.size(),
                  choice.skipped.empty() ? "" : choice.skipped.front().c_str());
    Publish(p.cycle, p.region, std::nullopt, false, buf);
    return;
  }
  const Evaluated& t = *choice.target;
  std::snprintf(buf, sizeof buf,
                "%s: keyframe %llu at (%.2f, %.2f), dU %.1f (threshold %.1f), %.1f m away, %zu of %zu candidates",
                choice.active ? "ALC target" : "ALC inactive", static_cast<unsigned long long>(t.candidate.keyframe_id),
                t.candidate.pose.x, t.candidate.pose.y, t.delta_u, options_.target.du_threshold, t.distance_m,
                choice.evaluated.size(), p.candidates.size());
  Publish(p.cycle, p.region, t, choice.active, buf);
}

}  // namespace ralc::alc_planner
