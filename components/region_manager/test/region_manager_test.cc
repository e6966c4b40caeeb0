#include "components/region_manager/core/region_manager.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "components/checkpointer/proto/checkpoint.pb.h"

namespace ralc::region_manager {
namespace {

RegionManagerOptions Options() {
  RegionManagerOptions o;
  o.size = RegionSize{3, 3, 8, 8, 1.5};
  return o;
}

bool Overlap(const Rect& a, const Rect& b) {
  return a.x_min < b.x_max - 1e-9 && b.x_min < a.x_max - 1e-9 && a.y_min < b.y_max - 1e-9 && b.y_min < a.y_max - 1e-9;
}

TEST(PlaceNextRegion, OpensNextToTheCompletedRegionOnTheFrontiersSide) {
  const Rect done{0, 0, 8, 8};
  // A frontier just east of the completed region: the new region starts at its east edge, frontier inside.
  const Rect r = PlaceNextRegion({8.5, 4}, {done}, RegionSize{3, 3, 8, 8, 1.5});
  EXPECT_DOUBLE_EQ(r.x_min, 8.0);
  EXPECT_DOUBLE_EQ(r.x_max, 11.0);
  EXPECT_DOUBLE_EQ(r.y_min, 2.5);
  EXPECT_TRUE(r.Contains({8.5, 4}));
  EXPECT_FALSE(Overlap(r, done));
  // South of it.
  const Rect s = PlaceNextRegion({3, -0.4}, {done}, RegionSize{3, 3, 8, 8, 1.5});
  EXPECT_DOUBLE_EQ(s.y_max, 0.0);
  EXPECT_TRUE(s.Contains({3, -0.4}));
  // Far away: centred on the frontier, untouched.
  const Rect f = PlaceNextRegion({20, 20}, {done}, RegionSize{3, 3, 8, 8, 1.5});
  EXPECT_DOUBLE_EQ(f.x_min, 18.5);
  EXPECT_DOUBLE_EQ(f.y_min, 18.5);
}

TEST(PlaceNextRegion, KeepsTheOverlapWhenNoShiftKeepsTheFrontierInside) {
  // Frontier in the notch between two completed regions: any shift out of one loses it or enters the other.
  const Rect a{0, 0, 4, 8}, b{4.2, 0, 8, 8};
  const Rect r = PlaceNextRegion({4.1, 4}, {a, b}, RegionSize{3, 3, 8, 8, 1.5});
  EXPECT_TRUE(r.Contains({4.1, 4}));
}

TEST(RegionManager, GrowsOnlyWithTheRobotNearbyAndInDiscovery) {
  RegionManager m(Options());
  const Region& r1 = m.OpenFirst({0, 0}, 0);
  EXPECT_EQ(r1.id, 1u);
  EXPECT_DOUBLE_EQ(m.active()->rect.width(), 3.0);
  EXPECT_TRUE(m.Update({1.0, 0}));  // the disc of 1.5 m reaches x = 2.5
  EXPECT_NEAR(m.active()->rect.x_max, 2.5, 1e-12);
  // A robot far outside (on its way elsewhere) does not drag the region.
  EXPECT_FALSE(m.Update({10, 10}));
  EXPECT_NEAR(m.active()->rect.x_max, 2.5, 1e-12);
  // Up to the maximum.
  for (double x = 1; x < 20; x += 0.5) m.Update({x, 0});
  EXPECT_LE(m.active()->rect.width(), 8.0 + 1e-9);
  EXPECT_TRUE(m.BeginRefinement(1));
  EXPECT_FALSE(m.BeginRefinement(1));  // already
  const Rect before = m.active()->rect;
  EXPECT_FALSE(m.Update({before.x_max, 0}));  // no growth in refinement
  EXPECT_FALSE(m.Complete(2, 1));             // not the active region
  EXPECT_TRUE(m.Complete(1, 5));
  EXPECT_EQ(m.active(), nullptr);
  EXPECT_EQ(m.completed_count(), 1u);
  EXPECT_EQ(m.regions()[0].completed_ns, 5);
  EXPECT_THROW(m.OpenFirst({0, 0}, 6), std::logic_error);
}

TEST(RegionManager, KeyframesJoinTheOpenRegionOrNone) {
  RegionManager m(Options());
  m.OpenFirst({0, 0}, 0);
  EXPECT_EQ(m.AddKeyframe(1, {0.5, 0.5}), 1u);
  EXPECT_EQ(m.AddKeyframe(2, {5, 5}), 0u);  // outside: transitional
  m.BeginRefinement(1);
  EXPECT_EQ(m.AddKeyframe(3, {-1, 0}), 1u);  // refinement tour keyframes belong to the region
  m.Complete(1, 1);
  EXPECT_EQ(m.AddKeyframe(4, {0, 0}), 0u);  // between regions
  const Region& r2 = m.OpenNext({2.0, 0}, 2);
  EXPECT_EQ(r2.id, 2u);
  EXPECT_GE(r2.rect.x_min, 1.5 - 1e-9);  // next to region 1 (x_max 1.5)
  EXPECT_THROW(m.OpenNext({9, 9}, 3), std::logic_error);
  EXPECT_EQ(m.AddKeyframe(5, {2.5, 0}), 2u);
  EXPECT_EQ(m.AddKeyframe(6, {1.0, 0}), 0u);  // inside completed region 1
  EXPECT_EQ(m.regions()[0].keyframes, (std::vector<std::uint64_t>{1, 3}));
  EXPECT_EQ(m.regions()[1].keyframes, (std::vector<std::uint64_t>{5}));
  EXPECT_TRUE(m.InsideCompleted({0, 0}));
  EXPECT_FALSE(m.InsideCompleted({2.5, 0}));
}

TEST(RegionManager, TheReachIsWhatTheRegionCanStillGrowToAndGrowthStopsAtCompletedRegions) {
  RegionManager m(Options());
  m.OpenFirst({0, 0}, 0);
  const Rect reach = Reach(*m.active(), Options().size);
  // [-1.5, 1.5] can become any 8 m interval containing it: [-6.5, 6.5].
  EXPECT_DOUBLE_EQ(reach.x_min, -6.5);
  EXPECT_DOUBLE_EQ(reach.x_max, 6.5);
  EXPECT_TRUE(m.Update({5, 0}));  // inside the reach: the region grows towards the robot
  EXPECT_NEAR(m.active()->rect.x_max, 6.5, 1e-12);
  EXPECT_NEAR(Reach(*m.active(), Options().size).x_min, -1.5, 1e-12);  // at its maximum along x
  m.BeginRefinement(1);
  EXPECT_DOUBLE_EQ(Reach(*m.active(), Options().size).x_min, m.active()->rect.x_min);  // refinement: the rect
  m.Complete(1, 1);
  // Region 2 east of region 1 ([-1.5, 6.5] x [-1.5, 1.5]); the robot coming back west does not pull it in.
  m.OpenNext({7.0, 0}, 2);
  EXPECT_GE(m.active()->rect.x_min, 6.5 - 1e-9);
  m.Update({6.0, 0});
  EXPECT_GE(m.active()->rect.x_min, 6.5 - 1e-9);
  m.Update({9.0, 3.0});
  EXPECT_GT(m.active()->rect.y_max, 3.0);  // grows away from region 1 freely
}

TEST(RegionManagerCheckpoint, RestoredRegionsAreTheSavedOnesAndGoOnTheSameWay) {
  RegionManager m(Options());
  m.OpenFirst({0, 0}, 0);
  for (double x = 0; x < 4; x += 0.5) m.Update({x, 0});
  m.AddKeyframe(1, {0.5, 0});
  m.AddKeyframe(2, {1.5, 0.5});
  ASSERT_TRUE(m.BeginRefinement(1));
  ASSERT_TRUE(m.Complete(1, 50));
  m.SetAnchors(1, {2});
  m.OpenNext({6, 0}, 60);
  m.AddKeyframe(3, {6, 0.2});
  checkpoint::RegionState state;
  m.Snapshot(&state);
  ASSERT_EQ(state.regions_size(), 2);

  RegionManager r(Options());
  r.Restore(state);
  ASSERT_EQ(r.regions().size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(r.regions()[i].id, m.regions()[i].id);
    EXPECT_EQ(r.regions()[i].phase, m.regions()[i].phase);
    EXPECT_EQ(r.regions()[i].keyframes, m.regions()[i].keyframes);
    EXPECT_EQ(r.regions()[i].anchors, m.regions()[i].anchors);
    EXPECT_DOUBLE_EQ(r.regions()[i].rect.x_max, m.regions()[i].rect.x_max);
    EXPECT_EQ(r.regions()[i].completed_ns, m.regions()[i].completed_ns);
  }
  ASSERT_NE(r.active(), nullptr);
  EXPECT_EQ(r.active()->id, 2u);
  // Both grow alike and refuse alike.
  EXPECT_EQ(m.Update({7.5, 0}), r.Update({7.5, 0}));
  EXPECT_DOUBLE_EQ(m.active()->rect.x_max, r.active()->rect.x_max);
  EXPECT_EQ(m.AddKeyframe(4, {1, 0}), r.AddKeyframe(4, {1, 0}));  // inside completed region 1: none

  // Malformed states change nothing.
  checkpoint::RegionState bad = state;
  bad.mutable_regions(0)->set_id(3);
  EXPECT_THROW(r.Restore(bad), std::invalid_argument);
  bad = state;
  bad.mutable_regions(0)->set_phase(checkpoint::REGION_DISCOVERY);  // open, but not the last
  EXPECT_THROW(r.Restore(bad), std::invalid_argument);
  bad = state;
  bad.mutable_regions(1)->set_max_x(bad.regions(1).min_x());
  EXPECT_THROW(r.Restore(bad), std::invalid_argument);
  EXPECT_EQ(r.regions().size(), 2u);
  // The state a recovery restores: only the completed regions, none open.
  checkpoint::RegionState completed;
  *completed.add_regions() = state.regions(0);
  r.Restore(completed);
  EXPECT_EQ(r.active(), nullptr);
  EXPECT_EQ(r.completed_count(), 1u);
  EXPECT_EQ(r.OpenNext({6, 0}, 70).id, 2u);
}

TEST(RegionManager, RejectsBadSizes) {
  RegionManagerOptions o = Options();
  o.size.w_min = 10;  // > w_max
  EXPECT_THROW(RegionManager{o}, std::invalid_argument);
  o = Options();
  o.max_anchors = 0;
  EXPECT_THROW(RegionManager{o}, std::invalid_argument);
}

}  // namespace
}  // namespace ralc::region_manager
