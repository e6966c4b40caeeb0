#include "sim_bridge/core/walls.h"

#include <map>

namespace ralc::sim {

std::vector<CellRect> MergeSolidCells(const FloorPlan& plan) {
  std::vector<CellRect> done;
  // Open rectangles by their column span, still growing upwards.
  std::map<std::pair<int, int>, CellRect> open, next;
  for (int r = 0; r < plan.height; ++r) {
    next.clear();
    for (int c = 0; c < plan.width;) {
      if (!plan.Solid(c, r)) {
        ++c;
        continue;
      }
      const int start = c;
      while (c < plan.width && plan.Solid(c, r)) ++c;
      const std::pair<int, int> span{start, c};
      auto it = open.find(span);
      if (it != open.end()) {
        CellRect rect = it->second;
        rect.row1 = r + 1;
        next.emplace(span, rect);
        open.erase(it);
      } else {
        next.emplace(span, CellRect{start, r, c, r + 1});
      }
    }
    for (const auto& [span, rect] : open) done.push_back(rect);
    open.swap(next);
  }
  for (const auto& [span, rect] : open) done.push_back(rect);
  return done;
}

}  // namespace ralc::sim
