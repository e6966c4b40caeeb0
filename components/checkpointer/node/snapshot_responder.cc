#include "components/checkpointer/node/snapshot_responder.h"

#include <exception>
#include <stdexcept>

#include "components/common/core/topics.h"

namespace ralc::checkpointer {

namespace topics = common::topics;

const common::topics::TopicInfo& SnapshotReplyTopic(const std::string& component) {
  if (component == "pose_graph") return topics::kSnapshotReplyPoseGraph;
  if (component == "mapper") return topics::kSnapshotReplyMapper;
  if (component == "region_manager") return topics::kSnapshotReplyRegionManager;
  if (component == "explorer") return topics::kSnapshotReplyExplorer;
  throw std::invalid_argument("no checkpoint section for component '" + component + "'");
}

SnapshotResponder::SnapshotResponder(runtime::NodeContext& ctx, std::string component, Take take, Restore restore)
    : ctx_(ctx), component_(std::move(component)), take_(std::move(take)), restore_(std::move(restore)) {
  reply_pub_ = ctx_.Advertise<ralc_msgs::SnapshotReply>(SnapshotReplyTopic(component_));
  request_sub_ = ctx_.Subscribe<ralc_msgs::SnapshotRequest>(
      topics::kSnapshotRequest, [this](const ralc_msgs::SnapshotRequest& m) { OnRequest(m); });
}

void SnapshotResponder::OnRequest(const ralc_msgs::SnapshotRequest& m) {
  if (m.action() == ralc_msgs::SNAPSHOT_RESTORE && m.component_name() != component_) return;
  ralc_msgs::SnapshotReply r;
  r.header().stamp_ns(ctx_.Now());
  r.header().seq(seq_++);
  r.request_id(m.request_id());
  r.action(m.action());
  r.component_name(component_);
  try {
    if (m.action() == ralc_msgs::SNAPSHOT_TAKE) {
      const std::string bytes = take_();
      r.state().assign(bytes.begin(), bytes.end());
      ++taken_;
      ctx_.log().info("checkpoint {} (region {}): state taken, {} bytes", m.request_id(), m.region_id(), bytes.size());
    } else {
      restore_(std::string(m.state().begin(), m.state().end()), m);
      ++restored_;
      ctx_.log().info("checkpoint restore {} (region {}): state restored from {} bytes", m.request_id(), m.region_id(),
                      m.state().size());
    }
    r.success(true);
  } catch (const std::exception& e) {
    r.success(false);
    r.message(e.what());
    ctx_.log().error("checkpoint {} {}: {}", m.action() == ralc_msgs::SNAPSHOT_TAKE ? "take" : "restore",
                     m.request_id(), e.what());
  }
  reply_pub_->Write(r);
}

}  // namespace ralc::checkpointer
