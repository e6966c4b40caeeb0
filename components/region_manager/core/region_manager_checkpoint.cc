// RegionManager::Snapshot / Restore: the regions as checkpoint.proto's RegionState (issue #8).
#include <stdexcept>
#include <string>

#include "components/checkpointer/proto/checkpoint.pb.h"
#include "components/region_manager/core/region_manager.h"

namespace ralc::region_manager {

namespace {

checkpoint::RegionPhase Put(RegionPhase p) {
  switch (p) {
    case RegionPhase::kDiscovery: return checkpoint::REGION_DISCOVERY;
    case RegionPhase::kRefinement: return checkpoint::REGION_REFINEMENT;
    case RegionPhase::kCompleted: return checkpoint::REGION_COMPLETED;
  }
  return checkpoint::REGION_DISCOVERY;
}

RegionPhase Get(checkpoint::RegionPhase p, std::uint32_t id) {
  switch (p) {
    case checkpoint::REGION_DISCOVERY: return RegionPhase::kDiscovery;
    case checkpoint::REGION_REFINEMENT: return RegionPhase::kRefinement;
    case checkpoint::REGION_COMPLETED: return RegionPhase::kCompleted;
    default:
      throw std::invalid_argument("region " + std::to_string(id) + ": unknown phase " +
                                  std::to_string(static_cast<int>(p)));
  }
}

}  // namespace

void RegionManager::Snapshot(checkpoint::RegionState* out) const {
  out->Clear();
  for (const Region& r : regions_) {
    auto* m = out->add_regions();
    m->set_id(r.id);
    m->set_min_x(r.rect.x_min);
    m->set_min_y(r.rect.y_min);
    m->set_max_x(r.rect.x_max);
    m->set_max_y(r.rect.y_max);
    m->set_phase(Put(r.phase));
    for (auto k : r.keyframes) m->add_keyframes(k);
    for (auto a : r.anchors) m->add_anchors(a);
    m->set_opened_ns(r.opened_ns);
    m->set_completed_ns(r.completed_ns);
  }
}

void RegionManager::Restore(const checkpoint::RegionState& s) {
  std::vector<Region> regions;
  for (int i = 0; i < s.regions_size(); ++i) {
    const auto& m = s.regions(i);
    Region r;
    r.id = m.id();
    if (r.id != static_cast<std::uint32_t>(i + 1)) {
      throw std::invalid_argument("region " + std::to_string(r.id) + " where region " + std::to_string(i + 1) +
                                  " was expected (ids run 1, 2, ...)");
    }
    r.rect = Rect{m.min_x(), m.min_y(), m.max_x(), m.max_y()};
    if (!(r.rect.width() > 0) || !(r.rect.height() > 0)) {
      throw std::invalid_argument("region " + std::to_string(r.id) + ": an empty rectangle");
    }
    r.phase = Get(m.phase(), r.id);
    if (r.phase != RegionPhase::kCompleted && i + 1 != s.regions_size()) {
      throw std::invalid_argument("region " + std::to_string(r.id) + " is open but not the last");
    }
    r.keyframes.assign(m.keyframes().begin(), m.keyframes().end());
    r.anchors.assign(m.anchors().begin(), m.anchors().end());
    r.opened_ns = m.opened_ns();
    r.completed_ns = m.completed_ns();
    regions.push_back(std::move(r));
  }
  regions_ = std::move(regions);
}

}  // namespace ralc::region_manager
