#include "components/pgs_planner/core/pgs_planner.h"

#include <cmath>
#include <cstddef>
#include <limits>

namespace ralc::pgs_planner {

namespace {

double Dist(const Point& a, const Point& b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace

void PgsPlanner::Start(const std::vector<Point>& keyframes, const Point& robot) {
  hull_.clear();
  tour_.clear();
  skipped_.clear();
  next_ = 0;
  reached_ = 0;
  for (const Point& v : QuickHull(keyframes)) {
    if (!hull_.empty() && Dist(v, hull_.back()) < options_.min_vertex_spacing_m) continue;
    hull_.push_back(v);
  }
  while (hull_.size() > 1 && Dist(hull_.back(), hull_.front()) < options_.min_vertex_spacing_m) hull_.pop_back();
  // At most max_vertices: drop the vertex whose triangle with its neighbours is smallest (the one the
  // hull's shape depends on least; Visvalingam-Whyatt), until few enough are left.
  while (options_.max_vertices >= 3 && hull_.size() > static_cast<std::size_t>(options_.max_vertices)) {
    const std::size_t n = hull_.size();
    std::size_t drop = 0;
    double smallest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      const Point& a = hull_[(i + n - 1) % n];
      const Point& b = hull_[i];
      const Point& c = hull_[(i + 1) % n];
      const double area = 0.5 * std::abs((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
      if (area < smallest) smallest = area, drop = i;
    }
    hull_.erase(hull_.begin() + static_cast<std::ptrdiff_t>(drop));
  }
  if (hull_.empty()) return;
  std::size_t start = 0;
  for (std::size_t i = 1; i < hull_.size(); ++i) {
    if (Dist(hull_[i], robot) < Dist(hull_[start], robot)) start = i;
  }
  const std::size_t n = hull_.size();
  // The hull is counter-clockwise: clockwise is backwards through it.
  tour_.push_back(hull_[start]);
  if (n == 1) return;
  if (!options_.closed_loops) {
    // Clockwise to the last vertex before the start, counter-clockwise back along the same edges.
    for (std::size_t k = 1; k < n; ++k) tour_.push_back(hull_[(start + n - k) % n]);
    for (std::size_t k = 2; k <= n; ++k) tour_.push_back(hull_[(start + k) % n]);
    return;
  }
  for (std::size_t k = 1; k <= n; ++k) tour_.push_back(hull_[(start + n - k % n) % n]);  // clockwise, back to start
  if (n == 2) return;  // a segment: there and back is both directions
  for (std::size_t k = 1; k <= n; ++k) tour_.push_back(hull_[(start + k) % n]);  // counter-clockwise, back to start
}

std::optional<Waypoint> PgsPlanner::Current() const {
  if (done()) return std::nullopt;
  Waypoint w;
  w.index = next_;
  w.position = tour_[next_];
  const Point& from = next_ + 1 < tour_.size() ? tour_[next_] : (next_ > 0 ? tour_[next_ - 1] : tour_[next_]);
  const Point& to = next_ + 1 < tour_.size() ? tour_[next_ + 1] : tour_[next_];
  w.yaw = std::atan2(to.y - from.y, to.x - from.x);
  return w;
}

void PgsPlanner::Reached() {
  if (done()) return;
  ++reached_;
  ++next_;
}

void PgsPlanner::Unreachable(const std::string& reason) {
  if (done()) return;
  skipped_.push_back({next_, tour_[next_], reason});
  ++next_;
}

}  // namespace ralc::pgs_planner
