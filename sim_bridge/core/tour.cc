#include "sim_bridge/core/tour.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>

#include "components/common/core/errors.h"

namespace ralc::sim {

namespace {
double Wrap(double a) { return std::remainder(a, 2 * M_PI); }
}  // namespace

Tour::Tour(const FloorPlan& plan, const Pose2& start, std::uint64_t seed, double min_clearance_m)
    : plan_(plan), rng_(seed) {
  const std::vector<float> clearance = ClearanceMap(plan);
  ok_.resize(clearance.size());
  for (std::size_t k = 0; k < clearance.size(); ++k) ok_[k] = clearance[k] >= min_clearance_m;
  const int s = Cell(start.x, start.y);
  if (s >= 0 && s < static_cast<int>(ok_.size()) && ok_[s]) reach_ = Bfs(s, -1).first;
}

Tour::Tour(const FloorPlan& plan, const Pose2& start, std::vector<std::pair<double, double>> route,
           double min_clearance_m)
    : Tour(plan, start, 0, min_clearance_m) {
  if (route.empty()) throw common::InputError("", "route", "a route needs at least one point");
  std::vector<bool> reachable(ok_.size(), false);
  for (const int c : reach_) reachable[c] = true;
  for (std::size_t k = 0; k < route.size(); ++k) {
    const auto [x, y] = route[k];
    // The nearest reachable cell within 0.5 m.
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    const int reach_cells = static_cast<int>(std::ceil(0.5 / plan_.resolution_m));
    const int c0 = static_cast<int>(std::floor((x - plan_.origin_x) / plan_.resolution_m));
    const int r0 = static_cast<int>(std::floor((y - plan_.origin_y) / plan_.resolution_m));
    for (int r = r0 - reach_cells; r <= r0 + reach_cells; ++r) {
      for (int c = c0 - reach_cells; c <= c0 + reach_cells; ++c) {
        if (!plan_.InBounds(c, r) || !reachable[r * plan_.width + c]) continue;
        const double d = std::hypot(plan_.CellX(c) - x, plan_.CellY(r) - y);
        if (d < best_d && d <= 0.5) best_d = d, best = r * plan_.width + c;
      }
    }
    if (best < 0) {
      throw common::InputError("", "route[" + std::to_string(k) + "]",
                               "point (" + std::to_string(x) + ", " + std::to_string(y) +
                                   ") is not reachable from the start with " + std::to_string(min_clearance_m) +
                                   " m of clearance");
    }
    route_.push_back(best);
  }
}

std::pair<double, double> Tour::Command(const Pose2& pose) {
  if (path_.empty() || next_ >= path_.size()) {
    if (!path_.empty()) ++targets_;
    Plan(pose);
  }
  if (path_.empty()) return {0.0, 0.5};
  const auto& [wx, wy] = path_[next_];
  const double dx = wx - pose.x, dy = wy - pose.y;
  if (std::hypot(dx, dy) < 0.15) ++next_;
  const double heading = Wrap(std::atan2(dy, dx) - pose.yaw);
  const double w = std::clamp(2.0 * heading, -1.5, 1.5);
  const double v = std::abs(heading) > 0.6 ? 0.0 : 0.3 * std::cos(heading);
  return {v, w};
}

int Tour::Cell(double x, double y) const {
  const int c = static_cast<int>(std::floor((x - plan_.origin_x) / plan_.resolution_m));
  const int r = static_cast<int>(std::floor((y - plan_.origin_y) / plan_.resolution_m));
  if (!plan_.InBounds(c, r)) return -1;
  return r * plan_.width + c;
}

std::pair<std::vector<int>, std::vector<int>> Tour::Bfs(int from, int to) const {
  std::vector<int> parent(ok_.size(), -2), order;
  std::deque<int> q{from};
  parent[from] = -1;
  while (!q.empty()) {
    const int u = q.front();
    q.pop_front();
    order.push_back(u);
    if (u == to) break;
    const int uc = u % plan_.width, ur = u / plan_.width;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int c = uc + dc, r = ur + dr;
        if ((dr == 0 && dc == 0) || !plan_.InBounds(c, r)) continue;
        const int v = r * plan_.width + c;
        if (ok_[v] && parent[v] == -2) {
          parent[v] = u;
          q.push_back(v);
        }
      }
    }
  }
  return {order, parent};
}

bool Tour::PathTo(int from, int to) {
  const auto parent = Bfs(from, to).second;
  if (parent[to] == -2) return false;
  std::vector<std::pair<double, double>> cells;
  for (int v = to; v >= 0; v = parent[v])
    cells.emplace_back(plan_.CellX(v % plan_.width), plan_.CellY(v / plan_.width));
  std::reverse(cells.begin(), cells.end());
  // A waypoint every 0.4 m.
  const std::size_t step = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(0.4 / plan_.resolution_m)));
  for (std::size_t k = 0; k < cells.size(); k += step) path_.push_back(cells[k]);
  path_.push_back(cells.back());
  return true;
}

void Tour::Plan(const Pose2& pose) {
  path_.clear();
  next_ = 0;
  const int s = Cell(pose.x, pose.y);
  if (s < 0 || reach_.empty()) return;
  const int from = ok_[s] ? s : reach_.front();
  if (!route_.empty()) {
    // The route's next point; a point the robot stands on already counts as reached.
    for (std::size_t tries = 0; tries < route_.size(); ++tries) {
      const int t = route_[targets_ % route_.size()];
      if (t != from && PathTo(from, t)) return;
      ++targets_;
    }
    return;
  }
  std::uniform_int_distribution<std::size_t> pick(0, reach_.size() - 1);
  for (int attempt = 0; attempt < 50; ++attempt) {
    const int t = reach_[pick(rng_)];
    const double tx = plan_.CellX(t % plan_.width), ty = plan_.CellY(t / plan_.width);
    if (std::hypot(tx - pose.x, ty - pose.y) < 3.0) continue;
    if (PathTo(from, t)) return;
  }
}

}  // namespace ralc::sim
