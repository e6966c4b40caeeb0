// The mapper node in this process, driven over DDS by the test: what it does with the pose graphs around
// a checkpoint restore.
#include "components/mapper/node/mapper_node.h"

#include <gtest/gtest.h>

#include <chrono>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "components/checkpointer/proto/checkpoint.pb.h"
#include "components/common/core/topics.h"
#include "components/common/dds/pubsub.h"
#include "tests/support/in_process_node.h"

namespace ralc::mapper {
namespace {

using namespace std::chrono_literals;
namespace topics = common::topics;

ralc_msgs::Submap MakeSubmap(std::uint64_t id, std::uint64_t keyframe, common::TimeNs stamp) {
  ralc_msgs::Submap m;
  m.header().stamp_ns(stamp);
  m.header().frame_id("base");
  m.submap_id(id);
  m.keyframe_id(keyframe);
  auto& g = m.grid();
  g.header().frame_id("base");
  g.resolution_m(0.05f);
  g.width(10);
  g.height(10);
  g.origin().x(-0.25);
  g.origin().y(-0.25);
  g.data(std::vector<std::int8_t>(100, 100));  // occupied: what clutter would leave
  return m;
}

struct Node {
  std::uint64_t id;
  double x;
};
ralc_msgs::PoseGraph MakeGraph(const std::vector<Node>& nodes, std::uint64_t restore_id, common::TimeNs stamp) {
  ralc_msgs::PoseGraph g;
  g.header().stamp_ns(stamp);
  g.header().frame_id("map");
  for (const auto& n : nodes) {
    ralc_msgs::PoseGraphNode node;
    node.id(n.id);
    node.T_map_base().x(n.x);
    node.is_anchor(true);
    g.nodes().push_back(node);
  }
  g.stats().node_count(static_cast<std::uint32_t>(nodes.size()));
  g.stats().restore_id(restore_id);
  return g;
}

class MapperNodeTest : public ::testing::Test {
 protected:
  MapperNodeTest()
      : node_ctx_("mapper"),
        test_(dds::ParticipantOptions{"mapper_test", ralc::testing::TestDomain(), dds::ResolveProfileFile("")}),
        node_(node_ctx_.ctx(), MapperNodeOptions{}),
        submaps_(test_, topics::kSubmap),
        graphs_(test_, topics::kPoseGraph),
        snapshots_(test_, "mapper") {}
  void SetUp() override {
    ASSERT_TRUE(submaps_.WaitForMatched(1, 10s));
    ASSERT_TRUE(graphs_.WaitForMatched(1, 10s));
    ASSERT_TRUE(snapshots_.WaitForMatched());
  }

  std::optional<checkpoint::MapState> Take() { return snapshots_.Take<checkpoint::MapState>(node_ctx_.clock().Now()); }
  // The keyframes the map knows: with poses and attached.
  std::set<std::uint64_t> Known(const checkpoint::MapState& s) {
    std::set<std::uint64_t> out;
    for (const auto& k : s.keyframes()) out.insert(k.id());
    for (const auto& a : s.attached()) out.insert(a.id());
    return out;
  }
  // Takes snapshots until `ok` holds for one (10 s); the last one taken.
  template <class Pred>
  std::optional<checkpoint::MapState> TakeUntil(Pred ok) {
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    std::optional<checkpoint::MapState> s;
    while (std::chrono::steady_clock::now() < deadline) {
      s = Take();
      if (s && ok(*s)) return s;
      std::this_thread::sleep_for(20ms);
    }
    return s;
  }

  ralc::testing::InProcessContext node_ctx_;
  dds::Participant test_;
  MapperNode node_;
  dds::Publisher<ralc_msgs::Submap> submaps_;
  dds::Publisher<ralc_msgs::PoseGraph> graphs_;
  ralc::testing::SnapshotClient snapshots_;
};

// The likely cause of the recovery scenario's second, spurious recovery (CI, 2026-12-24): after the
// restore, a pose graph published before the pose graph's own restore reaches the mapper; its keyframes
// after the checkpoint, missing from the restored graph, were then attached as if marginalized, and the
// clutter that made the robot recover was back in the map.
TEST_F(MapperNodeTest, APoseGraphFromBeforeTheRestoreDoesNotBringTheAbandonedKeyframesBack) {
  const common::TimeNs t = node_ctx_.clock().Now();
  // The checkpoint: keyframe 1 and its submap.
  submaps_.Write(MakeSubmap(1, 1, t));
  graphs_.Write(MakeGraph({{1, 0.0}}, 0, t));
  const auto checkpoint =
      TakeUntil([](const checkpoint::MapState& s) { return s.submaps_size() == 1 && s.submaps(0).placed(); });
  ASSERT_TRUE(checkpoint && checkpoint->submaps_size() == 1 && checkpoint->submaps(0).placed());

  // The stretch the restore abandons: keyframe 2 (the clutter) and its submap.
  submaps_.Write(MakeSubmap(2, 2, t));
  graphs_.Write(MakeGraph({{1, 0.0}, {2, 3.0}}, 0, t));
  ASSERT_TRUE(TakeUntil([&](const checkpoint::MapState& s) { return Known(s).count(2) != 0; }));

  // The restore (request id R), then a graph from before it and one from after it.
  const auto restored =
      snapshots_.Ask(ralc_msgs::SNAPSHOT_RESTORE, node_ctx_.clock().Now(), checkpoint->SerializeAsString());
  ASSERT_TRUE(restored && restored->success()) << (restored ? restored->message() : "no reply");
  const std::uint64_t restore_id = snapshots_.last_id();
  const auto after_restore = Take();
  ASSERT_TRUE(after_restore);
  EXPECT_EQ(Known(*after_restore), std::set<std::uint64_t>({1}));

  submaps_.Write(MakeSubmap(2, 2, t));  // sensing's, still in flight too
  graphs_.Write(MakeGraph({{1, 0.0}, {2, 3.0}}, 0, t));
  // Processed: dropped (logged), or taken (keyframe 2 known again, as before the fix).
  const std::string dropped = "dropped a pose graph from before restore " + std::to_string(restore_id);
  bool seen = false;
  TakeUntil(
      [&](const checkpoint::MapState& s) { return seen = node_ctx_.log().Has(dropped) || Known(s).count(2) != 0; });
  ASSERT_TRUE(seen) << "the stale graph never reached the mapper";

  // The restored run's graph: keyframe 1 and the new keyframe 3, where the robot rejoined.
  submaps_.Write(MakeSubmap(3, 3, t));
  graphs_.Write(MakeGraph({{1, 0.0}, {3, -1.0}}, restore_id, t));
  const auto end = TakeUntil([](const checkpoint::MapState& s) {
    for (const auto& m : s.submaps()) {
      if (m.keyframe_id() == 3 && m.placed()) return true;
    }
    return false;
  });
  ASSERT_TRUE(end);
  EXPECT_EQ(Known(*end), std::set<std::uint64_t>({1, 3})) << "keyframe 2 was abandoned by the restore";
  for (const auto& m : end->submaps()) {
    EXPECT_FALSE(m.keyframe_id() == 2 && m.placed()) << "the abandoned submap is in the map";
  }
  // A graph of a later restore (one this mapper missed) is taken: the newest restore is the run's.
  graphs_.Write(MakeGraph({{1, 0.0}, {3, -1.0}, {4, -2.0}}, restore_id + 5, t));
  const auto later = TakeUntil([](const checkpoint::MapState& s) {
    for (const auto& k : s.keyframes()) {
      if (k.id() == 4) return true;
    }
    return false;
  });
  ASSERT_TRUE(later);
  EXPECT_EQ(Known(*later).count(4), 1u);
}

}  // namespace
}  // namespace ralc::mapper
