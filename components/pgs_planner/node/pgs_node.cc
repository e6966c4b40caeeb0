#include "components/pgs_planner/node/pgs_node.h"

#include <algorithm>
#include <cmath>

#include "components/common/core/topics.h"

namespace ralc::pgs_planner {

namespace topics = common::topics;

const common::config::Schema<PgsNodeOptions>& PgsNodeOptions::Schema() {
  static const auto tour = common::config::Schema<PgsOptions>()
                               .Field("min_vertex_spacing_m", &PgsOptions::min_vertex_spacing_m,
                                      "hull vertices closer than this to the previous kept one are merged",
                                      common::config::Range<double>{0, 10})
                               .Field("max_vertices", &PgsOptions::max_vertices,
                                      "at most this many hull vertices, the least significant dropped first (0: all)",
                                      common::config::Range<int>{0, 1000})
                               .Field("closed_loops", &PgsOptions::closed_loops,
                                      "true: clockwise round, then counter-clockwise round (2n+1 waypoints); "
                                      "false: clockwise through every vertex and back the same way (2n-1)")
                               .Field("slam_aware_return", &PgsOptions::slam_aware_return,
                                      "the return lap only visits the vertices near which the first lap closed no "
                                      "loop (our extension; false: both laps in full, as in the paper)")
                               .Field("closure_radius_m", &PgsOptions::closure_radius_m,
                                      "a loop closed this near a hull vertex counts for it (slam_aware_return)",
                                      common::config::Range<double>{0, 10});
  static const auto schema = common::config::Schema<PgsNodeOptions>().Nested("tour", &PgsNodeOptions::tour, tour,
                                                                             "the hull tour (core/pgs_planner.h)");
  return schema;
}

PgsNode::PgsNode(runtime::NodeContext& ctx, const PgsNodeOptions& options)
    : ctx_(ctx), options_(options), planner_(options.tour) {
  proposal_pub_ = ctx_.Advertise<ralc_msgs::PlannerProposal>(topics::kPgsProposals);
  odom_sub_ = ctx_.Subscribe<ralc_msgs::Odometry>(topics::kOdometry,
                                                  [this](const ralc_msgs::Odometry& m) { pose_.OnOdometry(m); });
  graph_sub_ = ctx_.Subscribe<ralc_msgs::PoseGraph>(topics::kPoseGraph, [this](const ralc_msgs::PoseGraph& m) {
    pose_.OnPoseGraph(m);
    keyframes_.clear();
    for (const auto& n : m.nodes()) {
      keyframes_.push_back({n.T_map_base().x(), n.T_map_base().y()});
      newest_id_ = std::max(newest_id_, n.id());
    }
    // Loops the tour in progress closed: those of keyframes made since it started (the planner marks
    // the hull vertices near them; a closure seen again marks nothing new). Only the SLAM-aware return
    // lap uses them.
    if (!options_.tour.slam_aware_return || !tour_ || planner_.done()) return;
    std::map<std::uint64_t, Point> at;
    for (std::size_t i = 0; i < keyframes_.size(); ++i) at[m.nodes()[i].id()] = keyframes_[i];
    for (const auto& e : m.edges()) {
      if (e.kind() != ralc_msgs::EDGE_LOOP_CLOSURE) continue;
      const std::uint64_t newer = std::max(e.from_id(), e.to_id());
      const auto it = at.find(newer);
      if (newer > tour_start_id_ && it != at.end()) planner_.LoopClosed(it->second);
    }
  });
  regions_sub_ = ctx_.Subscribe<ralc_msgs::RegionArray>(
      topics::kRegions, [this](const ralc_msgs::RegionArray& m) { regions_ = region_manager::RegionsFromMsg(m); });
  goal_sub_ = ctx_.Subscribe<ralc_msgs::ExplorationGoal>(topics::kGoal, [this](const ralc_msgs::ExplorationGoal& m) {
    if (m.source() != ralc_msgs::PLANNER_PGS) return;
    const auto w = planner_.Current();
    if (w && std::hypot(w->position.x - m.target().x(), w->position.y - m.target().y()) < 0.01) goal_id_ = m.goal_id();
  });
  nav_sub_ = ctx_.Subscribe<ralc_msgs::NavigationStatus>(
      topics::kNavigationStatus, [this](const ralc_msgs::NavigationStatus& m) {
        if (goal_id_ == 0 || m.goal_id() != goal_id_) return;
        if (m.state() == ralc_msgs::NAV_REACHED) {
          planner_.Reached();
          ++reached_;
          goal_id_ = 0;
        } else if (m.state() == ralc_msgs::NAV_FAILED || m.state() == ralc_msgs::NAV_CANCELED) {
          planner_.Unreachable("navigation: " + m.message());
          ctx_.log().info("hull vertex skipped: navigation: {}", m.message());
          ++skipped_;
          goal_id_ = 0;
        }
      });
  state_sub_ = ctx_.Subscribe<ralc_msgs::ExplorationState>(
      topics::kExplorationState, [this](const ralc_msgs::ExplorationState& m) { OnState(m); });
}

PgsNode::~PgsNode() { ctx_.log().info("{} tours, {} hull vertices reached, {} skipped", tours_, reached_, skipped_); }

void PgsNode::OnState(const ralc_msgs::ExplorationState& m) {
  if (m.cycle() <= last_cycle_) return;
  last_cycle_ = m.cycle();
  const bool refinement = m.phase() == ralc_msgs::EXPLORATION_REGION_REFINEMENT;
  const bool global = m.phase() == ralc_msgs::EXPLORATION_GLOBAL_STABILIZATION;
  if (!refinement && !global) {
    tour_.reset();
    goal_id_ = 0;
    return;
  }
  ralc_msgs::PlannerProposal p;
  p.header().stamp_ns(ctx_.Now());
  p.header().frame_id("map");
  p.header().seq(seq_++);
  p.planner(ralc_msgs::PLANNER_PGS);
  p.cycle(m.cycle());
  p.region_id(global ? 0 : m.active_region_id());
  const std::pair<int, std::uint32_t> key{static_cast<int>(m.phase()), p.region_id()};
  const auto robot = pose_.T_map_base();
  if (tour_ != key) {
    std::vector<Point> points;
    if (global) {
      points = keyframes_;
    } else if (const auto it = regions_.find(key.second); it != regions_.end()) {
      const region_manager::Rect& b = it->second.bounds;
      for (const Point& k : keyframes_) {
        if (b.Contains({k.x, k.y})) points.push_back(k);
      }
    }
    if (!robot || (!global && regions_.count(key.second) == 0)) {
      p.valid(false);
      p.reason(!robot ? "no pose yet" : "region " + std::to_string(key.second) + " not known yet");
      proposal_pub_->Write(p);
      return;
    }
    planner_.Start(points, {robot->x, robot->y});
    tour_start_id_ = newest_id_;
    tour_ = key;
    goal_id_ = 0;
    ++tours_;
    ctx_.log().info("cycle {}: {} tour over the hull of {} keyframes: {} vertices, {} waypoints", m.cycle(),
                    global ? "global" : "region " + std::to_string(key.second), points.size(), planner_.hull().size(),
                    planner_.tour().size());
  }
  if (const auto w = planner_.Current()) {
    p.valid(true);
    p.target().x(w->position.x);
    p.target().y(w->position.y);
    p.target().yaw(w->yaw);
    p.place(p.target());
    for (std::size_t i = w->index + 1; i < planner_.tour().size(); ++i) {
      ralc_msgs::Pose2D q;
      q.x(planner_.tour()[i].x);
      q.y(planner_.tour()[i].y);
      p.waypoints().push_back(q);
    }
    p.reason("hull vertex " + std::to_string(w->index + 1) + " of " + std::to_string(planner_.tour().size()));
  } else {
    p.valid(false);
    p.done(true);
    std::string reason = "tour done: " + std::to_string(planner_.reached()) + " of " +
                         std::to_string(planner_.tour().size()) + " waypoints reached, " +
                         std::to_string(planner_.skipped().size()) + " skipped";
    if (options_.tour.slam_aware_return) {
      reason += ", " + std::to_string(planner_.return_skipped()) + " left off the return lap (loops closed there)";
    }
    p.reason(reason);
  }
  proposal_pub_->Write(p);
}

}  // namespace ralc::pgs_planner
