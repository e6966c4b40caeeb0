#include "components/checkpointer/node/checkpointer_node.h"

#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "components/checkpointer/node/snapshot_responder.h"
#include "components/common/core/topics.h"

#ifndef RALC_VERSION
#define RALC_VERSION "unknown"
#endif
#ifndef RALC_GIT_COMMIT
#define RALC_GIT_COMMIT "unknown"
#endif

namespace ralc::checkpointer {

namespace topics = common::topics;

namespace {

std::int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The checkpoint's section of a component.
google::protobuf::Message* Section(checkpoint::Checkpoint& c, const std::string& component) {
  if (component == "pose_graph") return c.mutable_pose_graph();
  if (component == "mapper") return c.mutable_map();
  if (component == "region_manager") return c.mutable_regions();
  if (component == "explorer") return c.mutable_explorer();
  throw std::invalid_argument("no checkpoint section for component '" + component + "'");
}

}  // namespace

const common::config::Schema<CheckpointerNodeOptions>& CheckpointerNodeOptions::Schema() {
  static const auto schema =
      common::config::Schema<CheckpointerNodeOptions>()
          .Field("dir", &CheckpointerNodeOptions::dir, "where the checkpoint files go (created)")
          .Field("retention", &CheckpointerNodeOptions::retention, "checkpoints that verify kept (0: all)",
                 common::config::Range<int>{0, 100000})
          .Field("timeout_s", &CheckpointerNodeOptions::timeout_s,
                 "wall time to wait for every component's section or confirmation",
                 common::config::Range<double>{0.1, 3600})
          .Field("components", &CheckpointerNodeOptions::components,
                 "the components whose sections make a checkpoint (pose_graph, mapper, region_manager, explorer)")
          .Field("plan", &CheckpointerNodeOptions::plan, "written into each checkpoint's header");
  return schema;
}

CheckpointerNode::CheckpointerNode(runtime::NodeContext& ctx, const CheckpointerNodeOptions& options)
    : ctx_(ctx), options_(options), store_(options.dir, options.retention) {
  // Request ids from the wall clock (microseconds), so that a restarted checkpointer never takes a late
  // reply to its predecessor's request for one of its own.
  next_request_id_ = static_cast<std::uint64_t>(WallNs() / 1000);
  if (options_.components.empty()) throw std::invalid_argument("checkpointer: components is empty");
  request_pub_ = ctx_.Advertise<ralc_msgs::SnapshotRequest>(topics::kSnapshotRequest);
  event_pub_ = ctx_.Advertise<ralc_msgs::CheckpointEvent>(topics::kCheckpointEvents);
  for (const std::string& c : options_.components) {
    reply_subs_.push_back(ctx_.Subscribe<ralc_msgs::SnapshotReply>(
        SnapshotReplyTopic(c), [this](const ralc_msgs::SnapshotReply& m) { OnReply(m); }));
  }
  save_sub_ = ctx_.Subscribe<ralc_msgs::CheckpointSave>(topics::kCheckpointSave,
                                                        [this](const ralc_msgs::CheckpointSave& m) { OnSave(m); });
  recover_sub_ = ctx_.Subscribe<ralc_msgs::CheckpointRecover>(
      topics::kCheckpointRecover, [this](const ralc_msgs::CheckpointRecover& m) { OnRecover(m); });
  ctx_.AddTimer(
      0.2, [this] { OnTimer(); }, common::TimerClock::kWall);
  const auto existing = store_.List();
  ctx_.log().info("checkpoints in {} ({} there already), retention {}, sections of {}", options_.dir, existing.size(),
                  options_.retention, fmt::join(options_.components, ", "));
}

CheckpointerNode::~CheckpointerNode() {
  ctx_.log().info("{} checkpoints saved ({} failed), {} restores ({} failed)", saved_, save_failures_, restored_,
                  restore_failures_);
}

void CheckpointerNode::OnSave(const ralc_msgs::CheckpointSave& m) {
  if (pending_) {
    queued_save_ = m.region_id();
    ctx_.log().info("region {}: save waits for request {}", m.region_id(), pending_->request_id);
    return;
  }
  StartSave(m.region_id());
}

void CheckpointerNode::StartSave(std::uint32_t region_id) {
  Pending p;
  p.request_id = next_request_id_++;
  p.action = ralc_msgs::SNAPSHOT_TAKE;
  p.region_id = region_id;
  p.stamp_ns = ctx_.Now();
  p.deadline_wall_ns = WallNs() + static_cast<std::int64_t>(options_.timeout_s * 1e9);
  pending_ = std::move(p);
  ralc_msgs::SnapshotRequest q;
  q.header().stamp_ns(pending_->stamp_ns);
  q.header().seq(seq_++);
  q.request_id(pending_->request_id);
  q.action(ralc_msgs::SNAPSHOT_TAKE);
  q.region_id(region_id);
  request_pub_->Write(q);
  ctx_.log().info("region {}: checkpoint {} asked of {}", region_id, pending_->request_id,
                  fmt::join(options_.components, ", "));
}

void CheckpointerNode::OnRecover(const ralc_msgs::CheckpointRecover& m) {
  if (pending_) {
    Event(ralc_msgs::CHECKPOINT_RESTORE_FAILED, m.request_id(), 0, 0, "",
          "busy with request " + std::to_string(pending_->request_id));
    ++restore_failures_;
    return;
  }
  std::vector<CheckpointError> skipped;
  auto latest = store_.LoadLatest(&skipped);
  for (const auto& s : skipped) ctx_.log().warn("recovery skips a bad checkpoint: {}", s.what());
  if (!latest) {
    ++restore_failures_;
    Event(ralc_msgs::CHECKPOINT_RESTORE_FAILED, m.request_id(), 0, 0, "",
          "no checkpoint in " + options_.dir + " verifies" + (skipped.empty() ? "" : " (" + skipped[0].fault() + ")"));
    return;
  }
  Pending p;
  p.request_id = next_request_id_++;
  p.action = ralc_msgs::SNAPSHOT_RESTORE;
  p.region_id = latest->header.region_id();
  p.stamp_ns = ctx_.Now();
  p.deadline_wall_ns = WallNs() + static_cast<std::int64_t>(options_.timeout_s * 1e9);
  p.recover_id = m.request_id();
  p.loaded = std::move(*latest);
  pending_ = std::move(p);
  ctx_.log().info("recovery {}: restoring {} (region {}, checkpoint {})", m.request_id(), pending_->loaded.path,
                  pending_->region_id, pending_->loaded.header.sequence());
  for (const std::string& c : options_.components) {
    ralc_msgs::SnapshotRequest q;
    q.header().stamp_ns(pending_->stamp_ns);
    q.header().seq(seq_++);
    q.request_id(pending_->request_id);
    q.action(ralc_msgs::SNAPSHOT_RESTORE);
    q.region_id(pending_->region_id);
    q.component_name(c);
    q.robot(m.robot());
    const std::string bytes = Section(pending_->loaded.body, c)->SerializeAsString();
    q.state().assign(bytes.begin(), bytes.end());
    request_pub_->Write(q);
  }
}

void CheckpointerNode::OnReply(const ralc_msgs::SnapshotReply& m) {
  // Ids are issued in order from next_request_id_: one at or past it was never asked for (bad data); an
  // earlier one is a late reply to a request that ended, dropped quietly.
  if (m.request_id() >= next_request_id_) {
    ctx_.Rejected("checkpoint/snapshot_reply/*", "request_id " + std::to_string(m.request_id()) + ": never requested");
    return;
  }
  if (!pending_ || m.request_id() != pending_->request_id || m.action() != pending_->action) return;
  if (!m.success()) {
    Fail(m.component_name() + ": " + m.message());
    return;
  }
  if (pending_->action == ralc_msgs::SNAPSHOT_TAKE) {
    pending_->sections[m.component_name()] = std::string(m.state().begin(), m.state().end());
  } else if (std::find(pending_->confirmed.begin(), pending_->confirmed.end(), m.component_name()) ==
             pending_->confirmed.end()) {
    pending_->confirmed.push_back(m.component_name());
  }
  if (Missing().empty()) FinishSave();
}

std::vector<std::string> CheckpointerNode::Missing() const {
  std::vector<std::string> missing;
  for (const std::string& c : options_.components) {
    const bool have =
        pending_->action == ralc_msgs::SNAPSHOT_TAKE
            ? pending_->sections.count(c) != 0
            : std::find(pending_->confirmed.begin(), pending_->confirmed.end(), c) != pending_->confirmed.end();
    if (!have) missing.push_back(c);
  }
  return missing;
}

void CheckpointerNode::FinishSave() {
  Pending p = std::move(*pending_);
  pending_.reset();
  if (p.action == ralc_msgs::SNAPSHOT_RESTORE) {
    ++restored_;
    ctx_.log().info("recovery {}: every component restored from region {}'s checkpoint", p.recover_id, p.region_id);
    Event(ralc_msgs::CHECKPOINT_RESTORED, p.recover_id, p.region_id, p.loaded.header.sequence(), p.loaded.path,
          "restored " + std::to_string(options_.components.size()) + " components");
  } else {
    try {
      checkpoint::Checkpoint body;
      for (const auto& [component, bytes] : p.sections) {
        if (!Section(body, component)->ParseFromString(bytes)) {
          throw std::runtime_error(component + "'s section does not parse");
        }
      }
      checkpoint::Header h;
      h.set_software_version(std::string(RALC_VERSION) + " (" + RALC_GIT_COMMIT + ")");
      h.set_stamp_ns(p.stamp_ns);
      h.set_region_id(p.region_id);
      h.set_plan(options_.plan);
      const std::string path = store_.Write(h, body);
      const auto header = ReadCheckpointHeader(path);
      ++saved_;
      ctx_.log().info("region {}: checkpoint {} written: {} ({} bytes; {} nodes, {} submaps, {} regions)", p.region_id,
                      p.request_id, path, header.body_size(), body.pose_graph().nodes_size(), body.map().submaps_size(),
                      body.regions().regions_size());
      Event(ralc_msgs::CHECKPOINT_SAVED, 0, p.region_id, header.sequence(), path, "");
    } catch (const std::exception& e) {
      ++save_failures_;
      ctx_.log().error("region {}: checkpoint {} not written: {}", p.region_id, p.request_id, e.what());
      Event(ralc_msgs::CHECKPOINT_SAVE_FAILED, 0, p.region_id, 0, "", e.what());
    }
  }
  StartQueuedSave();
}

void CheckpointerNode::Fail(const std::string& why) {
  Pending p = std::move(*pending_);
  pending_.reset();
  if (p.action == ralc_msgs::SNAPSHOT_TAKE) {
    ++save_failures_;
    ctx_.log().error("region {}: checkpoint {} not written: {}", p.region_id, p.request_id, why);
    Event(ralc_msgs::CHECKPOINT_SAVE_FAILED, 0, p.region_id, 0, "", why);
  } else {
    ++restore_failures_;
    ctx_.log().error("recovery {}: restore of {} failed: {}", p.recover_id, p.loaded.path, why);
    Event(ralc_msgs::CHECKPOINT_RESTORE_FAILED, p.recover_id, p.region_id, p.loaded.header.sequence(), p.loaded.path,
          why);
  }
  StartQueuedSave();
}

void CheckpointerNode::StartQueuedSave() {
  if (!queued_save_) return;
  const std::uint32_t r = *queued_save_;
  queued_save_.reset();
  StartSave(r);
}

void CheckpointerNode::OnTimer() {
  if (!pending_ || WallNs() < pending_->deadline_wall_ns) return;
  std::string missing;
  for (const auto& c : Missing()) missing += (missing.empty() ? "" : ", ") + c;
  Fail("no answer within " + std::to_string(options_.timeout_s) + " s from " + missing);
}

void CheckpointerNode::Event(ralc_msgs::CheckpointEventKind kind, std::uint64_t request_id, std::uint32_t region_id,
                             std::uint64_t sequence, const std::string& path, const std::string& message) {
  ralc_msgs::CheckpointEvent e;
  e.header().stamp_ns(ctx_.Now());
  e.header().seq(event_seq_++);
  e.kind(kind);
  e.request_id(request_id);
  e.region_id(region_id);
  e.checkpoint_sequence(sequence);
  e.path(path);
  e.message(message);
  event_pub_->Write(e);
}

}  // namespace ralc::checkpointer
