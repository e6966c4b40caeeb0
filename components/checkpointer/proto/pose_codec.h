#pragma once

// pose_graph::Pose2 to and from checkpoint.proto's Pose2, for every component's section.

#include "components/checkpointer/proto/checkpoint.pb.h"
#include "components/pose_graph/core/se2.h"

namespace ralc::checkpoint {

inline void PutPose(const pose_graph::Pose2& p, Pose2* out) {
  out->set_x(p.x);
  out->set_y(p.y);
  out->set_theta(p.theta);
}

inline pose_graph::Pose2 GetPose(const Pose2& p) { return pose_graph::Pose2{p.x(), p.y(), p.theta()}; }

}  // namespace ralc::checkpoint
