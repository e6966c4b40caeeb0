#include "components/mapper/core/global_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "components/checkpointer/proto/checkpoint.pb.h"
#include "components/sensing/core/submap_builder.h"
#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/core/simulator.h"
#include "sim_bridge/core/tour.h"
#include "tests/support/harness.h"

namespace ralc::mapper {
namespace {

// A 1 m x 1 m submap: free, with an occupied column at local x in [0.5, 0.55).
SubmapIn Wall(std::uint64_t id, std::uint64_t keyframe) {
  SubmapIn s;
  s.submap_id = id;
  s.keyframe_id = keyframe;
  s.grid.resolution_m = 0.05;
  s.grid.width = 20;
  s.grid.height = 20;
  s.grid.origin_x = 0;
  s.grid.origin_y = -0.5;
  s.grid.data.assign(400, 10);
  for (int r = 0; r < 20; ++r) s.grid.data[static_cast<std::size_t>(r) * 20 + 10] = 90;
  return s;
}

std::int8_t At(const GridData& g, double x, double y) {
  const int c = static_cast<int>(std::floor((x - g.origin_x) / g.resolution_m));
  const int r = static_cast<int>(std::floor((y - g.origin_y) / g.resolution_m));
  if (c < 0 || r < 0 || c >= g.width || r >= g.height) return -1;
  return g.at(c, r);
}

TEST(GlobalMap, AMarginalizedKeyframesSubmapMovesWithTheNearestRemainingKeyframe) {
  GlobalMap map{MapperOptions{}};
  map.AddSubmap(Wall(0, 1));
  map.AddSubmap(Wall(1, 2));
  map.AddSubmap(Wall(2, 3));
  // Keyframe 3 is the nearest to 1 (10 m), 2 far away (30 m); all facing +x (walls at x + 0.5).
  EXPECT_TRUE(map.SetKeyframePoses({{1, Pose2{0, 0, 0}}, {2, Pose2{0.2, 30, 0}}, {3, Pose2{10, 0, 0}}}, true));
  map.Render();
  // Keyframe 1 marginalized (missing from the complete graph); 3, the nearest left, moves 1 m in y:
  // keyframe 1's submap moves with it. A partial update (complete = false) would have left it in place.
  EXPECT_TRUE(map.SetKeyframePoses({{2, Pose2{0.2, 30, 0}}, {3, Pose2{10, 1, 0}}}, true));
  auto g = map.Render();
  ASSERT_TRUE(g.has_value());
  EXPECT_GT(At(*g, 0.525, 1.0), 65) << "keyframe 1's wall, moved with keyframe 3";
  EXPECT_LT(At(*g, 0.525, -0.3), 35 + 1) << "not where it was";
  EXPECT_GT(At(*g, 10.525, 1.0), 65);
  // Keyframe 3 marginalized too (attached to 2): keyframe 1 follows it when 2 moves 2 m in y.
  EXPECT_FALSE(map.SetKeyframePoses({{2, Pose2{0.2, 30, 0}}}, true));
  EXPECT_TRUE(map.SetKeyframePoses({{2, Pose2{0.2, 32, 0}}}, true));
  g = map.Render();
  EXPECT_GT(At(*g, 0.525, 3.0), 65) << "keyframe 1 moved with 3, which moved with 2";
  EXPECT_GT(At(*g, 10.525, 3.0), 65);
}

TEST(GlobalMap, AMarginalizedKeyframeAttachesToTheNearestAnchorWhenTheGraphHasAnchors) {
  GlobalMap map{MapperOptions{}};
  map.AddSubmap(Wall(0, 1));
  // Keyframe 3 is nearer to 1, but 2 is the region's anchor: 1 moves with 2.
  map.SetKeyframePoses({{1, Pose2{0, 0, 0}}, {2, Pose2{0, 5, 0}}, {3, Pose2{1, 0, 0}}}, true, {2});
  map.Render();
  EXPECT_TRUE(map.SetKeyframePoses({{2, Pose2{0, 7, 0}}, {3, Pose2{1, 0, 0}}}, true, {2}));
  const auto g = map.Render();
  ASSERT_TRUE(g.has_value());
  EXPECT_GT(At(*g, 0.525, 2.0), 65) << "moved with the anchor 2 m up";
}

// A checkpoint taken after a marginalization, restored into a new map: the same render at once and
// after the same later updates (the attachment travels with the checkpoint).
TEST(GlobalMapCheckpoint, ARestoredMapRendersAndMovesAsTheOriginal) {
  GlobalMap original{MapperOptions{}};
  original.AddSubmap(Wall(0, 1));
  original.AddSubmap(Wall(1, 2));
  original.AddSubmap(Wall(2, 3));
  original.SetKeyframePoses({{1, Pose2{0, 0, 0}}, {2, Pose2{0.2, 30, 0.3}}, {3, Pose2{10, 0, 0}}}, true);
  original.Render();
  original.SetKeyframePoses({{2, Pose2{0.2, 30, 0.3}}, {3, Pose2{10, 1, 0}}}, true);  // 1 attached to 3
  checkpoint::MapState state;
  original.Snapshot(&state);
  std::string bytes;
  ASSERT_TRUE(state.SerializeToString(&bytes));
  checkpoint::MapState parsed;
  ASSERT_TRUE(parsed.ParseFromString(bytes));
  GlobalMap restored{MapperOptions{}};
  restored.Restore(parsed);
  EXPECT_EQ(restored.submap_count(), 3u);
  EXPECT_EQ(restored.placed_count(), original.placed_count());
  EXPECT_EQ(restored.last().data, original.last().data) << "the last render";
  auto a = original.Render(), b = restored.Render();
  ASSERT_TRUE(a && b) << "a render was due in both";
  EXPECT_EQ(a->data, b->data);
  EXPECT_EQ(a->origin_x, b->origin_x);
  // Keyframe 3 moves: keyframe 1's submap follows it in both.
  EXPECT_TRUE(original.SetKeyframePoses({{2, Pose2{0.2, 30, 0.3}}, {3, Pose2{10, 2.5, 0}}}, true));
  EXPECT_TRUE(restored.SetKeyframePoses({{2, Pose2{0.2, 30, 0.3}}, {3, Pose2{10, 2.5, 0}}}, true));
  a = original.Render(), b = restored.Render();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->data, b->data);
  EXPECT_GT(At(*b, 0.525, 2.5), 65) << "keyframe 1's wall moved with keyframe 3";
  // A damaged state is refused and changes nothing.
  checkpoint::MapState bad = state;
  bad.mutable_submaps(1)->mutable_grid()->set_cells_zlib("not zlib");
  EXPECT_THROW(restored.Restore(bad), std::invalid_argument);
  EXPECT_EQ(restored.Render(true)->data, b->data);
  // A submap placed out of any cell index's reach (found by fuzz_checkpoint_state: 2e301 m), or at NaN, or
  // a grid whose origin is: refused, not a render with undefined integer conversions.
  for (const double far : {2e301, 2e7, std::nan("")}) {
    bad = state;
    bad.mutable_submaps(0)->mutable_pose()->set_x(far);
    EXPECT_THROW(restored.Restore(bad), std::invalid_argument) << far;
    bad = state;
    bad.mutable_submaps(0)->mutable_grid()->mutable_origin()->set_y(far);
    EXPECT_THROW(restored.Restore(bad), std::invalid_argument) << far;
  }
  EXPECT_EQ(restored.Render(true)->data, b->data);
}

// One submap alone far out spans few cells, but its cell indices would not fit the render's integers.
TEST(GlobalMap, RefusesASubmapBeyondTenThousandKilometres) {
  GlobalMap map{MapperOptions{}};
  map.SetKeyframePoses({{1, Pose2{2e7, 0, 0}}});
  try {
    map.AddSubmap(Wall(0, 1));
    ADD_FAILURE() << "a submap 20,000 km out was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("beyond 10,000 km"), std::string::npos) << e.what();
  }
  EXPECT_EQ(map.submap_count(), 0u);
  map.SetKeyframePoses({{2, Pose2{9e6, -9e6, 0}}});  // within: fine
  EXPECT_NO_THROW(map.AddSubmap(Wall(1, 2)));
  const auto g = map.Render();
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(g->origin_x, 9e6, 100);
}

// A submap whose grid is malformed is refused before it is kept: the render resamples a submap by its
// cell size, and 1e-192 m (fuzz_checkpoint_state, from a checkpoint) made a cell index overflow an int.
TEST(GlobalMap, RefusesAMalformedSubmapGrid) {
  GlobalMap map{MapperOptions{}};
  map.SetKeyframePoses({{1, Pose2{2, 700, 0}}});
  const auto refused = [&](SubmapIn s, const char* why) {
    try {
      map.AddSubmap(std::move(s));
      ADD_FAILURE() << why << ": accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("submap 0: a grid of"), std::string::npos) << e.what();
    }
  };
  SubmapIn s = Wall(0, 1);
  s.grid.resolution_m = 6.9e-192;
  refused(s, "a cell of 6.9e-192 m");
  s.grid.resolution_m = std::nan("");
  refused(s, "a NaN cell size");
  s = Wall(0, 1);
  s.grid.data.pop_back();
  refused(s, "399 cells of data for 20 x 20");
  s = Wall(0, 1);
  s.grid.origin_y = 1e300;
  refused(s, "an origin 1e300 m out");
  s = Wall(0, 1);
  s.grid.width = -20;
  s.grid.height = -20;
  refused(s, "negative sizes");
  EXPECT_EQ(map.submap_count(), 0u);
  EXPECT_NO_THROW(map.AddSubmap(Wall(0, 1)));
  EXPECT_TRUE(map.Render().has_value());
}

// A restarted mapper (docs/faults.md): the placement (keyframe poses, attachments) from its state file,
// the submaps again from mapping/submap's history, the pose graph without the marginalized keyframe:
// the same map as the mapper that died. Without the placement the marginalized keyframe's submap stays
// unplaced.
TEST(GlobalMap, APlacementRestoredWithTheSubmapsAgainPlacesMarginalizedKeyframes) {
  GlobalMap original{MapperOptions{}};
  for (std::uint64_t k = 1; k <= 3; ++k) original.AddSubmap(Wall(k - 1, k));
  original.SetKeyframePoses({{1, Pose2{0, 0, 0}}, {2, Pose2{0.2, 30, 0.3}}, {3, Pose2{10, 0, 0}}}, true);
  const std::map<std::uint64_t, Pose2> after = {{2, Pose2{0.2, 30, 0.3}}, {3, Pose2{10, 1, 0}}};
  original.SetKeyframePoses(after, true);  // 1 marginalized: attached to 3
  ASSERT_EQ(original.attached_count(), 1u);
  checkpoint::MapState placement;
  original.SnapshotPlacement(&placement);
  EXPECT_EQ(placement.submaps_size(), 0) << "no submaps: they come again from the history";

  GlobalMap restarted{MapperOptions{}}, forgetful{MapperOptions{}};
  restarted.RestorePlacement(placement);
  for (std::uint64_t k = 1; k <= 3; ++k) {
    restarted.AddSubmap(Wall(k - 1, k));
    forgetful.AddSubmap(Wall(k - 1, k));
  }
  restarted.SetKeyframePoses(after, true);
  forgetful.SetKeyframePoses(after, true);
  EXPECT_EQ(restarted.placed_count(), 3u);
  EXPECT_EQ(forgetful.placed_count(), 2u) << "keyframe 1 is in no graph it saw";
  const auto a = original.Render(true), b = restarted.Render(true);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->data, b->data);
  EXPECT_EQ(a->origin_x, b->origin_x);
  EXPECT_GT(At(*b, 0.525, 1.0), 65) << "keyframe 1's wall, moved with keyframe 3";
  // A placement with a pose that is not finite is refused and changes nothing.
  checkpoint::MapState bad = placement;
  bad.mutable_attached(0)->mutable_relative()->set_x(std::nan(""));
  EXPECT_THROW(restarted.RestorePlacement(bad), std::invalid_argument);
  EXPECT_EQ(restarted.attached_count(), 1u);
}

// Only what changed is drawn again; the fused result equals a map given the same submaps and poses at once.
TEST(GlobalMap, IncrementalRendersEqualARenderFromScratch) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  GlobalMap incremental{MapperOptions{}};
  std::map<std::uint64_t, SubmapIn> submaps;
  std::map<std::uint64_t, Pose2> poses;
  for (int step = 0; step < 60; ++step) {
    const int what = step < 10 ? 0 : static_cast<int>(rng() % 3);
    if (what == 0) {  // a new submap, or a replaced one (its keyframe's submap grew)
      const std::uint64_t id = step < 10 ? static_cast<std::uint64_t>(step) : rng() % 12;
      SubmapIn s = Wall(id, id + 100);
      if (step >= 10) s.grid.data[static_cast<std::size_t>(rng() % 400)] = static_cast<std::int8_t>(rng() % 101);
      submaps[id] = s;
      incremental.AddSubmap(s);
    } else {  // the pose graph moves some keyframes
      for (auto& [id, s] : submaps) {
        if (rng() % 2 == 0) poses[s.keyframe_id] = Pose2{u(rng), u(rng), u(rng)};
      }
      incremental.SetKeyframePoses(poses);
    }
    const auto got = incremental.Render();
    ASSERT_TRUE(got.has_value());
    GlobalMap scratch{MapperOptions{}};
    scratch.SetKeyframePoses(poses);
    for (const auto& [id, s] : submaps) scratch.AddSubmap(s);
    const auto want = scratch.Render();
    ASSERT_TRUE(want.has_value());
    ASSERT_EQ(got->width, want->width) << "step " << step;
    ASSERT_EQ(got->height, want->height) << "step " << step;
    EXPECT_EQ(got->origin_x, want->origin_x);
    EXPECT_EQ(got->origin_y, want->origin_y);
    ASSERT_EQ(got->data, want->data) << "step " << step;
  }
  // Overlapping walls fused: where two submaps agree on the wall it is occupied.
  int occupied = 0;
  for (const auto v : incremental.last().data) occupied += v > 65 ? 1 : 0;
  EXPECT_GT(occupied, 20);
}

// A pose graph gone wrong (or a hostile one) placing a submap 1,000 km from the others, or a submap
// arriving for a keyframe out there: refused, nothing changed, instead of a render of the whole span
// (a 4e17-cell allocation). A whole map moved 30 km at once is fine: only where it is now counts, also for
// the fused sums behind the render.
TEST(GlobalMap, RefusesPlacementsSpanningMoreThanTheRenderBound) {
  GlobalMap map{MapperOptions{}};
  map.AddSubmap(Wall(0, 1));
  map.AddSubmap(Wall(1, 2));
  ASSERT_TRUE(map.SetKeyframePoses({{1, Pose2{0, 0, 0}}, {2, Pose2{3, 0, 0}}}, true));
  const auto before = map.Render();
  ASSERT_TRUE(before.has_value());
  try {
    map.SetKeyframePoses({{1, Pose2{0, 0, 0}}, {2, Pose2{1e6, 1e6, 0}}}, true);
    ADD_FAILURE() << "a submap 1,000 km away was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("more than 100000000"), std::string::npos) << e.what();
  }
  EXPECT_THROW(map.SetKeyframePoses({{2, Pose2{0, std::nan(""), 0}}}), std::invalid_argument);
  // Keyframe 1 missing from a complete graph attaches to the new keyframe 3 (where it was); 2 goes far:
  // refused, the attachment with it (1 is not attached to 3 afterwards: it stays put below when 3 moves).
  EXPECT_THROW(map.SetKeyframePoses({{2, Pose2{1e6, 1e6, 0}}, {3, Pose2{0, 0, 0}}}, true), std::invalid_argument);
  EXPECT_FALSE(map.Render().has_value()) << "nothing changed";
  EXPECT_EQ(map.Render(true)->data, before->data);
  EXPECT_FALSE(map.SetKeyframePoses({{1, Pose2{0, 0, 0}}, {2, Pose2{3, 0, 0}}}, true)) << "poses kept";
  // Now 1 is missing: it attaches to the nearest, 2 (3 m; 3 is 5 m away), and stays put (it would go
  // to (0, 5) with 3 had the refused update attached it).
  EXPECT_FALSE(map.SetKeyframePoses({{2, Pose2{3, 0, 0}}, {3, Pose2{0, 5, 0}}}, true)) << "keyframe 1 did not follow 3";

  // A keyframe far out, then a submap for it.
  EXPECT_FALSE(map.SetKeyframePoses({{9, Pose2{1e6, 1e6, 0}}}));
  EXPECT_THROW(map.AddSubmap(Wall(5, 9)), std::invalid_argument);
  EXPECT_EQ(map.submap_count(), 2u);
  // Replacing a submap by one with its own (large but plausible) grid at home is fine.
  SubmapIn big = Wall(1, 2);
  big.grid.resolution_m = 1.0;  // 20 m x 20 m
  EXPECT_NO_THROW(map.AddSubmap(big));

  // The whole map translated 30 km diagonally, and back: each placement spans a few cells, the sums do too.
  for (const double d : {3e4, 0.0, 3e4}) {
    ASSERT_NO_THROW(map.SetKeyframePoses({{1, Pose2{d, d, 0}}, {2, Pose2{d + 3, d, 0}}}, true));
    const auto g = map.Render();
    ASSERT_TRUE(g.has_value());
    EXPECT_LT(map.sum_cells(), 2'000'000u) << "at " << d;
    GlobalMap scratch{MapperOptions{}};
    scratch.SetKeyframePoses({{1, Pose2{d, d, 0}}, {2, Pose2{d + 3, d, 0}}});
    scratch.AddSubmap(Wall(0, 1));
    scratch.AddSubmap(big);
    const auto want = scratch.Render();
    EXPECT_EQ(g->origin_x, want->origin_x);
    EXPECT_EQ(g->width, want->width);
    EXPECT_EQ(g->data, want->data) << "at " << d;
  }
}

TEST(GlobalMap, PlacesSubmapsAtTheirKeyframesAndRerendersWhatMoved) {
  GlobalMap map{MapperOptions{}};
  map.AddSubmap(Wall(0, 7));
  // Not placed until its keyframe has a pose.
  auto g = map.Render();
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->width, 0);
  // Keyframe 7 at (2, 1) facing +y: the wall (local x = 0.5) is at map y = 1.5, along x.
  EXPECT_TRUE(map.SetKeyframePoses({{7, Pose2{2, 1, M_PI / 2}}}));
  g = map.Render();
  ASSERT_TRUE(g.has_value());
  EXPECT_GT(At(*g, 2.0, 1.525), 65);
  EXPECT_GT(At(*g, 1.7, 1.525), 65);
  EXPECT_LT(At(*g, 2.0, 1.2), 35);
  EXPECT_EQ(At(*g, 2.0, 0.8), -1) << "behind the keyframe: not in the submap";
  // Nothing changed: no render.
  EXPECT_FALSE(map.SetKeyframePoses({{7, Pose2{2, 1, M_PI / 2}}}));
  EXPECT_FALSE(map.Render().has_value());
  // The pose graph moves the keyframe by 0.5 m: the wall moves with it.
  EXPECT_TRUE(map.SetKeyframePoses({{7, Pose2{2.5, 1, M_PI / 2}}}));
  g = map.Render();
  ASSERT_TRUE(g.has_value());
  EXPECT_GT(At(*g, 2.5, 1.525), 65);
  EXPECT_EQ(At(*g, 1.7, 1.525), -1);
  // A second submap seeing the same wall as free lowers its occupancy (log-odds add up).
  SubmapIn free = Wall(1, 8);
  for (auto& v : free.grid.data) v = 10;
  map.AddSubmap(free);
  map.SetKeyframePoses({{8, Pose2{2.5, 1, M_PI / 2}}});
  g = map.Render();
  EXPECT_EQ(At(*g, 2.5, 1.525), 50) << "0.9 and 0.1 cancel";
  // The keyframe disappears from the graph (marginalized): its submap stays where it was.
  EXPECT_FALSE(map.SetKeyframePoses({{8, Pose2{2.5, 1, M_PI / 2}}}));
  EXPECT_EQ(map.placed_count(), 2u);
}

TEST(GlobalMap, ExportsMapServerFiles) {
  GlobalMap map{MapperOptions{}};
  map.AddSubmap(Wall(0, 0));
  map.SetKeyframePoses({{0, Pose2{0, 0, 0}}});
  const GridData g = *map.Render();
  ralc::testing::TempDir dir;
  ExportMapServer(g, dir.path() + "/map", MapperOptions{});
  std::ifstream pgm(dir.path() + "/map.pgm", std::ios::binary);
  std::string magic, comment;
  int w = 0, h = 0, maxv = 0;
  pgm >> magic;
  pgm.ignore();
  std::getline(pgm, comment);
  pgm >> w >> h >> maxv;
  pgm.ignore();
  EXPECT_EQ(magic, "P5");
  EXPECT_EQ(w, g.width);
  EXPECT_EQ(h, g.height);
  EXPECT_EQ(maxv, 255);
  std::vector<unsigned char> px(static_cast<std::size_t>(w) * h);
  pgm.read(reinterpret_cast<char*>(px.data()), static_cast<std::streamsize>(px.size()));
  ASSERT_TRUE(pgm.good());
  // Top row first: column 10 (the wall) is black, column 0 white.
  EXPECT_EQ(px[10], 0);
  EXPECT_EQ(px[0], 254);
  std::ifstream yaml(dir.path() + "/map.yaml");
  std::stringstream ss;
  ss << yaml.rdbuf();
  EXPECT_NE(ss.str().find("image: map.pgm"), std::string::npos);
  EXPECT_NE(ss.str().find("resolution: 0.05"), std::string::npos);
  EXPECT_NE(ss.str().find("origin: [0, -0.5, 0.0]"), std::string::npos) << ss.str();
  // Written beside and renamed into place: nothing half-written stays behind, and exporting again
  // replaces the files.
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/map.pgm.tmp"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/map.yaml.tmp"));
  const auto size = std::filesystem::file_size(dir.path() + "/map.pgm");
  ExportMapServer(g, dir.path() + "/map", MapperOptions{});
  EXPECT_EQ(std::filesystem::file_size(dir.path() + "/map.pgm"), size);
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/map.pgm.tmp"));
  EXPECT_THROW(ExportMapServer(g, "/nonexistent/dir/map", MapperOptions{}), common::InputError);
}

// Submaps from the sensing core on a tour of the home, placed at the true keyframe poses: the fused map's
// occupied cells are the plan's walls, its free cells the plan's free space.
TEST(GlobalMap, FusedSubmapsOfTheSimulatedHomeMatchThePlan) {
  const sim::FloorPlan plan = sim::LoadPlan("home", sim::DefaultPlansDir());
  sim::SimOptions so;
  so.seed = 4;
  sim::Simulator simulator(plan, so);
  sensing::SensingOptions sopt;
  sopt.depth_mount = so.depth.mount;
  sensing::SubmapBuilder builder(sopt);
  GlobalMap map{MapperOptions{}};
  sim::Tour tour(plan, simulator.dock(), 4);
  std::map<std::uint64_t, Pose2> keyframes;
  Pose2 last;
  std::uint64_t next = 0;
  for (int k = 0; k < 90 * 20; ++k) {
    const auto [v, w] = tour.Command(simulator.world().RobotPose());
    simulator.Command(v, w);
    const sim::TickOutput out = simulator.Tick();
    for (const auto& gt : out.ground_truth) {
      const Pose2 p{gt.pose.x, gt.pose.y, gt.pose.yaw};
      builder.AddOdometry(gt.stamp_ns, p);
      if (next == 0 || std::hypot(p.x - last.x, p.y - last.y) > 0.3) {
        builder.AddKeyframe(next, gt.stamp_ns, p);
        keyframes[next++] = p;
        last = p;
      }
    }
    for (const auto& d : out.depth) {
      builder.AddScan(
          sensing::Scan{d.stamp_ns, d.angle_min_rad, d.angle_increment_rad, d.range_min_m, d.range_max_m, d.ranges});
    }
    for (auto& s : builder.Flush()) {
      SubmapIn in;
      in.submap_id = s.submap_id;
      in.keyframe_id = s.keyframe_id;
      in.grid =
          GridData{s.grid.resolution_m, s.grid.width, s.grid.height, s.grid.origin_x, s.grid.origin_y, s.grid.data};
      map.AddSubmap(std::move(in));
    }
  }
  map.SetKeyframePoses(keyframes);
  const GridData g = *map.Render(true);
  std::size_t occ = 0, occ_ok = 0, fr = 0, fr_ok = 0;
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c) {
      const int v = g.at(c, r);
      if (v < 0) continue;
      const double x = g.origin_x + (c + 0.5) * g.resolution_m, y = g.origin_y + (r + 0.5) * g.resolution_m;
      const int pc = static_cast<int>(std::floor((x - plan.origin_x) / plan.resolution_m));
      const int pr = static_cast<int>(std::floor((y - plan.origin_y) / plan.resolution_m));
      if (v > 65) {
        ++occ;
        bool near = false;
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc) near = near || plan.Solid(pc + dc, pr + dr);
        }
        occ_ok += near ? 1 : 0;
      } else if (v < 35) {
        ++fr;
        fr_ok += plan.Solid(pc, pr) ? 0 : 1;
      }
    }
  }
  std::printf("%zu submaps fused: %zu x %zu cells; occupied on walls %zu / %zu, free in free space %zu / %zu\n",
              map.submap_count(), static_cast<std::size_t>(g.width), static_cast<std::size_t>(g.height), occ_ok, occ,
              fr_ok, fr);
  ASSERT_GT(occ, 500u);
  EXPECT_GT(static_cast<double>(occ_ok) / occ, 0.95);
  EXPECT_GT(static_cast<double>(fr_ok) / fr, 0.97);
}

}  // namespace
}  // namespace ralc::mapper
