#include "components/evaluation/core/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ralc::evaluation {
namespace {

// A 40 x 30 room at 5 cm: walls on the border, free inside; its grid's origin at (origin_x, 0).
Grid Room(double origin_x = 0.0) {
  Grid g;
  g.width = 40;
  g.height = 30;
  g.origin_x = origin_x;
  g.data.assign(40 * 30, 0);
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 40; ++c) {
      if (r == 0 || r == 29 || c == 0 || c == 39) g.data[static_cast<std::size_t>(r) * 40 + c] = 100;
    }
  }
  return g;
}

TEST(Metrics, IdenticalMapsScorePerfectlyAndAShiftCostsAboutOneCell) {
  const Grid ref = Room();
  const auto rc = Classify(ref);
  const MapScores same = CompareMaps(rc, rc, ref.width, ref.height, ref.resolution_m);
  EXPECT_DOUBLE_EQ(same.miou, 1.0);
  EXPECT_DOUBLE_EQ(same.mdte_m, 0.0);
  EXPECT_EQ(same.known_reference_cells, 1200u);
  // The test map shifted by one cell (5 cm): the wall columns no longer overlap.
  const Grid shifted = Room(0.05);
  const auto sc = ResampleInto(shifted, Pose2{}, ref);
  const MapScores s = CompareMaps(sc, rc, ref.width, ref.height, ref.resolution_m);
  EXPECT_LT(s.iou_occupied, 0.85);
  EXPECT_GT(s.iou_free, 0.9);
  EXPECT_GT(s.mdte_m, 0.0);
  EXPECT_LT(s.mdte_m, 0.05) << "below one cell on average";
  // The same shift expressed by the alignment undoes it.
  const auto back = ResampleInto(shifted, Pose2{0.05, 0, 0}, ref);
  EXPECT_DOUBLE_EQ(CompareMaps(back, rc, ref.width, ref.height, ref.resolution_m).miou, 1.0);
  // An empty test map: IoU 0 for both classes.
  const std::vector<CellClass> none(rc.size(), CellClass::kUnknown);
  EXPECT_DOUBLE_EQ(CompareMaps(none, rc, ref.width, ref.height, ref.resolution_m).miou, 0.0);
}

TEST(Metrics, CoverageCountsTheReachableFreeSpaceTheMapKnows) {
  const Grid ref = Room();
  const auto rc = Classify(ref);
  EXPECT_DOUBLE_EQ(Coverage(rc, rc, ref, 1.0, 0.75, 0.17), 1.0);
  // Knowing only the left half.
  auto half = rc;
  for (int r = 0; r < ref.height; ++r) {
    for (int c = 20; c < ref.width; ++c) half[static_cast<std::size_t>(r) * ref.width + c] = CellClass::kUnknown;
  }
  const double cov = Coverage(half, rc, ref, 0.5, 0.75, 0.17);
  EXPECT_GT(cov, 0.45);
  EXPECT_LT(cov, 0.55);
  // A start inside a wall reaches nothing.
  EXPECT_DOUBLE_EQ(Coverage(rc, rc, ref, 0.01, 0.01, 0.17), 0.0);
}

TEST(Metrics, TrajectoryErrorsAfterTheBestRigidAlignment) {
  std::vector<Pose2> truth, est;
  for (int k = 0; k < 200; ++k) {
    const double a = 0.05 * k;
    truth.push_back({3 * std::cos(a), 2 * std::sin(a), a + M_PI / 2});
  }
  // The estimate in another frame: same trajectory, no error after alignment.
  const Pose2 T{5, -1, 0.7};
  for (const auto& p : truth) est.push_back(T * p);
  const TrajectoryScores exact = CompareTrajectories(est, truth, 2.0);
  EXPECT_NEAR(exact.ate_m, 0.0, 1e-9);
  EXPECT_NEAR(exact.rpe_m, 0.0, 1e-9);
  EXPECT_NEAR(exact.rpe_rad, 0.0, 1e-9);
  // A constant 10 cm offset of every other pose: ATE 0.1 * sqrt(1/2) after alignment at most.
  for (std::size_t k = 0; k < est.size(); k += 2) est[k].x += 0.1;
  const TrajectoryScores off = CompareTrajectories(est, truth, 2.0);
  EXPECT_GT(off.ate_m, 0.03);
  EXPECT_LT(off.ate_m, 0.08);
  EXPECT_EQ(off.poses, 200u);
}

TEST(Metrics, RegistrationRecoversASubCellShift) {
  // The same room drawn 0.6 cell off along x and 0.7 along y: nearest-cell resampling of the one-cell walls
  // misses them; the registration finds a shift that puts every cell back.
  Grid ref = Room(), test = Room();
  test.origin_x = 0.03;
  test.origin_y = -0.035;
  const auto ref_classes = Classify(ref);
  const Pose2 identity{0, 0, 0};
  const auto before = CompareMaps(ResampleInto(test, identity, ref), ref_classes, ref.width, ref.height, 0.05);
  const Pose2 T = RegisterMaps(test, ref, identity);
  const auto after = CompareMaps(ResampleInto(test, T, ref), ref_classes, ref.width, ref.height, 0.05);
  EXPECT_LT(before.iou_occupied, 0.9);
  EXPECT_NEAR(after.iou_occupied, 1.0, 1e-9);
  EXPECT_NEAR(T.x, 0.03, 0.025);
  EXPECT_NEAR(T.y, -0.035, 0.025);
  // A shift beyond the search (3 cells) is left to the trajectories' alignment: not found.
  test.origin_x = 0.15;
  EXPECT_LT(
      CompareMaps(ResampleInto(test, RegisterMaps(test, ref, identity), ref), ref_classes, ref.width, ref.height, 0.05)
          .iou_occupied,
      0.9);
}

}  // namespace
}  // namespace ralc::evaluation
