#include "components/region_manager/node/region_manager_node.h"

#include <google/protobuf/util/json_util.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "components/checkpointer/proto/checkpoint.pb.h"
#include "components/common/core/files.h"
#include "components/common/core/topics.h"

namespace ralc::region_manager {

namespace topics = common::topics;

const common::config::Schema<RegionManagerNodeOptions>& RegionManagerNodeOptions::Schema() {
  static const auto schema =
      common::config::Schema<RegionManagerNodeOptions>()
          .Nested("regions", &RegionManagerNodeOptions::regions, RegionManagerOptions::Schema(),
                  "region sizes, anchors, marginalization")
          .Nested("checkpoint", &RegionManagerNodeOptions::checkpoint, CheckpointRequestOptions::Schema(),
                  "a completed region's save, asked again until the checkpointer reports it")
          .Field("report_json", &RegionManagerNodeOptions::report_json, "write the regions here when the process ends")
          .Field("state_file", &RegionManagerNodeOptions::state_file,
                 "keep the regions here (rewritten at every change); a restarted process takes them back");
  return schema;
}

RegionManagerNode::RegionManagerNode(runtime::NodeContext& ctx, const RegionManagerNodeOptions& options)
    : ctx_(ctx), options_(options), manager_(options.regions), saves_(options.checkpoint) {
  regions_pub_ = ctx_.Advertise<ralc_msgs::RegionArray>(topics::kRegions);
  marg_pub_ = ctx_.Advertise<ralc_msgs::MarginalizeRequest>(topics::kMarginalizeRequest);
  odom_sub_ = ctx_.Subscribe<ralc_msgs::Odometry>(topics::kOdometry, [this](const ralc_msgs::Odometry& m) {
    pose_.OnOdometry(m);
    if (const auto p = pose_.T_map_base(); p && manager_.Update({p->x, p->y})) {
      const Rect& r = manager_.active()->rect;
      ctx_.log().debug("region {} grown to [{:.2f}, {:.2f}] x [{:.2f}, {:.2f}]", manager_.active()->id, r.x_min,
                       r.x_max, r.y_min, r.y_max);
    }
  });
  graph_sub_ =
      ctx_.Subscribe<ralc_msgs::PoseGraph>(topics::kPoseGraph, [this](const ralc_msgs::PoseGraph& m) { OnGraph(m); });
  state_sub_ = ctx_.Subscribe<ralc_msgs::ExplorationState>(
      topics::kExplorationState, [this](const ralc_msgs::ExplorationState& m) { OnState(m); });
  proposal_sub_ = ctx_.Subscribe<ralc_msgs::PlannerProposal>(
      topics::kFrontierProposals, [this](const ralc_msgs::PlannerProposal& m) { OnProposal(m); });
  result_sub_ = ctx_.Subscribe<ralc_msgs::MarginalizeResult>(
      topics::kMarginalizeResult, [this](const ralc_msgs::MarginalizeResult& m) {
        if (!m.success()) {
          ctx_.log().warn("marginalization of region {} failed: {}", m.region_id(), m.message());
        } else {
          ++marginalize_ok_;
          removed_total_ += m.removed_count();
          if (!m.anchor_ids().empty()) manager_.SetAnchors(m.region_id(), m.anchor_ids());
          ctx_.log().info("region {} marginalized: {}", m.region_id(), m.message());
        }
        if (m.region_id() == checkpoint_pending_) {
          RequestCheckpoint(m.region_id(), m.success() ? "marginalized" : "marginalization failed");
        }
      });
  save_pub_ = ctx_.Advertise<ralc_msgs::CheckpointSave>(topics::kCheckpointSave);
  events_sub_ = ctx_.Subscribe<ralc_msgs::CheckpointEvent>(topics::kCheckpointEvents,
                                                           [this](const ralc_msgs::CheckpointEvent& e) {
                                                             if (e.kind() == ralc_msgs::CHECKPOINT_SAVED)
                                                               saves_.Saved(e.region_id());
                                                           });
  ctx_.AddTimer(1.0, [this] { OnSaveTimer(); });
  snapshots_ = std::make_unique<checkpointer::SnapshotResponder>(
      ctx_, "region_manager",
      [this] {
        checkpoint::RegionState s;
        manager_.Snapshot(&s);
        return s.SerializeAsString();
      },
      [this](const std::string& bytes, const ralc_msgs::SnapshotRequest& q) {
        checkpoint::RegionState s;
        if (!s.ParseFromString(bytes)) throw std::invalid_argument("the regions' state does not parse");
        manager_.Restore(s);  // throws, changing nothing, on a malformed state
        restore_id_ = q.request_id();
        checkpoint_pending_ = 0;
        saves_.Clear();
        ctx_.log().info("restored: {} regions, {} completed", manager_.regions().size(), manager_.completed_count());
        Publish();
      });
  if (ctx_.restarts() > 0) LoadState();
}

void RegionManagerNode::SaveState() {
  if (options_.state_file.empty()) return;
  checkpoint::RegionState regions;
  manager_.Snapshot(&regions);
  std::string regions_json;
  if (!google::protobuf::util::MessageToJsonString(regions, &regions_json).ok()) return;
  const auto unconfirmed = saves_.unconfirmed();
  const nlohmann::json j = {{"regions", nlohmann::json::parse(regions_json)},
                            {"seen_keyframes", seen_keyframes_},
                            {"restore_id", restore_id_},
                            {"last_cycle", last_cycle_},
                            {"completion_cycle", completion_cycle_},
                            {"final_marginalized", final_marginalized_},
                            {"checkpoint_pending", checkpoint_pending_},
                            {"save_unconfirmed", unconfirmed ? *unconfirmed : 0},
                            {"marginalize_requests", marginalize_requests_},
                            {"marginalize_served", marginalize_ok_},
                            {"keyframes_removed", removed_total_}};
  const std::string text = j.dump() + "\n";
  if (text == saved_state_) return;
  try {
    common::ReplaceFile(options_.state_file, text);
    saved_state_ = text;
  } catch (const std::exception& e) {
    if (!state_write_failed_) ctx_.log().warn("state_file: {} (a restart will not take the regions back)", e.what());
    state_write_failed_ = true;
  }
}

void RegionManagerNode::LoadState() {
  // A restarted region manager (docs/faults.md) takes the regions back from the state file its earlier
  // run kept (its exploration/regions died with it: a latched topic's history is its writer's).
  if (options_.state_file.empty()) {
    ctx_.log().warn("restart {}: no state_file configured; the regions start anew", ctx_.restarts());
    return;
  }
  try {
    std::ifstream in(options_.state_file);
    if (!in) throw std::runtime_error("cannot read " + options_.state_file);
    const nlohmann::json j = nlohmann::json::parse(in);
    checkpoint::RegionState regions;
    if (!google::protobuf::util::JsonStringToMessage(j.at("regions").dump(), &regions).ok()) {
      throw std::runtime_error("its regions do not parse");
    }
    manager_.Restore(regions);  // std::invalid_argument, nothing changed, unless they are consistent
    seen_keyframes_ = j.at("seen_keyframes").get<std::set<std::uint64_t>>();
    restore_id_ = j.value("restore_id", std::uint64_t{0});
    // (Not last_cycle: a restarted explorer counts its cycles from 0 again.)
    completion_cycle_ = j.at("completion_cycle").get<std::uint32_t>();
    final_marginalized_ = j.at("final_marginalized").get<bool>();
    checkpoint_pending_ = j.at("checkpoint_pending").get<std::uint32_t>();
    rejoin_save_ = j.at("save_unconfirmed").get<std::uint32_t>();
    marginalize_requests_ = j.at("marginalize_requests").get<std::uint32_t>();
    marginalize_ok_ = j.at("marginalize_served").get<std::uint32_t>();
    removed_total_ = j.at("keyframes_removed").get<std::uint64_t>();
  } catch (const std::exception& e) {
    manager_ = RegionManager(options_.regions);
    seen_keyframes_.clear();
    ctx_.log().error("restart {}: the state file {} does not restore ({}); the regions start anew", ctx_.restarts(),
                     options_.state_file, e.what());
    return;
  }
  // What the earlier run was waiting for, asked again at the explorer's next cycle (once the new
  // writers have matched): a marginalization's result (marginalizing a region again removes nothing the
  // second time), or a save the checkpointer had not reported.
  rejoin_pending_ = checkpoint_pending_ != 0 || rejoin_save_ != 0;
  const Region* active = manager_.active();
  ctx_.log().info("restart {}: {} regions taken back from {} ({} completed, active {}, {} keyframes seen)",
                  ctx_.restarts(), manager_.regions().size(), options_.state_file, manager_.completed_count(),
                  active != nullptr ? active->id : 0, seen_keyframes_.size());
}

void RegionManagerNode::RequestCheckpoint(std::uint32_t region_id, const char* why) {
  checkpoint_pending_ = 0;
  saves_.Asked(region_id, ctx_.Now());
  PublishSave(region_id);
  ctx_.log().info("region {}: checkpoint requested ({})", region_id, why);
}

void RegionManagerNode::OnSaveTimer() {
  const auto due = saves_.Poll(ctx_.Now());
  if (!due) return;
  if (due->give_up) {
    ctx_.log().error(
        "region {}: no checkpoint reported saved after {} asks; the latest checkpoint stays an older "
        "region's",
        due->region_id, due->attempt);
    return;
  }
  ctx_.log().warn("region {}: no checkpoint reported saved within {:.0f} s: asked again ({} of {})", due->region_id,
                  options_.checkpoint.retry_s, due->attempt, options_.checkpoint.attempts);
  PublishSave(due->region_id);
}

void RegionManagerNode::PublishSave(std::uint32_t region_id) {
  ralc_msgs::CheckpointSave q;
  q.header().stamp_ns(ctx_.Now());
  q.header().frame_id("map");
  q.header().seq(save_seq_++);
  q.region_id(region_id);
  save_pub_->Write(q);
}

RegionManagerNode::~RegionManagerNode() {
  ctx_.log().info("{} regions ({} completed), {} marginalize requests ({} served, {} keyframes removed)",
                  manager_.regions().size(), manager_.completed_count(), marginalize_requests_, marginalize_ok_,
                  removed_total_);
  if (options_.report_json.empty()) return;
  nlohmann::json regions = nlohmann::json::array();
  for (const auto& r : manager_.regions()) {
    regions.push_back({{"id", r.id},
                       {"phase", ToString(r.phase)},
                       {"rect", {r.rect.x_min, r.rect.y_min, r.rect.x_max, r.rect.y_max}},
                       {"keyframes", r.keyframes.size()},
                       {"anchors", r.anchors},
                       {"opened_s", common::NsToSeconds(r.opened_ns)},
                       {"completed_s", common::NsToSeconds(r.completed_ns)}});
  }
  const nlohmann::json report = {{"regions", regions},
                                 {"completed", manager_.completed_count()},
                                 {"marginalize", options_.regions.marginalize},
                                 {"marginalize_requests", marginalize_requests_},
                                 {"marginalize_served", marginalize_ok_},
                                 {"keyframes_removed", removed_total_}};
  std::ofstream out(options_.report_json);
  out << report.dump(1) << "\n";
  if (!out) ctx_.log().warn("cannot write {}", options_.report_json);
}

void RegionManagerNode::OnGraph(const ralc_msgs::PoseGraph& m) {
  // From before the checkpoint restore (in flight): its robot pose and keyframes are the abandoned run's
  // (as in the mapper).
  if (m.stats().restore_id() < restore_id_) return;
  pose_.OnPoseGraph(m);
  for (const auto& n : m.nodes()) {
    if (!seen_keyframes_.insert(n.id()).second) continue;
    manager_.AddKeyframe(n.id(), {n.T_map_base().x(), n.T_map_base().y()});
  }
}

void RegionManagerNode::MarginalizeCompleted(const char* why) {
  if (!options_.regions.marginalize) return;
  for (const auto& r : manager_.regions()) {
    if (r.phase != RegionPhase::kCompleted) continue;
    ralc_msgs::MarginalizeRequest q;
    q.header().stamp_ns(ctx_.Now());
    q.header().frame_id("map");
    q.header().seq(marg_seq_++);
    q.region_id(r.id);
    q.bounds(ToMsg(r.rect));
    q.max_anchors(static_cast<std::uint32_t>(options_.regions.max_anchors));
    marg_pub_->Write(q);
    ++marginalize_requests_;
    ctx_.log().debug("marginalize request for region {} ({})", r.id, why);
  }
}

void RegionManagerNode::OnState(const ralc_msgs::ExplorationState& m) {
  if (m.cycle() <= last_cycle_) return;
  last_cycle_ = m.cycle();
  if (rejoin_pending_) {
    rejoin_pending_ = false;
    if (checkpoint_pending_ != 0) MarginalizeCompleted("restart");
    if (rejoin_save_ != 0 && checkpoint_pending_ == 0) RequestCheckpoint(rejoin_save_, "asked again after a restart");
  }
  const auto robot = pose_.T_map_base();
  const Region* active = manager_.active();
  switch (m.phase()) {
    case ralc_msgs::EXPLORATION_REGION_DISCOVERY:
      if (manager_.regions().empty() && robot) {
        const Region& r = manager_.OpenFirst({robot->x, robot->y}, ctx_.Now());
        ctx_.log().info("cycle {}: region 1 opened at the dock: [{:.2f}, {:.2f}] x [{:.2f}, {:.2f}]", m.cycle(),
                        r.rect.x_min, r.rect.x_max, r.rect.y_min, r.rect.y_max);
      }
      break;
    case ralc_msgs::EXPLORATION_REGION_REFINEMENT:
      if (active != nullptr && manager_.BeginRefinement(m.active_region_id())) {
        ctx_.log().info("cycle {}: region {} in refinement ({} keyframes)", m.cycle(), active->id,
                        active->keyframes.size());
      }
      break;
    case ralc_msgs::EXPLORATION_FINISHED:
      // The exploration is over: what the global tour and the return added inside completed regions goes
      // too (the explorer publishes its final state for two cycles before the stack stops).
      if (!final_marginalized_ && manager_.completed_count() > 0) {
        final_marginalized_ = true;
        MarginalizeCompleted("at the end");
      }
      break;
    default: break;
  }
  active = manager_.active();
  if (active != nullptr && m.completed_regions() > manager_.completed_count()) {
    const std::uint32_t id = active->id;
    const std::size_t kfs = active->keyframes.size();
    manager_.Complete(id, ctx_.Now());
    completion_cycle_ = m.cycle();
    ctx_.log().info("cycle {}: region {} completed ({} keyframes){}", m.cycle(), id, kfs,
                    options_.regions.marginalize ? "; marginalizing" : "");
    MarginalizeCompleted("completion");
    if (options_.regions.marginalize) {
      checkpoint_pending_ = id;  // saved once its marginalization is done
    } else {
      RequestCheckpoint(id, "completed");
    }
  }
  Publish();
}

void RegionManagerNode::OnProposal(const ralc_msgs::PlannerProposal& m) {
  if (manager_.regions().empty() || manager_.active() != nullptr) return;
  if (m.region_id() != 0 || !m.valid() || m.cycle() <= completion_cycle_) return;
  const Point focus{m.place().x(), m.place().y()};
  const Region& r = manager_.OpenNext(focus, ctx_.Now());
  ctx_.log().info(
      "cycle {}: region {} opened towards the frontier at ({:.2f}, {:.2f}): [{:.2f}, {:.2f}] x [{:.2f}, {:.2f}]",
      m.cycle(), r.id, focus.x, focus.y, r.rect.x_min, r.rect.x_max, r.rect.y_min, r.rect.y_max);
  Publish();
}

void RegionManagerNode::Publish() {
  ralc_msgs::RegionArray a;
  a.header().stamp_ns(ctx_.Now());
  a.header().frame_id("map");
  a.header().seq(seq_++);
  const Region* active = manager_.active();
  a.active_region_id(active != nullptr ? active->id : 0);
  for (const auto& r : manager_.regions()) {
    ralc_msgs::Region m;
    m.id(r.id);
    m.bounds(ToMsg(r.rect));
    m.reach(ToMsg(Reach(r, options_.regions.size)));
    m.phase(ToMsg(r.phase));
    m.keyframe_ids(r.keyframes);
    m.anchor_ids(r.anchors);
    m.opened_ns(r.opened_ns);
    m.completed_ns(r.completed_ns);
    a.regions().push_back(m);
  }
  regions_pub_->Write(a);
  SaveState();
}

}  // namespace ralc::region_manager
