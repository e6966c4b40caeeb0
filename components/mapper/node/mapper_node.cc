#include "components/mapper/node/mapper_node.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <stdexcept>

#include "components/checkpointer/proto/checkpoint.pb.h"
#include "components/common/core/errors.h"
#include "components/common/core/files.h"
#include "components/common/core/topics.h"
#include "components/common/runtime/lockstep_client.h"
#include "components/pose_graph/core/io.h"

namespace ralc::mapper {

namespace topics = common::topics;
using common::config::Range;

const common::config::Schema<MapperNodeOptions>& MapperNodeOptions::Schema() {
  static const auto schema =
      common::config::Schema<MapperNodeOptions>()
          .Nested("map", &MapperNodeOptions::map, MapperOptions::Schema(), "the global map")
          .Field("publish_period_s", &MapperNodeOptions::publish_period_s,
                 "mapping/global_map at most this often (when it changed)", Range<double>{0.05, 600.0})
          .Field("export_stem", &MapperNodeOptions::export_stem,
                 "write <stem>.pgm and <stem>.yaml (map_server) when the process ends")
          .Field("export_period_s", &MapperNodeOptions::export_period_s,
                 "with export_stem: also every this long while the map changes (0: only at the end)",
                 Range<double>{0.0, 86400.0})
          .Choice("pose_source", &MapperNodeOptions::pose_source,
                  "submaps at the pose graph's poses, or at the ground truth's (the evaluation's reference map)",
                  {"pose_graph", "ground_truth"})
          .Field("keyframes_csv", &MapperNodeOptions::keyframes_csv,
                 "pose_source ground_truth: write the keyframe poses used here when the process ends")
          .Field("state_file", &MapperNodeOptions::state_file,
                 "keep where the keyframes are here (rewritten when keyframes are marginalized); a restarted "
                 "process takes it back");
  return schema;
}

MapperNode::MapperNode(runtime::NodeContext& ctx, const MapperNodeOptions& options)
    : ctx_(ctx), options_(options), map_(options.map) {
  if (ctx_.restarts() > 0) LoadPlacement();
  if (options_.pose_source != "ground_truth") map_pub_ = ctx_.Advertise<ralc_msgs::OccupancyGrid>(topics::kGlobalMap);
  submap_sub_ = ctx_.Subscribe<ralc_msgs::Submap>(topics::kSubmap, [this](const ralc_msgs::Submap& m) {
    const auto& g = m.grid();
    SubmapIn s;
    s.submap_id = m.submap_id();
    s.keyframe_id = m.keyframe_id();
    s.grid = GridData{
        g.resolution_m(), static_cast<int>(g.width()), static_cast<int>(g.height()), g.origin().x(), g.origin().y(),
        g.data()};
    try {  // the map checks the grid (GlobalMap::CheckGrid) and the span it would make
      map_.AddSubmap(std::move(s));
    } catch (const std::invalid_argument& e) {
      ctx_.log().warn("{}: dropped", e.what());
      return;
    }
    ++submaps_in_;
    if (rejoin_wait_) rejoin_wait_->Received(std::string(topics::kSubmap.name), m.header().seq());
  });
  if (options_.pose_source == "ground_truth") {
    keyframe_sub_ = ctx_.Subscribe<ralc_msgs::Keyframe>(topics::kKeyframe, [this](const ralc_msgs::Keyframe& m) {
      pending_[m.keyframe_id()] = m.header().stamp_ns();
      stamps_[m.keyframe_id()] = m.header().stamp_ns();
      ResolvePending();
    });
    truth_sub_ =
        ctx_.Subscribe<ralc_msgs::PoseStamped2D>(topics::kGroundTruth, [this](const ralc_msgs::PoseStamped2D& m) {
          truth_[m.header().stamp_ns()] = Pose2{m.pose().x(), m.pose().y(), m.pose().yaw()};
          ResolvePending();
        });
  } else {
    graph_sub_ = ctx_.Subscribe<ralc_msgs::PoseGraph>(topics::kPoseGraph, [this](const ralc_msgs::PoseGraph& m) {
      if (m.stats().restore_id() < restore_id_) {
        // From before the checkpoint restore (published before the pose graph's own, delivered after
        // ours): its keyframes after the checkpoint are abandoned. Taken, they would be placed, and then,
        // missing from the restored graph, attached as if marginalized: the abandoned stretch (the clutter
        // that made the robot recover) back in the map for good.
        if (stale_graphs_++ == 0) {
          ctx_.log().info("dropped a pose graph from before restore {} (its restore {})", restore_id_,
                          m.stats().restore_id());
        }
        return;
      }
      std::map<std::uint64_t, Pose2> poses;
      std::set<std::uint64_t> anchors;
      for (const auto& n : m.nodes()) {
        const auto& p = n.T_map_base();
        if (std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.yaw())) {
          poses[n.id()] = Pose2{p.x(), p.y(), p.yaw()};
          if (n.is_anchor()) anchors.insert(n.id());
        }
      }
      map_.SetKeyframePoses(poses, /*complete=*/true, anchors);
      ++graphs_in_;
      if (map_.attached_count() != saved_attached_) SavePlacement();
      if (rejoin_wait_) rejoin_wait_->Received(std::string(topics::kPoseGraph.name), m.header().seq());
    });
    // The map of the run is checkpointed; the reference mapper's (ground truth) is not.
    snapshots_ = std::make_unique<checkpointer::SnapshotResponder>(
        ctx_, "mapper",
        [this] {
          checkpoint::MapState s;
          map_.Snapshot(&s);
          return s.SerializeAsString();
        },
        [this](const std::string& bytes, const ralc_msgs::SnapshotRequest& q) {
          checkpoint::MapState s;
          if (!s.ParseFromString(bytes)) throw std::invalid_argument("the map's state does not parse");
          map_.Restore(s);  // throws, changing nothing, on a malformed state
          restore_id_ = q.request_id();
          stale_graphs_ = 0;
          ctx_.log().info("restored: {} submaps, {} placed", map_.submap_count(), map_.placed_count());
          republish_ = true;  // the restored map goes out at the next publish period
          SavePlacement();    // a restart goes on from the restored placement (and restore id)
        });
  }
  ctx_.AddTimer(options_.publish_period_s, [this] { OnTimer(); });
  if (ctx_.restarts() > 0) StartRejoin();
}

void MapperNode::SavePlacement() {
  saved_attached_ = map_.attached_count();
  if (options_.state_file.empty()) return;
  checkpoint::MapState s;
  map_.SnapshotPlacement(&s);
  s.set_restore_id(restore_id_);
  try {
    common::ReplaceFile(options_.state_file, s.SerializeAsString());
  } catch (const std::exception& e) {
    ctx_.log().warn("state_file: {} (a restart will not place the marginalized keyframes' submaps)", e.what());
  }
}

void MapperNode::LoadPlacement() {
  if (options_.state_file.empty()) return;
  std::ifstream in(options_.state_file, std::ios::binary);
  if (!in) return;  // nothing was marginalized before the restart
  checkpoint::MapState s;
  try {
    if (!s.ParseFromIstream(&in)) throw std::invalid_argument("does not parse");
    map_.RestorePlacement(s);
    restore_id_ = s.restore_id();
    saved_attached_ = map_.attached_count();
    ctx_.log().info("restart {}: {} keyframe poses and {} attachments taken back from {}", ctx_.restarts(),
                    s.keyframes_size(), s.attached_size(), options_.state_file);
  } catch (const std::exception& e) {
    ctx_.log().error("restart {}: {} does not restore ({}); the submaps of marginalized keyframes stay unplaced",
                     ctx_.restarts(), options_.state_file, e.what());
  }
}

void MapperNode::StartRejoin() {
  // A restarted mapper (docs/faults.md) takes the map back from the running stack: mapping/submap is
  // durable (its writer, sensing, keeps every submap it sent and sends them to a late joiner) and
  // slam/pose_graph latched. Under lockstep the run waits until both have come up to the tick's
  // watermarks (at most kRejoinWallWaitS of wall time); running free they arrive as they come.
  ctx_.log().info("restart {}: taking the submaps back from mapping/submap's history", ctx_.restarts());
  if (ctx_.lockstep() == nullptr) return;
  rejoin_wait_.emplace(
      std::vector<std::string>{std::string(topics::kSubmap.name), std::string(topics::kPoseGraph.name)},
      kRejoinWallWaitS);
  rejoin_wait_->HoldAcks(*ctx_.lockstep(), [this](const std::vector<std::string>& late) {
    for (const auto& l : late) {
      ctx_.log().warn("restart {}: {} did not come within {:.0f} s", ctx_.restarts(), l, kRejoinWallWaitS);
    }
    ctx_.log().info("restart {}: {} submaps taken back ({} placed)", ctx_.restarts(), map_.submap_count(),
                    map_.placed_count());
    republish_ = true;
  });
}

MapperNode::~MapperNode() {
  WriteKeyframesCsv();
  ctx_.log().info("{} submap messages ({} submaps, {} placed), {} pose graphs, {} renders", submaps_in_,
                  map_.submap_count(), map_.placed_count(), graphs_in_, renders_);
  if (!options_.export_stem.empty()) {
    try {
      const auto g = map_.Render(true);
      ExportMapServer(*g, options_.export_stem, options_.map);
      ctx_.log().info("map exported to {}.pgm / .yaml ({} x {} cells)", options_.export_stem, g->width, g->height);
    } catch (const std::exception& e) {
      ctx_.log().warn("export failed: {}", e.what());
    }
  }
}

void MapperNode::ResolvePending() {
  // A keyframe's pose is the ground truth sample at its stamp (keyframes are at camera frames, which are
  // ground-truth ticks); a keyframe whose stamp the ground truth passed without a sample takes the nearest.
  bool changed = false;
  for (auto it = pending_.begin(); it != pending_.end();) {
    const auto after = truth_.lower_bound(it->second);
    if (after == truth_.end()) {
      ++it;
      continue;
    }
    auto best = after;
    if (after != truth_.begin() && it->second - std::prev(after)->first < after->first - it->second)
      best = std::prev(after);
    poses_[it->first] = best->second;
    changed = true;
    it = pending_.erase(it);
  }
  // Keep the ground truth from the oldest pending stamp on (all of it when nothing waits: 1 s back).
  const common::TimeNs keep = pending_.empty()
                                  ? (truth_.empty() ? 0 : truth_.rbegin()->first - common::SecondsToNs(1.0))
                                  : std::min_element(
                                        pending_.begin(), pending_.end(),
                                        [](const auto& a, const auto& b) {
                                          return a.second < b.second;
                                        })->second -
                                        common::SecondsToNs(0.1);
  truth_.erase(truth_.begin(), truth_.lower_bound(keep));
  if (changed) map_.SetKeyframePoses(poses_);
}

void MapperNode::WriteKeyframesCsv() const {
  if (options_.keyframes_csv.empty()) return;
  std::vector<pose_graph::KeyframeRow> rows;
  for (const auto& [id, p] : poses_) {
    const auto stamp = stamps_.find(id);
    rows.push_back({id, stamp != stamps_.end() ? stamp->second : 0, p});
  }
  try {
    common::ReplaceFile(options_.keyframes_csv, pose_graph::KeyframesCsv(rows));
  } catch (const std::exception& e) {
    ctx_.log().warn("{}", e.what());
  }
}

void MapperNode::OnTimer() {
  const common::TimeNs now = ctx_.Now();
  const bool export_due = !options_.export_stem.empty() && options_.export_period_s > 0 &&
                          (!last_export_ns_ || now - *last_export_ns_ >= common::SecondsToNs(options_.export_period_s));
  const bool reference = options_.pose_source == "ground_truth";
  if (reference && !export_due) return;  // the reference renders only to be exported
  const auto g = map_.Render(republish_);
  republish_ = false;
  if (!g) return;
  ++renders_;
  if (export_due) {
    try {
      ExportMapServer(*g, options_.export_stem, options_.map);
    } catch (const std::exception& e) {
      ctx_.log().warn("periodic export failed: {}", e.what());
    }
    WriteKeyframesCsv();  // the map and its poses together, should the process not reach its end
    last_export_ns_ = now;
  }
  if (reference) return;
  ralc_msgs::OccupancyGrid m;
  m.header().stamp_ns(now);
  m.header().frame_id("map");
  m.header().seq(seq_++);
  m.resolution_m(static_cast<float>(g->resolution_m));
  m.width(static_cast<std::uint32_t>(g->width));
  m.height(static_cast<std::uint32_t>(g->height));
  m.origin().x(g->origin_x);
  m.origin().y(g->origin_y);
  m.origin().yaw(0.0);
  m.data(g->data);
  map_pub_->Write(m);
}

}  // namespace ralc::mapper
