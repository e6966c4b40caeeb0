#include "components/region_manager/core/region_manager.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ralc::region_manager {

using common::config::Range;

const common::config::Schema<RegionManagerOptions>& RegionManagerOptions::Schema() {
  static const auto size =
      common::config::Schema<RegionSize>()
          .Field("w_min", &RegionSize::w_min, "W_min: a new region's width (m)", Range<double>{0.5, 100})
          .Field("h_min", &RegionSize::h_min, "H_min: a new region's height (m)", Range<double>{0.5, 100})
          .Field("w_max", &RegionSize::w_max, "W_max: the largest width (m)", Range<double>{0.5, 500})
          .Field("h_max", &RegionSize::h_max, "H_max: the largest height (m)", Range<double>{0.5, 500})
          .Field("radius", &RegionSize::radius, "r: the disc around the robot a region grows to cover (m)",
                 Range<double>{0.1, 50});
  static const auto schema =
      common::config::Schema<RegionManagerOptions>()
          .Nested("size", &RegionManagerOptions::size, size, "region rectangles (paper, Region Definition)")
          .Field("max_anchors", &RegionManagerOptions::max_anchors,
                 "keyframes a completed region keeps in the pose graph", Range<int>{1, 100})
          .Field("marginalize", &RegionManagerOptions::marginalize,
                 "marginalize a completed region's keyframes (false: the ralc-nomarg method)");
  return schema;
}

const char* ToString(RegionPhase p) {
  switch (p) {
    case RegionPhase::kDiscovery: return "discovery";
    case RegionPhase::kRefinement: return "refinement";
    case RegionPhase::kCompleted: return "completed";
  }
  return "?";
}

namespace {

bool Overlap(const Rect& a, const Rect& b) {
  constexpr double kEps = 1e-9;
  return a.x_min < b.x_max - kEps && b.x_min < a.x_max - kEps && a.y_min < b.y_max - kEps && b.y_min < a.y_max - kEps;
}

Rect Shifted(const Rect& r, double dx, double dy) {
  return Rect{r.x_min + dx, r.y_min + dy, r.x_max + dx, r.y_max + dy};
}

}  // namespace

Rect Reach(const Region& r, const RegionSize& size) {
  if (r.phase != RegionPhase::kDiscovery) return r.rect;
  const double w = std::max(size.w_max, r.rect.width()), h = std::max(size.h_max, r.rect.height());
  return Rect{r.rect.x_max - w, r.rect.y_max - h, r.rect.x_min + w, r.rect.y_min + h};
}

Rect PlaceNextRegion(const Point& focus, const std::vector<Rect>& completed, const RegionSize& size) {
  Validate(size);
  Rect r = InitialRect(focus, size);
  // A shift out of one completed region can push into another: a few rounds settle it (each shift keeps
  // the focus inside; a round without a valid shift leaves the overlap).
  for (int round = 0; round < 4; ++round) {
    bool moved = false;
    for (const Rect& c : completed) {
      if (!Overlap(r, c)) continue;
      double best = std::numeric_limits<double>::infinity();
      double bdx = 0, bdy = 0;
      const double shifts[4][2] = {
          {c.x_max - r.x_min, 0}, {c.x_min - r.x_max, 0}, {0, c.y_max - r.y_min}, {0, c.y_min - r.y_max}};
      for (const auto& s : shifts) {
        const Rect t = Shifted(r, s[0], s[1]);
        if (!t.Contains(focus)) continue;
        const double cost = std::abs(s[0]) + std::abs(s[1]);
        if (cost < best) best = cost, bdx = s[0], bdy = s[1];
      }
      if (std::isfinite(best)) {
        r = Shifted(r, bdx, bdy);
        moved = true;
      }
    }
    if (!moved) break;
  }
  return r;
}

RegionManager::RegionManager(const RegionManagerOptions& options) : options_(options) {
  Validate(options_.size);
  if (options_.max_anchors < 1) throw std::invalid_argument("max_anchors must be at least 1");
}

const Region& RegionManager::OpenFirst(const Point& robot, common::TimeNs now) {
  if (!regions_.empty()) throw std::logic_error("region manager: the first region exists already");
  Region r;
  r.id = 1;
  r.rect = InitialRect(robot, options_.size);
  r.opened_ns = now;
  regions_.push_back(r);
  return regions_.back();
}

const Region& RegionManager::OpenNext(const Point& frontier, common::TimeNs now) {
  if (active() != nullptr) throw std::logic_error("region manager: a region is still open");
  Region r;
  r.id = static_cast<std::uint32_t>(regions_.size() + 1);
  r.rect = PlaceNextRegion(frontier, CompletedRects(), options_.size);
  r.opened_ns = now;
  regions_.push_back(r);
  return regions_.back();
}

Region* RegionManager::active_mut() {
  for (auto& r : regions_) {
    if (r.phase != RegionPhase::kCompleted) return &r;
  }
  return nullptr;
}

const Region* RegionManager::active() const { return const_cast<RegionManager*>(this)->active_mut(); }

bool RegionManager::Update(const Point& robot) {
  Region* r = active_mut();
  if (r == nullptr || r->phase != RegionPhase::kDiscovery) return false;
  if (!Reach(*r, options_.size).Contains(robot)) return false;  // on its way to the region
  Rect g = Grow(r->rect, robot, options_.size);
  // No growth into a completed region: a side that grew into one it did not overlap stops at its edge.
  for (const Rect& c : CompletedRects()) {
    if (Overlap(r->rect, c) || !Overlap(g, c)) continue;
    if (g.x_min < r->rect.x_min && c.x_max <= r->rect.x_min) g.x_min = std::max(g.x_min, c.x_max);
    if (g.x_max > r->rect.x_max && c.x_min >= r->rect.x_max) g.x_max = std::min(g.x_max, c.x_min);
    if (g.y_min < r->rect.y_min && c.y_max <= r->rect.y_min) g.y_min = std::max(g.y_min, c.y_max);
    if (g.y_max > r->rect.y_max && c.y_min >= r->rect.y_max) g.y_max = std::min(g.y_max, c.y_min);
  }
  const bool changed =
      g.x_min != r->rect.x_min || g.x_max != r->rect.x_max || g.y_min != r->rect.y_min || g.y_max != r->rect.y_max;
  r->rect = g;
  return changed;
}

bool RegionManager::BeginRefinement(std::uint32_t id) {
  Region* r = active_mut();
  if (r == nullptr || r->id != id || r->phase != RegionPhase::kDiscovery) return false;
  r->phase = RegionPhase::kRefinement;
  return true;
}

bool RegionManager::Complete(std::uint32_t id, common::TimeNs now) {
  Region* r = active_mut();
  if (r == nullptr || r->id != id) return false;
  r->phase = RegionPhase::kCompleted;
  r->completed_ns = now;
  return true;
}

void RegionManager::SetAnchors(std::uint32_t id, const std::vector<std::uint64_t>& anchors) {
  for (auto& r : regions_) {
    if (r.id == id) r.anchors = anchors;
  }
}

bool RegionManager::InsideCompleted(const Point& p) const {
  for (const auto& r : regions_) {
    if (r.phase == RegionPhase::kCompleted && r.rect.Contains(p)) return true;
  }
  return false;
}

std::uint32_t RegionManager::AddKeyframe(std::uint64_t keyframe_id, const Point& p) {
  Region* r = active_mut();
  if (r == nullptr || !r->rect.Contains(p) || InsideCompleted(p)) return 0;
  r->keyframes.push_back(keyframe_id);
  return r->id;
}

std::vector<Rect> RegionManager::CompletedRects() const {
  std::vector<Rect> out;
  for (const auto& r : regions_) {
    if (r.phase == RegionPhase::kCompleted) out.push_back(r.rect);
  }
  return out;
}

std::size_t RegionManager::completed_count() const {
  return static_cast<std::size_t>(std::count_if(regions_.begin(), regions_.end(),
                                                [](const Region& r) { return r.phase == RegionPhase::kCompleted; }));
}

}  // namespace ralc::region_manager
