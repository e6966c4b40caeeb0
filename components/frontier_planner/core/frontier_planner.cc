#include "components/frontier_planner/core/frontier_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <tuple>

namespace ralc::frontier {

using common::config::Range;

const common::config::Schema<FrontierOptions>& FrontierOptions::Schema() {
  static const auto schema =
      common::config::Schema<FrontierOptions>()
          .Nested("costmap", &FrontierOptions::costmap, grid::CostmapOptions::Schema(), "inflation for C_L")
          .Field("beta_angle", &FrontierOptions::beta_angle, "beta_1: metres per radian of turn", Range<double>{0, 100})
          .Field("beta_switch", &FrontierOptions::beta_switch, "beta_3: metres a change of target costs",
                 Range<double>{0, 100})
          .Field("beta_gain", &FrontierOptions::beta_gain, "beta_4: metres per frontier cell", Range<double>{0, 10})
          .Field("min_frontier_cells", &FrontierOptions::min_frontier_cells, "smaller frontiers are ignored",
                 Range<int>{1, 10000})
          .Field("max_cluster_extent_m", &FrontierOptions::max_cluster_extent_m,
                 "longer frontiers are cut into clusters of at most this", Range<double>{0.2, 100})
          .Field("reach_radius_m", &FrontierOptions::reach_radius_m,
                 "a target is a reachable cell within this of the frontier", Range<double>{0.05, 10})
          .Field("same_target_m", &FrontierOptions::same_target_m, "a target this close to the previous is the same",
                 Range<double>{0, 10})
          .Field("blacklist_radius_m", &FrontierOptions::blacklist_radius_m, "around a blacklisted target",
                 Range<double>{0, 10})
          .Field("max_failures", &FrontierOptions::max_failures,
                 "a blacklisted place is retried when nothing else is left until it failed this often",
                 Range<int>{1, 1000})
          .Field("unreachable_cycles", &FrontierOptions::unreachable_cycles,
                 "a cluster unreachable this many cycles in a row is blacklisted", Range<int>{1, 1000})
          .Field("max_pocket_m2", &FrontierOptions::max_pocket_m2,
                 "enclosed unknown pockets smaller than this make no frontier (0: all do)", Range<double>{0, 1000})
          .Field("target_persistence_cycles", &FrontierOptions::target_persistence_cycles,
                 "the previous target is kept while its frontier is missing this many cycles in a row",
                 Range<int>{0, 1000});
  return schema;
}

const char* ToString(Outcome o) {
  switch (o) {
    case Outcome::kTarget: return "target";
    case Outcome::kNoFrontier: return "no frontier";
    case Outcome::kNoReachableFrontier: return "no reachable frontier";
    case Outcome::kNoMap: return "no map";
    case Outcome::kRobotNotInMap: return "robot not in the map";
  }
  return "?";
}

namespace {

bool IsFrontierCell(const grid::Costmap& m, const std::vector<bool>& ignored, int cell) {
  if (!m.Free(cell)) return false;
  const auto& g = m.grid();
  const int c = cell % g.width, r = cell / g.width;
  for (const auto& [dc, dr] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
    // Unknown, or observed too little to be free or occupied (the fringe of what the sensor saw) unless
    // that is an obstacle's fringe (rays grazing a wall or furniture: no further look resolves it).
    if (!g.InBounds(c + dc, r + dr)) continue;
    const int v = g.Index(c + dc, r + dr);
    if (m.Free(v) || m.Occupied(v) || (!ignored.empty() && ignored[v])) continue;
    if (!m.Obstacle(v)) return true;
  }
  return false;
}

// The known free cell nearest to `cell` within `radius_m`, or -1.
int NearestFree(const grid::Costmap& m, int cell, double radius_m) {
  if (cell < 0) return -1;
  if (m.Free(cell)) return cell;
  const auto& g = m.grid();
  const int reach = static_cast<int>(std::ceil(radius_m / g.resolution_m));
  const int c0 = cell % g.width, r0 = cell / g.width;
  int best = -1, best_d2 = reach * reach + 1;
  for (int r = r0 - reach; r <= r0 + reach; ++r) {
    for (int c = c0 - reach; c <= c0 + reach; ++c) {
      const int d2 = (c - c0) * (c - c0) + (r - r0) * (r - r0);
      if (d2 < best_d2 && g.InBounds(c, r) && m.Free(g.Index(c, r))) best = g.Index(c, r), best_d2 = d2;
    }
  }
  return best;
}

// Cuts a frontier along its principal axis into pieces no longer than `max_extent_m`.
std::vector<std::vector<int>> Split(const grid::OccupancyGrid& g, const std::vector<int>& cells, double max_extent_m) {
  double mx = 0, my = 0;
  for (const int c : cells) mx += c % g.width, my += c / g.width;
  mx /= cells.size();
  my /= cells.size();
  double sxx = 0, sxy = 0, syy = 0;
  for (const int c : cells) {
    const double dx = c % g.width - mx, dy = c / g.width - my;
    sxx += dx * dx, sxy += dx * dy, syy += dy * dy;
  }
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const double ax = std::cos(angle), ay = std::sin(angle);
  std::vector<double> t(cells.size());
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    t[i] = (cells[i] % g.width - mx) * ax + (cells[i] / g.width - my) * ay;
    lo = std::min(lo, t[i]), hi = std::max(hi, t[i]);
  }
  const double extent_m = (hi - lo + 1) * g.resolution_m;
  const int pieces = std::max(1, static_cast<int>(std::ceil(extent_m / max_extent_m)));
  std::vector<std::vector<int>> out(pieces);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const int k = std::min(pieces - 1, static_cast<int>((t[i] - lo) / (hi - lo + 1) * pieces));
    out[k].push_back(cells[i]);
  }
  out.erase(std::remove_if(out.begin(), out.end(), [](const auto& v) { return v.empty(); }), out.end());
  return out;
}

}  // namespace

std::vector<bool> SmallUnknownPockets(const grid::Costmap& m, double max_area_m2) {
  const auto& g = m.grid();
  std::vector<bool> out(m.size(), false);
  if (max_area_m2 <= 0) return out;
  const auto max_cells = static_cast<std::size_t>(max_area_m2 / (g.resolution_m * g.resolution_m));
  std::vector<bool> seen(m.size(), false);
  std::vector<int> component, stack;
  for (int start = 0; start < m.size(); ++start) {
    if (seen[start] || m.Free(start) || m.Occupied(start)) continue;
    component.clear();
    stack.assign(1, start);
    seen[start] = true;
    bool border = false;
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      component.push_back(p);
      const int c = p % g.width, r = p / g.width;
      border |= c == 0 || r == 0 || c == g.width - 1 || r == g.height - 1;
      for (const auto& [dc, dr] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        if (!g.InBounds(c + dc, r + dr)) continue;
        const int v = g.Index(c + dc, r + dr);
        if (!seen[v] && !m.Free(v) && !m.Occupied(v)) {
          seen[v] = true;
          stack.push_back(v);
        }
      }
    }
    if (!border && component.size() < max_cells) {
      for (const int p : component) out[p] = true;
    }
  }
  return out;
}

std::vector<std::vector<int>> DetectFrontiers(const grid::Costmap& m, int start, const std::vector<bool>& ignored) {
  std::vector<std::vector<int>> frontiers;
  if (start < 0 || start >= m.size() || !m.Free(start)) return frontiers;
  const auto& g = m.grid();
  // WFD's four lists as marks: map-open / map-closed share `map_seen`, frontier-open / frontier-closed
  // share `frontier_seen`.
  std::vector<bool> map_seen(m.size(), false), frontier_seen(m.size(), false);
  std::deque<int> map_queue{start};
  map_seen[start] = true;
  while (!map_queue.empty()) {
    const int p = map_queue.front();
    map_queue.pop_front();
    if (!frontier_seen[p] && IsFrontierCell(m, ignored, p)) {
      // Extract the whole frontier p belongs to.
      std::vector<int> frontier;
      std::deque<int> fq{p};
      frontier_seen[p] = true;
      while (!fq.empty()) {
        const int q = fq.front();
        fq.pop_front();
        frontier.push_back(q);
        const int qc = q % g.width, qr = q / g.width;
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc) {
            if ((dr == 0 && dc == 0) || !g.InBounds(qc + dc, qr + dr)) continue;
            const int v = g.Index(qc + dc, qr + dr);
            if (!frontier_seen[v] && IsFrontierCell(m, ignored, v)) {
              frontier_seen[v] = true;
              fq.push_back(v);
            }
          }
        }
      }
      frontiers.push_back(std::move(frontier));
    }
    const int pc = p % g.width, pr = p / g.width;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        if ((dr == 0 && dc == 0) || !g.InBounds(pc + dc, pr + dr)) continue;
        const int v = g.Index(pc + dc, pr + dr);
        if (!map_seen[v] && m.Free(v)) {
          map_seen[v] = true;
          map_queue.push_back(v);
        }
      }
    }
  }
  return frontiers;
}

FrontierPlanner::FrontierPlanner(const FrontierOptions& options) : options_(options) {}

void FrontierPlanner::ReportFailure(double x, double y, const std::string& reason, bool for_good) {
  for (auto& b : blacklist_) {
    if (std::hypot(b.x - x, b.y - y) <= options_.blacklist_radius_m) {
      b.failures = for_good ? std::max(b.failures, options_.max_failures) : b.failures + 1;
      b.reason = reason;
      return;
    }
  }
  blacklist_.push_back({x, y, reason, for_good ? options_.max_failures : 1});
}

void FrontierPlanner::SetPrevious(double x, double y) {
  if (previous_ && std::hypot(previous_->first - x, previous_->second - y) <= options_.same_target_m) return;
  previous_ = std::pair{x, y};
  previous_centroid_ = {x, y};
  previous_missing_ = 0;
}

const BlacklistEntry* FrontierPlanner::Blacklisted(double x, double y) const {
  for (const auto& b : blacklist_) {
    if (std::hypot(b.x - x, b.y - y) <= options_.blacklist_radius_m) return &b;
  }
  return nullptr;
}

Proposal FrontierPlanner::Plan(const grid::OccupancyGrid& map, const Pose2& robot, const std::optional<Rect>& region,
                               const std::vector<Rect>& excluded) {
  const auto t0 = std::chrono::steady_clock::now();
  Proposal out;
  if (map.width == 0 || map.height == 0) {
    out.reason = "no map yet";
    return out;
  }
  costmap_.Assign(map, options_.costmap);
  const grid::Costmap& m = costmap_;
  const int robot_cell = m.CellAt(robot.x, robot.y);
  const int free_start = NearestFree(m, robot_cell, 0.5);
  const int start = m.NearestTraversable(robot_cell, 0.5);
  if (free_start < 0 || start < 0) {
    out.outcome = Outcome::kRobotNotInMap;
    char buf[160];
    std::snprintf(buf, sizeof buf, "robot at (%.2f, %.2f) has no %s cell within 0.5 m", robot.x, robot.y,
                  free_start < 0 ? "known free" : "traversable");
    out.reason = buf;
    return out;
  }
  // Frontiers, restricted to the region, without the tiny ones; clusters.
  std::size_t raw = 0, small = 0;
  for (auto& f : DetectFrontiers(m, free_start, SmallUnknownPockets(m, options_.max_pocket_m2))) {
    ++raw;
    if (region || !excluded.empty()) {
      f.erase(std::remove_if(f.begin(), f.end(),
                             [&](int c) {
                               // Not a structured binding: clang 14 cannot capture one (the fuzz build).
                               const std::pair<double, double> centre = m.Centre(c);
                               const double x = centre.first, y = centre.second;
                               if (region && !region->Contains(x, y)) return true;
                               return std::any_of(excluded.begin(), excluded.end(),
                                                  [&](const Rect& e) { return e.Contains(x, y); });
                             }),
              f.end());
    }
    if (static_cast<int>(f.size()) < options_.min_frontier_cells) {
      small += f.empty() ? 0 : 1;
      continue;
    }
    for (auto& piece : Split(map, f, options_.max_cluster_extent_m)) {
      Frontier fr;
      fr.cells = std::move(piece);
      for (const int c : fr.cells) {
        const auto [x, y] = m.Centre(c);
        fr.centroid_x += x, fr.centroid_y += y;
      }
      fr.centroid_x /= fr.cells.size();
      fr.centroid_y /= fr.cells.size();
      fr.gain = static_cast<double>(fr.cells.size());
      out.frontiers.push_back(std::move(fr));
    }
  }
  // One wavefront from the robot: path lengths to every target.
  grid::Dijkstra(m, start, &wavefront_);
  const grid::Wavefront& wf = wavefront_;
  const int reach = static_cast<int>(std::ceil(options_.reach_radius_m / map.resolution_m));
  const double r2 = 1.0 * reach * reach;
  std::vector<std::pair<std::pair<double, double>, int>> streak;
  std::vector<std::size_t> soft;  // candidates blacklisted for now
  double best_cost = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < out.frontiers.size(); ++i) {
    Frontier& f = out.frontiers[i];
    // The reached traversable cell nearest the centroid within reach of the cluster's cells.
    int target = -1;
    double target_d = 1e300;
    const std::size_t stride = std::max<std::size_t>(1, f.cells.size() / 30);
    for (std::size_t k = 0; k < f.cells.size(); k += stride) {
      const int c0 = f.cells[k] % map.width, r0 = f.cells[k] / map.width;
      for (int r = r0 - reach; r <= r0 + reach; ++r) {
        for (int c = c0 - reach; c <= c0 + reach; ++c) {
          if (!map.InBounds(c, r) || 1.0 * (c - c0) * (c - c0) + 1.0 * (r - r0) * (r - r0) > r2) continue;
          const int v = map.Index(c, r);
          if (!wf.Reached(v)) continue;
          const double d = std::hypot(map.CellX(c) - f.centroid_x, map.CellY(r) - f.centroid_y);
          if (d < target_d) target_d = d, target = v;
        }
      }
    }
    if (target < 0) {
      f.reason = "unreachable: no traversable cell within " + std::to_string(options_.reach_radius_m).substr(0, 4) +
                 " m of it is reachable from the robot";
      // Count the streak; blacklist after unreachable_cycles.
      int n = 1;
      for (const auto& [centre, count] : unreachable_streak_) {
        if (std::hypot(centre.first - f.centroid_x, centre.second - f.centroid_y) <= options_.same_target_m)
          n = count + 1;
      }
      streak.push_back({{f.centroid_x, f.centroid_y}, n});
      if (n == options_.unreachable_cycles) {
        ReportFailure(f.centroid_x, f.centroid_y, f.reason + " (" + std::to_string(n) + " cycles)");
      }
      continue;
    }
    std::tie(f.target_x, f.target_y) = m.Centre(target);
    const BlacklistEntry* b = Blacklisted(f.target_x, f.target_y);
    if (b == nullptr) b = Blacklisted(f.centroid_x, f.centroid_y);
    if (b != nullptr && b->failures >= options_.max_failures) {
      f.reason = "blacklisted (" + std::to_string(b->failures) + " failures): " + b->reason;
      continue;
    }
    if (b != nullptr) {
      f.reason = "blacklisted for now (" + std::to_string(b->failures) + " of " +
                 std::to_string(options_.max_failures) +
                 " failures; tried again when nothing else is left): " + b->reason;
      soft.push_back(i);
    }
    f.reachable = b == nullptr;
    f.path_length_m = wf.length[target];
    // The heading of the first 0.5 m of the path.
    const std::vector<int> path = wf.PathTo(target);
    const auto [sx, sy] = m.Centre(path.front());
    double hx = sx, hy = sy;
    for (const int c : path) {
      std::tie(hx, hy) = m.Centre(c);
      if (std::hypot(hx - sx, hy - sy) >= 0.5) break;
    }
    f.turn_rad = path.size() > 1 ? std::abs(pose_graph::WrapAngle(std::atan2(hy - sy, hx - sx) - robot.theta)) : 0.0;
    f.switch_cost =
        previous_ && std::hypot(previous_->first - f.target_x, previous_->second - f.target_y) <= options_.same_target_m
            ? 0.0
            : (previous_ ? 1.0 : 0.0);
    f.cost = f.path_length_m + options_.beta_angle * f.turn_rad + options_.beta_switch * f.switch_cost -
             options_.beta_gain * f.gain;
    if (b == nullptr && f.cost < best_cost) best_cost = f.cost, out.best = i;
  }
  // The previous target's frontier missing from this map update: keep going there for a few cycles.
  bool kept = false;
  const bool same_region = region.has_value() == last_region_.has_value() &&
                           (!region || (region->min_x == last_region_->min_x && region->min_y == last_region_->min_y &&
                                        region->max_x == last_region_->max_x && region->max_y == last_region_->max_y));
  last_region_ = region;
  // Nor when the excluded rectangles changed (a region just completed: its frontiers are gone for good).
  const bool same_excluded =
      excluded.size() == last_excluded_.size() &&
      std::equal(excluded.begin(), excluded.end(), last_excluded_.begin(), [](const Rect& a, const Rect& b) {
        return a.min_x == b.min_x && a.min_y == b.min_y && a.max_x == b.max_x && a.max_y == b.max_y;
      });
  last_excluded_ = excluded;
  if (previous_ && same_region && same_excluded) {
    const bool present = std::any_of(out.frontiers.begin(), out.frontiers.end(),
                                     [](const Frontier& f) { return f.reachable && f.switch_cost == 0.0; });
    const int cell = m.CellAt(previous_->first, previous_->second);
    const BlacklistEntry* b = Blacklisted(previous_->first, previous_->second);
    if (present) {
      previous_missing_ = 0;
    } else if (previous_missing_ < options_.target_persistence_cycles && cell >= 0 && wf.Reached(cell) &&
               b == nullptr) {
      ++previous_missing_;
      Frontier f;
      f.centroid_x = previous_centroid_.first;
      f.centroid_y = previous_centroid_.second;
      f.target_x = previous_->first;
      f.target_y = previous_->second;
      f.reachable = true;
      f.path_length_m = wf.length[cell];
      f.cost = f.path_length_m;
      out.frontiers.push_back(f);
      out.best = out.frontiers.size() - 1;
      best_cost = f.cost;
      kept = true;
    }
  }
  // Nothing else left: the places blacklisted for now get another chance.
  bool retry = false;
  if (!std::isfinite(best_cost)) {
    for (const std::size_t i : soft) {
      if (out.frontiers[i].cost < best_cost) best_cost = out.frontiers[i].cost, out.best = i, retry = true;
    }
    if (retry) out.frontiers[out.best].reachable = true;
  }
  unreachable_streak_ = std::move(streak);
  char buf[256];
  if (out.frontiers.empty()) {
    out.outcome = Outcome::kNoFrontier;
    std::snprintf(buf, sizeof buf, "no frontier%s (%zu found, %zu smaller than %d cells)",
                  region ? " in the region" : "", raw, small, options_.min_frontier_cells);
  } else if (!std::isfinite(best_cost)) {
    out.outcome = Outcome::kNoReachableFrontier;
    std::snprintf(buf, sizeof buf, "no reachable frontier (%zu clusters: %s)", out.frontiers.size(),
                  out.frontiers.front().reason.c_str());
  } else {
    out.outcome = Outcome::kTarget;
    const Frontier& f = out.frontiers[out.best];
    previous_ = std::pair{f.target_x, f.target_y};
    previous_centroid_ = {f.centroid_x, f.centroid_y};
    if (kept) {
      std::snprintf(buf, sizeof buf,
                    "target (%.2f, %.2f) kept: its frontier is missing from this map (%d of %d cycles), path %.2f m",
                    f.target_x, f.target_y, previous_missing_, options_.target_persistence_cycles, f.path_length_m);
    } else {
      std::snprintf(buf, sizeof buf,
                    "target (%.2f, %.2f): C = %.2f (path %.2f m, turn %.2f rad, switch %.0f, gain %.0f cells) of %zu "
                    "clusters%s",
                    f.target_x, f.target_y, f.cost, f.path_length_m, f.turn_rad, f.switch_cost, f.gain,
                    out.frontiers.size(), retry ? "; a place blacklisted for now, tried again" : "");
    }
  }
  out.reason = buf;
  out.scan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace ralc::frontier
