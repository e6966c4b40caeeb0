#include "components/region_manager/node/region_inputs.h"

namespace ralc::region_manager {

ralc_msgs::Rect2D ToMsg(const Rect& r) {
  ralc_msgs::Rect2D m;
  m.min_x(r.x_min);
  m.min_y(r.y_min);
  m.max_x(r.x_max);
  m.max_y(r.y_max);
  return m;
}

Rect FromMsg(const ralc_msgs::Rect2D& m) { return Rect{m.min_x(), m.min_y(), m.max_x(), m.max_y()}; }

ralc_msgs::RegionPhase ToMsg(RegionPhase p) {
  switch (p) {
    case RegionPhase::kDiscovery: return ralc_msgs::REGION_DISCOVERY;
    case RegionPhase::kRefinement: return ralc_msgs::REGION_REFINEMENT;
    case RegionPhase::kCompleted: return ralc_msgs::REGION_COMPLETED;
  }
  return ralc_msgs::REGION_DISCOVERY;
}

RegionPhase FromMsg(ralc_msgs::RegionPhase p) {
  switch (p) {
    case ralc_msgs::REGION_DISCOVERY: return RegionPhase::kDiscovery;
    case ralc_msgs::REGION_REFINEMENT: return RegionPhase::kRefinement;
    case ralc_msgs::REGION_COMPLETED: return RegionPhase::kCompleted;
  }
  return RegionPhase::kDiscovery;
}

std::map<std::uint32_t, RegionView> RegionsFromMsg(const ralc_msgs::RegionArray& m) {
  std::map<std::uint32_t, RegionView> out;
  for (const auto& r : m.regions())
    out[r.id()] = RegionView{FromMsg(r.bounds()), FromMsg(r.reach()), FromMsg(r.phase())};
  return out;
}

std::vector<Rect> CompletedBounds(const std::map<std::uint32_t, RegionView>& regions) {
  std::vector<Rect> out;
  for (const auto& [id, r] : regions) {
    if (r.phase == RegionPhase::kCompleted) out.push_back(r.bounds);
  }
  return out;
}

}  // namespace ralc::region_manager
