#include "components/frontier_planner/node/frontier_node.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "components/common/core/topics.h"

namespace ralc::frontier {

namespace topics = common::topics;

const common::config::Schema<FrontierNodeOptions>& FrontierNodeOptions::Schema() {
  static const auto schema =
      common::config::Schema<FrontierNodeOptions>()
          .Nested("planner", &FrontierNodeOptions::planner, FrontierOptions::Schema(), "frontier detection and cost")
          .Field("reached_settle_s", &FrontierNodeOptions::reached_settle_s,
                 "a reached target proposed again this long after is blacklisted for good",
                 common::config::Range<double>{0.0, 600.0});
  return schema;
}

FrontierNode::FrontierNode(runtime::NodeContext& ctx, const FrontierNodeOptions& options)
    : ctx_(ctx), options_(options), planner_(options.planner) {
  proposal_pub_ = ctx_.Advertise<ralc_msgs::PlannerProposal>(topics::kFrontierProposals);
  checkpoint_sub_ = ctx_.Subscribe<ralc_msgs::CheckpointEvent>(
      topics::kCheckpointEvents, [this](const ralc_msgs::CheckpointEvent& m) {
        if (m.kind() != ralc_msgs::CHECKPOINT_RESTORED) return;
        const std::size_t forgotten = planner_.blacklist().size();
        planner_ = FrontierPlanner(options_.planner);
        goals_.clear();
        reached_.clear();
        ctx_.log().info("checkpoint of region {} restored: {} blacklisted places forgotten", m.region_id(), forgotten);
      });
  map_sub_ = ctx_.Subscribe<ralc_msgs::OccupancyGrid>(topics::kGlobalMap, [this](const ralc_msgs::OccupancyGrid& m) {
    if (auto g = grid::FromMsg(m)) {
      map_ = std::move(g);
    } else {
      ctx_.log().warn("global map {}: inconsistent grid, dropped", m.header().seq());
    }
  });
  odom_sub_ = ctx_.Subscribe<ralc_msgs::Odometry>(topics::kOdometry,
                                                  [this](const ralc_msgs::Odometry& m) { pose_.OnOdometry(m); });
  graph_sub_ = ctx_.Subscribe<ralc_msgs::PoseGraph>(topics::kPoseGraph,
                                                    [this](const ralc_msgs::PoseGraph& m) { pose_.OnPoseGraph(m); });
  goal_sub_ = ctx_.Subscribe<ralc_msgs::ExplorationGoal>(topics::kGoal, [this](const ralc_msgs::ExplorationGoal& m) {
    if (m.source() != ralc_msgs::PLANNER_FRONTIER) return;
    const Pose2 t{m.target().x(), m.target().y(), m.target().yaw()};
    goals_[m.goal_id()] = t;
    planner_.SetPrevious(t.x, t.y);
  });
  nav_sub_ = ctx_.Subscribe<ralc_msgs::NavigationStatus>(
      topics::kNavigationStatus, [this](const ralc_msgs::NavigationStatus& m) {
        const auto it = goals_.find(m.goal_id());
        if (it == goals_.end()) return;
        if (m.state() == ralc_msgs::NAV_FAILED) {
          planner_.ReportFailure(it->second.x, it->second.y, "navigation: " + m.message());
          ctx_.log().info("target ({:.2f}, {:.2f}) blacklisted: navigation: {}", it->second.x, it->second.y,
                          m.message());
          ++failures_;
          goals_.erase(it);
        } else if (m.state() == ralc_msgs::NAV_REACHED) {
          // Reached and facing the frontier: a frontier still proposed there once the last look is in
          // the map is one the sensor cannot resolve (the fringe of a wall, a gap it cannot see through).
          reached_.push_back({it->second, ctx_.Now()});
          goals_.erase(it);
        }
      });
  regions_sub_ = ctx_.Subscribe<ralc_msgs::RegionArray>(topics::kRegions, [this](const ralc_msgs::RegionArray& m) {
    // Frontiers count inside the region's reach (what it can still grow to cover); completed ones
    // exclude their rectangle.
    const auto rect = [](const region_manager::Rect& r) { return Rect{r.x_min, r.y_min, r.x_max, r.y_max}; };
    regions_.clear();
    completed_.clear();
    const auto regions = region_manager::RegionsFromMsg(m);
    for (const auto& [id, r] : regions) regions_[id] = rect(r.reach);
    for (const auto& b : region_manager::CompletedBounds(regions)) completed_.push_back(rect(b));
  });
  state_sub_ = ctx_.Subscribe<ralc_msgs::ExplorationState>(
      topics::kExplorationState, [this](const ralc_msgs::ExplorationState& m) { OnState(m); });
}

FrontierNode::~FrontierNode() {
  ctx_.log().info(
      "{} proposals, {} targets blacklisted ({} by navigation failures), scan mean {:.2f} ms, max {:.2f} ms", plans_,
      planner_.blacklist().size(), failures_, plans_ ? scan_ms_total_ / plans_ : 0.0, scan_ms_max_);
}

void FrontierNode::OnState(const ralc_msgs::ExplorationState& m) {
  if (m.cycle() <= last_cycle_) return;
  last_cycle_ = m.cycle();
  if (m.phase() != ralc_msgs::EXPLORATION_REGION_DISCOVERY) return;
  ralc_msgs::PlannerProposal p;
  p.header().stamp_ns(ctx_.Now());
  p.header().frame_id("map");
  p.header().seq(seq_++);
  p.planner(ralc_msgs::PLANNER_FRONTIER);
  p.cycle(m.cycle());
  p.region_id(m.active_region_id());
  const auto robot = pose_.T_map_base();
  if (!map_ || !robot) {
    p.valid(false);
    p.reason(!map_ ? "no map yet" : "no pose yet");
  } else if (m.active_region_id() != 0 && regions_.count(m.active_region_id()) == 0) {
    p.valid(false);
    p.reason("region " + std::to_string(m.active_region_id()) + " not known yet");
  } else {
    // R-ALC: only frontiers inside the explorer's region's reach, none in a completed one; between regions,
    // those outside every completed one.
    std::optional<Rect> region;
    if (m.active_region_id() != 0) region = regions_.at(m.active_region_id());
    Proposal r = planner_.Plan(*map_, *robot, region, completed_);
    // A target reached in an earlier cycle proposed again once the map has settled: blacklist the place
    // for good and plan anew. Before that the robot stays (the same goal again, reached at once).
    const common::TimeNs settle_ns = common::SecondsToNs(options_.reached_settle_s);
    for (int again = 0; again < 3 && r.target() != nullptr; ++again) {
      const Frontier* f = r.target();
      const auto visited = std::find_if(reached_.begin(), reached_.end(), [&](const Reached& v) {
        return std::hypot(v.target.x - f->target_x, v.target.y - f->target_y) <= options_.planner.same_target_m &&
               ctx_.Now() - v.stamp_ns >= settle_ns;
      });
      if (visited == reached_.end()) break;
      planner_.ReportFailure(f->target_x, f->target_y, "reached, and still a frontier", /*for_good=*/true);
      ctx_.log().info("target ({:.2f}, {:.2f}) reached but still a frontier: blacklisted", f->target_x, f->target_y);
      reached_.erase(visited);
      r = planner_.Plan(*map_, *robot, region, completed_);
    }
    ++plans_;
    scan_ms_total_ += r.scan_ms;
    scan_ms_max_ = std::max(scan_ms_max_, r.scan_ms);
    p.reason(std::string(ToString(r.outcome)) + ": " + r.reason);
    if (const Frontier* f = r.target()) {
      p.valid(true);
      p.target().x(f->target_x);
      p.target().y(f->target_y);
      p.target().yaw(std::atan2(f->centroid_y - f->target_y, f->centroid_x - f->target_x));
      // The frontier cell nearest to the centroid: a point of the frontier itself (the centroid of a bent
      // one can lie inside a completed region, where the next region would open for nothing).
      double px = f->centroid_x, py = f->centroid_y, best = std::numeric_limits<double>::infinity();
      for (const int c : f->cells) {
        const double x = map_->CellX(c % map_->width), y = map_->CellY(c / map_->width);
        const double d = std::hypot(x - f->centroid_x, y - f->centroid_y);
        if (d < best) best = d, px = x, py = y;
      }
      p.place().x(px);
      p.place().y(py);
      p.cost(f->cost);
    } else {
      p.valid(false);
    }
    if (r.reason != last_reason_ && (r.outcome != Outcome::kTarget || plans_ % 10 == 1)) {
      ctx_.log().info("cycle {}: {}", m.cycle(), p.reason());
    }
    ctx_.log().debug("cycle {}: {} ({:.2f} ms)", m.cycle(), p.reason(), r.scan_ms);
    last_reason_ = r.reason;
  }
  proposal_pub_->Write(p);
}

}  // namespace ralc::frontier
