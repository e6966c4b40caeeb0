#pragma once

// exploration/regions as the planning nodes read it, and the rectangle conversions the region manager
// writes it with: one place for the message <-> core mapping.

#include <cstdint>
#include <map>
#include <vector>

#include "components/region_manager/core/region_manager.h"
#include "idl/ralc_msgs.h"

namespace ralc::region_manager {

ralc_msgs::Rect2D ToMsg(const Rect& r);
Rect FromMsg(const ralc_msgs::Rect2D& m);
ralc_msgs::RegionPhase ToMsg(RegionPhase p);
RegionPhase FromMsg(ralc_msgs::RegionPhase p);

struct RegionView {
  Rect bounds;
  Rect reach;  // discovery: what the region can still grow to cover; the bounds otherwise
  RegionPhase phase = RegionPhase::kDiscovery;
};

// The regions of a RegionArray by id.
std::map<std::uint32_t, RegionView> RegionsFromMsg(const ralc_msgs::RegionArray& m);

// The bounds of the completed ones.
std::vector<Rect> CompletedBounds(const std::map<std::uint32_t, RegionView>& regions);

}  // namespace ralc::region_manager
