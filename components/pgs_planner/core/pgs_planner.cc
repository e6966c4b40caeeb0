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
  tour_vertex_.clear();
  closed_.clear();
  skipped_.clear();
  next_ = 0;
  reached_ = 0;
  return_from_ = 0;
  return_skipped_ = 0;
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
  closed_.assign(n, false);
  auto add = [&](std::size_t vertex) {
    tour_.push_back(hull_[vertex]);
    tour_vertex_.push_back(vertex);
  };
  // The hull is counter-clockwise: clockwise is backwards through it.
  add(start);
  if (n > 1 && !options_.closed_loops) {
    // Clockwise to the last vertex before the start, counter-clockwise back along the same edges.
    for (std::size_t k = 1; k < n; ++k) add((start + n - k) % n);
    return_from_ = tour_.size();
    for (std::size_t k = 2; k <= n; ++k) add((start + k) % n);
  } else if (n > 1) {
    for (std::size_t k = 1; k <= n; ++k) add((start + n - k % n) % n);  // clockwise, back to start
    return_from_ = tour_.size();
    // (a segment: there and back is both directions)
    if (n > 2) {
      for (std::size_t k = 1; k <= n; ++k) add((start + k) % n);  // counter-clockwise, back to start
    }
  }
  if (return_from_ == 0) return_from_ = tour_.size();
}

void PgsPlanner::LoopClosed(const Point& where) {
  if (done() || next_ >= return_from_) return;  // the return lap is fixed once it starts
  for (std::size_t i = 0; i < hull_.size(); ++i) {
    if (Dist(hull_[i], where) <= options_.closure_radius_m) closed_[i] = true;
  }
}

void PgsPlanner::TrimReturnLap() {
  // Called after every step: next_ only grows, so it meets return_from_ once.
  if (!options_.slam_aware_return || next_ != return_from_) return;
  std::vector<Point> tour(tour_.begin(), tour_.begin() + static_cast<std::ptrdiff_t>(return_from_));
  std::vector<std::size_t> vertex(tour_vertex_.begin(),
                                  tour_vertex_.begin() + static_cast<std::ptrdiff_t>(return_from_));
  for (std::size_t i = return_from_; i < tour_.size(); ++i) {
    if (closed_[tour_vertex_[i]]) {
      ++return_skipped_;
      continue;
    }
    tour.push_back(tour_[i]);
    vertex.push_back(tour_vertex_[i]);
  }
  tour_ = std::move(tour);
  tour_vertex_ = std::move(vertex);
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
  TrimReturnLap();
}

void PgsPlanner::Unreachable(const std::string& reason) {
  if (done()) return;
  skipped_.push_back({next_, tour_[next_], reason});
  ++next_;
  TrimReturnLap();
}

}  // namespace ralc::pgs_planner
