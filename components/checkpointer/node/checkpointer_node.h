#pragma once

// The checkpointer process (issue #8; docs/checkpoints.md):
//
//   save:    on checkpoint/save (the region manager, once a completed region is marginalized) it sends
//            checkpoint/snapshot_request TAKE with a new request id, collects every component's section
//            on checkpoint/snapshot_reply/<component> and writes the checkpoint file (CheckpointDir: atomic,
//            the next sequence, retention, manifest); a component that does not answer within timeout_s
//            (wall time), or answers with a failure, fails the save (nothing is written, the previous
//            checkpoint stays the latest). A save asked for while one is running waits for it.
//   recover: on checkpoint/recover it loads the newest checkpoint that verifies (damaged newer ones are
//            skipped and named), sends each component its section (RESTORE) and waits for every one to
//            confirm;
//   each outcome is published on checkpoint/events (saved / save failed / restored / restore failed).
//
// Snapshots are taken by each component when the request reaches it (under lockstep, at its next tick),
// so sections can be a tick or two apart; a save is asked for after the region's marginalization, when
// nothing moves but the robot.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "components/checkpointer/core/checkpoint_file.h"
#include "components/common/core/config.h"
#include "components/common/runtime/node_context.h"
#include "idl/ralc_msgs.h"

namespace ralc::checkpointer {

struct CheckpointerNodeOptions {
  std::string dir = "checkpoints";  // where the checkpoint files go (created)
  int retention = 0;                // checkpoints that verify kept (0: all)
  double timeout_s = 30.0;          // wall time to wait for every component's section or confirmation
  std::vector<std::string> components{"pose_graph", "mapper", "region_manager", "explorer"};
  std::string plan;  // written into each header (free text)

  static const common::config::Schema<CheckpointerNodeOptions>& Schema();
};

class CheckpointerNode : public runtime::Node {
 public:
  CheckpointerNode(runtime::NodeContext& ctx, const CheckpointerNodeOptions& options);
  ~CheckpointerNode() override;

 private:
  struct Pending {
    std::uint64_t request_id = 0;
    ralc_msgs::SnapshotAction action = ralc_msgs::SNAPSHOT_TAKE;
    std::uint32_t region_id = 0;
    common::TimeNs stamp_ns = 0;  // component clock when asked
    std::int64_t deadline_wall_ns = 0;
    std::map<std::string, std::string> sections;  // take: component -> its bytes
    std::vector<std::string> confirmed;           // restore
    std::uint64_t recover_id = 0;
    LoadedCheckpoint loaded;  // restore: what is being restored
  };

  void OnSave(const ralc_msgs::CheckpointSave& m);
  void OnRecover(const ralc_msgs::CheckpointRecover& m);
  void OnReply(const ralc_msgs::SnapshotReply& m);
  void OnTimer();
  void StartSave(std::uint32_t region_id);
  void FinishSave();
  void StartQueuedSave();  // the save asked for while another request ran, if any
  void Fail(const std::string& why);
  void Event(ralc_msgs::CheckpointEventKind kind, std::uint64_t request_id, std::uint32_t region_id,
             std::uint64_t sequence, const std::string& path, const std::string& message);
  std::vector<std::string> Missing() const;

  runtime::NodeContext& ctx_;
  CheckpointerNodeOptions options_;
  CheckpointDir store_;
  std::optional<Pending> pending_;
  std::optional<std::uint32_t> queued_save_;  // a save asked for while another ran
  std::uint64_t next_request_id_ = 1, seq_ = 0, event_seq_ = 0;
  std::uint32_t saved_ = 0, save_failures_ = 0, restored_ = 0, restore_failures_ = 0;
  std::unique_ptr<dds::Publisher<ralc_msgs::SnapshotRequest>> request_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::CheckpointEvent>> event_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::CheckpointSave>> save_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::CheckpointRecover>> recover_sub_;
  std::vector<std::unique_ptr<dds::Subscriber<ralc_msgs::SnapshotReply>>> reply_subs_;
};

}  // namespace ralc::checkpointer
