// The pose graph node in this process, driven over DDS by the test: the restore id its graphs carry.
#include "components/pose_graph/node/pose_graph_node.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>

#include "components/checkpointer/proto/checkpoint.pb.h"
#include "components/common/core/topics.h"
#include "tests/support/in_process_node.h"
#include "tests/support/latest.h"

namespace ralc::pose_graph {
namespace {

using namespace std::chrono_literals;
namespace topics = common::topics;

std::optional<checkpoint::PoseGraphState> ReadState(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  checkpoint::PoseGraphState s;
  if (!in || !s.ParseFromIstream(&in)) return std::nullopt;
  return s;
}

// After a checkpoint restore every graph carries the restore's request id (the mapper drops older
// ones), the state file has it at once, and a restarted pose graph publishes it again.
TEST(PoseGraphNode, GraphsCarryTheRestoreTheyComeFromThroughARestart) {
  ralc::testing::TempDir dir;
  PoseGraphNodeOptions options;
  options.state_file = dir.path() + "/pose_graph_state.pb";
  options.outputs_period_s = 0;
  dds::Participant test(
      dds::ParticipantOptions{"pose_graph_test", ralc::testing::TestDomain(), dds::ResolveProfileFile("")});
  ralc::testing::Latest<ralc_msgs::PoseGraph> graph;
  dds::Subscriber<ralc_msgs::PoseGraph> graphs(test, topics::kPoseGraph,
                                               [&](const ralc_msgs::PoseGraph& m) { graph.Set(m); });
  ralc::testing::SnapshotClient snapshots(test, "pose_graph");
  std::uint64_t restore_id = 0;
  {
    ralc::testing::InProcessContext ctx("pose_graph");
    PoseGraphNode node(ctx.ctx(), options);
    ASSERT_TRUE(snapshots.WaitForMatched());
    const auto taken = snapshots.Take<checkpoint::PoseGraphState>(ctx.clock().Now());
    ASSERT_TRUE(taken);
    EXPECT_EQ(taken->restore_id(), 0u) << "never restored";
    const auto restored = snapshots.Ask(ralc_msgs::SNAPSHOT_RESTORE, ctx.clock().Now(), taken->SerializeAsString());
    ASSERT_TRUE(restored && restored->success()) << (restored ? restored->message() : "no reply");
    restore_id = snapshots.last_id();
    const auto after =
        graph.Await([&](const ralc_msgs::PoseGraph& g) { return g.stats().restore_id() == restore_id; }, 10s);
    EXPECT_TRUE(after) << "no graph with restore id " << restore_id << "\n" << ctx.log().All();
    const auto saved = ReadState(options.state_file);
    ASSERT_TRUE(saved) << "no state file right after the restore";
    EXPECT_EQ(saved->restore_id(), restore_id);
  }
  // The process restarted: the state file's id, published again.
  {
    std::lock_guard<std::mutex> l(graph.m);
    graph.value.reset();
  }
  ASSERT_EQ(setenv("RALC_RESTARTS", "1", 1), 0);
  {
    ralc::testing::InProcessContext ctx("pose_graph");
    PoseGraphNode node(ctx.ctx(), options);
    const auto again =
        graph.Await([&](const ralc_msgs::PoseGraph& g) { return g.stats().restore_id() == restore_id; }, 10s);
    EXPECT_TRUE(again) << "the restarted pose graph lost the restore id\n" << ctx.log().All();
  }
  unsetenv("RALC_RESTARTS");
}

}  // namespace
}  // namespace ralc::pose_graph
