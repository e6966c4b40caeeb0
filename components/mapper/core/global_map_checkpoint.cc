// GlobalMap::Snapshot / Restore: the mapper's state as checkpoint.proto's MapState (issue #8).
#include <cmath>
#include <stdexcept>
#include <string>

#include "components/checkpointer/core/grid_codec.h"
#include "components/checkpointer/proto/checkpoint.pb.h"
#include "components/checkpointer/proto/pose_codec.h"
#include "components/mapper/core/global_map.h"

namespace ralc::mapper {

using checkpoint::GetPose;
using checkpoint::PutPose;

void GlobalMap::Snapshot(checkpoint::MapState* out) const {
  SnapshotPlacement(out);
  for (const auto& [id, e] : submaps_) {
    auto* m = out->add_submaps();
    m->set_submap_id(e.submap.submap_id);
    m->set_keyframe_id(e.submap.keyframe_id);
    checkpointer::PutGrid(e.submap.grid, m->mutable_grid());
    m->set_placed(e.pose.has_value());
    if (e.pose) PutPose(*e.pose, m->mutable_pose());
  }
  checkpointer::PutGrid(last_, out->mutable_global());
  out->set_dirty(dirty_);
}

void GlobalMap::SnapshotPlacement(checkpoint::MapState* out) const {
  out->Clear();
  for (const auto& [id, p] : keyframes_) {
    auto* k = out->add_keyframes();
    k->set_id(id);
    PutPose(p, k->mutable_pose());
  }
  for (const auto& [id, a] : attached_) {
    auto* m = out->add_attached();
    m->set_id(id);
    m->set_to(a.to);
    PutPose(a.relative, m->mutable_relative());
  }
}

namespace {

Pose2 FinitePose(const checkpoint::Pose2& p, const std::string& what) {
  const Pose2 q = GetPose(p);
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.theta)) {
    throw std::invalid_argument(what + ": a pose that is not finite");
  }
  return q;
}

}  // namespace

void GlobalMap::ReadPlacement(const checkpoint::MapState& s, std::map<std::uint64_t, Pose2>* keyframes,
                              std::map<std::uint64_t, Attachment>* attached) {
  for (const auto& k : s.keyframes()) (*keyframes)[k.id()] = FinitePose(k.pose(), "keyframe " + std::to_string(k.id()));
  for (const auto& a : s.attached()) {
    (*attached)[a.id()] = Attachment{a.to(), FinitePose(a.relative(), "attachment of " + std::to_string(a.id()))};
  }
}

void GlobalMap::RestorePlacement(const checkpoint::MapState& s) {
  std::map<std::uint64_t, Pose2> keyframes;
  std::map<std::uint64_t, Attachment> attached;
  ReadPlacement(s, &keyframes, &attached);
  keyframes_ = std::move(keyframes);
  attached_ = std::move(attached);
}

void GlobalMap::Restore(const checkpoint::MapState& s) {
  std::map<std::uint64_t, Entry> submaps;
  for (const auto& m : s.submaps()) {
    Entry e;
    e.submap.submap_id = m.submap_id();
    e.submap.keyframe_id = m.keyframe_id();
    try {
      e.submap.grid = checkpointer::GetGrid(m.grid());
    } catch (const std::invalid_argument& ex) {
      throw std::invalid_argument("submap " + std::to_string(m.submap_id()) + ": " + ex.what());
    }
    CheckGrid(e.submap.grid, m.submap_id());
    if (m.placed()) e.pose = FinitePose(m.pose(), "submap " + std::to_string(m.submap_id()));
    if (!submaps.emplace(m.submap_id(), std::move(e)).second) {
      throw std::invalid_argument("submap " + std::to_string(m.submap_id()) + " twice");
    }
  }
  // Far-apart placements would make the next render allocate their whole span (found by
  // fuzz_checkpoint_state: 3 TB).
  CheckSpan(SpannedCells(submaps), "the checkpoint");
  std::map<std::uint64_t, Pose2> keyframes;
  std::map<std::uint64_t, Attachment> attached;
  ReadPlacement(s, &keyframes, &attached);
  GridData last = checkpointer::GetGrid(s.global());

  submaps_ = std::move(submaps);  // drawn again from scratch at the next render
  sums_ = Sums{};
  keyframes_ = std::move(keyframes);
  attached_ = std::move(attached);
  last_ = std::move(last);
  dirty_ = s.dirty();
}

}  // namespace ralc::mapper
