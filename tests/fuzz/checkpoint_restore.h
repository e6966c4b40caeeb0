#pragma once

// Restores each section of a checkpoint body into a fresh core with default options; a section that is
// restored is then used (snapshotted again, rendered, queried) the way its component goes on with it.

#include <stdexcept>

#include "components/checkpointer/proto/checkpoint.pb.h"
#include "components/mapper/core/global_map.h"
#include "components/pose_graph/backend/backend.h"
#include "components/region_manager/core/region_manager.h"

namespace ralc::fuzz {

inline void RestoreEverySection(const checkpoint::Checkpoint& body) {
  if (body.has_pose_graph()) {
    pose_graph::Backend backend{pose_graph::BackendOptions{}};
    try {
      backend.Restore(body.pose_graph());
      checkpoint::PoseGraphState again;
      backend.Snapshot(&again);
      (void)backend.AllKeyframePoses();
      (void)backend.MapFromOdom();
    } catch (const std::invalid_argument&) {
    }
  }
  if (body.has_map()) {
    mapper::GlobalMap map{mapper::MapperOptions{}};
    try {
      map.Restore(body.map());
      checkpoint::MapState again;
      map.Snapshot(&again);
      (void)map.Render(/*force=*/true);
    } catch (const std::invalid_argument&) {
    }
  }
  if (body.has_regions()) {
    region_manager::RegionManager manager{region_manager::RegionManagerOptions{}};
    try {
      manager.Restore(body.regions());
      checkpoint::RegionState again;
      manager.Snapshot(&again);
    } catch (const std::invalid_argument&) {
    }
  }
}

}  // namespace ralc::fuzz
