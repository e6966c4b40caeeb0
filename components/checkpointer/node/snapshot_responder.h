#pragma once

// A component's side of checkpointing (docs/checkpoints.md): answers the checkpointer's
// checkpoint/snapshot_request — TAKE: its section of the checkpoint, serialized; RESTORE addressed to it:
// its state replaced — on its own reply topic. The node supplies the two functions; both run under the
// node's strand like every callback. `restore` throws (std::exception) to refuse a state: the reply says
// why and the component keeps what it had.

#include <functional>
#include <memory>
#include <string>

#include "components/common/runtime/node_context.h"
#include "idl/ralc_msgs.h"

namespace ralc::checkpointer {

class SnapshotResponder {
 public:
  using Take = std::function<std::string()>;
  // The state's bytes, and the request (where the robot is now: `robot`).
  using Restore = std::function<void(const std::string&, const ralc_msgs::SnapshotRequest&)>;

  // `component`: "pose_graph", "mapper", "region_manager" or "explorer" (its reply topic).
  SnapshotResponder(runtime::NodeContext& ctx, std::string component, Take take, Restore restore);

  std::uint64_t taken() const { return taken_; }
  std::uint64_t restored() const { return restored_; }

 private:
  void OnRequest(const ralc_msgs::SnapshotRequest& m);

  runtime::NodeContext& ctx_;
  std::string component_;
  Take take_;
  Restore restore_;
  std::unique_ptr<dds::Publisher<ralc_msgs::SnapshotReply>> reply_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::SnapshotRequest>> request_sub_;
  std::uint64_t seq_ = 0, taken_ = 0, restored_ = 0;
};

// The reply topic of a component (std::invalid_argument for another name).
const common::topics::TopicInfo& SnapshotReplyTopic(const std::string& component);

}  // namespace ralc::checkpointer
