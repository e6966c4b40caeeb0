#include "components/region_manager/core/region.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

namespace ralc::region_manager {
namespace {

bool Inside(const Rect& inner, const Rect& outer, double eps = 1e-9) {
  return inner.x_min >= outer.x_min - eps && inner.y_min >= outer.y_min - eps && inner.x_max <= outer.x_max + eps &&
         inner.y_max <= outer.y_max + eps;
}

TEST(Region, StartsSmallAroundTheRobotAndGrowsToCoverTheDiscUpToTheMaximum) {
  const RegionSize s{3, 3, 8, 8, 1.5};  // 3 x 3 m, up to 8 x 8 m, r = 1.5 m
  Rect r = InitialRect(Point{10, 5}, s);
  EXPECT_DOUBLE_EQ(r.width(), 3.0);
  EXPECT_DOUBLE_EQ(r.height(), 3.0);
  EXPECT_TRUE(r.Contains(Point{10, 5}));
  // Walking east: the region follows to cover 1.5 m ahead of the robot ...
  r = Grow(r, Point{12, 5}, s);
  EXPECT_DOUBLE_EQ(r.x_min, 8.5);
  EXPECT_DOUBLE_EQ(r.x_max, 13.5);
  EXPECT_DOUBLE_EQ(r.height(), 3.0) << "nothing asked for in y";
  // ... until 8 m wide; then it stays where it is.
  r = Grow(r, Point{16, 5}, s);
  EXPECT_DOUBLE_EQ(r.x_min, 8.5);
  EXPECT_DOUBLE_EQ(r.x_max, 16.5);
  const Rect full = r;
  r = Grow(r, Point{20, 5}, s);
  EXPECT_DOUBLE_EQ(r.x_min, full.x_min);
  EXPECT_DOUBLE_EQ(r.x_max, full.x_max);
  EXPECT_FALSE(r.Contains(Point{20, 5})) << "the robot walked out of a full region";
}

TEST(Region, NeverShrinksNeverExceedsTheMaximumAndCoversTheDiscWhenItFits) {
  RegionSize s;
  s.w_min = 2;
  s.h_min = 4;
  s.w_max = 6;
  s.h_max = 9;
  s.radius = 2.5;  // larger than half the minimum: growth on both sides at once
  std::mt19937_64 rng(5);
  std::normal_distribution<double> step(0.0, 0.6);
  Point p{0, 0};
  Rect r = InitialRect(p, s);
  for (int i = 0; i < 2000; ++i) {
    p = Point{p.x + step(rng), p.y + step(rng)};
    const Rect before = r;
    r = Grow(r, p, s);
    ASSERT_TRUE(Inside(before, r)) << "step " << i;
    ASSERT_LE(r.width(), s.w_max + 1e-9);
    ASSERT_LE(r.height(), s.h_max + 1e-9);
    const Rect disc{p.x - s.radius, p.y - s.radius, p.x + s.radius, p.y + s.radius};
    const double join_w = std::max(before.x_max, disc.x_max) - std::min(before.x_min, disc.x_min);
    const double join_h = std::max(before.y_max, disc.y_max) - std::min(before.y_min, disc.y_min);
    if (join_w <= s.w_max && join_h <= s.h_max) {
      ASSERT_TRUE(Inside(disc, r)) << "step " << i << ": the disc fits, so it is covered";
      ASSERT_NEAR(r.width(), join_w, 1e-9) << "and no more than that";
    }
  }
  EXPECT_NEAR(r.width(), s.w_max, 1e-9) << "2000 steps of a random walk fill it";
}

TEST(Region, RefusesInconsistentSizes) {
  RegionSize s;
  EXPECT_NO_THROW(Validate(s));
  s.w_max = 2;  // below w_min
  EXPECT_THROW(Validate(s), std::invalid_argument);
  s = RegionSize{};
  s.radius = 0;
  EXPECT_THROW(Validate(s), std::invalid_argument);
}

}  // namespace
}  // namespace ralc::region_manager
