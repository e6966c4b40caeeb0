#include "components/pgs_planner/core/pgs_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>

#include "components/pgs_planner/core/quickhull.h"

namespace ralc::pgs_planner {
namespace {

double Cross(const Point& a, const Point& b, const Point& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Brute force: a point is a hull vertex when it is not inside or on the boundary of any triangle of
// other points, nor strictly between two others on a line (O(n^4), for small sets).
std::set<std::pair<double, double>> BruteForceVertices(const std::vector<Point>& pts) {
  std::set<std::pair<double, double>> distinct;
  for (const Point& p : pts) distinct.insert({p.x, p.y});
  std::vector<Point> u;
  for (const auto& [x, y] : distinct) u.push_back({x, y});
  std::set<std::pair<double, double>> out;
  const std::size_t n = u.size();
  for (std::size_t i = 0; i < n; ++i) {
    bool inside = false;
    for (std::size_t a = 0; a < n && !inside; ++a) {
      for (std::size_t b = 0; b < n && !inside; ++b) {
        if (a == i || b == i || a == b) continue;
        // Between a and b on their segment?
        if (std::abs(Cross(u[a], u[b], u[i])) < 1e-12 &&
            (u[i].x - u[a].x) * (u[i].x - u[b].x) + (u[i].y - u[a].y) * (u[i].y - u[b].y) < 0) {
          inside = true;
        }
        for (std::size_t c = 0; c < n && !inside; ++c) {
          if (c == i || c == a || c == b) continue;
          const double d1 = Cross(u[a], u[b], u[i]), d2 = Cross(u[b], u[c], u[i]), d3 = Cross(u[c], u[a], u[i]);
          const bool neg = d1 < 0 || d2 < 0 || d3<0, pos = d1> 0 || d2 > 0 || d3 > 0;
          if (!(neg && pos) && std::abs(Cross(u[a], u[b], u[c])) > 1e-12) inside = true;
        }
      }
    }
    if (!inside) out.insert({u[i].x, u[i].y});
  }
  return out;
}

double SignedArea(const std::vector<Point>& poly) {
  double a = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point& p = poly[i];
    const Point& q = poly[(i + 1) % poly.size()];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

TEST(QuickHull, MatchesBruteForceOnRandomSets) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 3 + trial % 25;
    // Coordinates on a coarse grid half the time: repeated and collinear points.
    std::uniform_int_distribution<int> grid(0, 6);
    std::uniform_real_distribution<double> real(-5.0, 5.0);
    std::vector<Point> pts;
    for (int i = 0; i < n; ++i) {
      pts.push_back(trial % 2 == 0 ? Point{static_cast<double>(grid(rng)), static_cast<double>(grid(rng))}
                                   : Point{real(rng), real(rng)});
    }
    const std::vector<Point> hull = QuickHull(pts);
    std::set<std::pair<double, double>> got;
    for (const Point& p : hull) got.insert({p.x, p.y});
    const auto want = BruteForceVertices(pts);
    if (want.size() >= 3) {
      ASSERT_EQ(got, want) << "trial " << trial;
      ASSERT_EQ(got.size(), hull.size()) << "each vertex once";
      EXPECT_GT(SignedArea(hull), 0) << "counter-clockwise";
      for (std::size_t i = 0; i < hull.size(); ++i) {  // convex, no collinear vertex
        EXPECT_GT(Cross(hull[i], hull[(i + 1) % hull.size()], hull[(i + 2) % hull.size()]), 0) << trial;
      }
    } else {
      EXPECT_LE(hull.size(), 2u) << "a degenerate set (all on a line): its two ends";
    }
  }
}

TEST(QuickHull, DegenerateSets) {
  EXPECT_TRUE(QuickHull({}).empty());
  EXPECT_EQ(QuickHull({{1, 1}, {1, 1}}).size(), 1u);
  const auto line = QuickHull({{0, 0}, {1, 1}, {2, 2}, {3, 3}});
  ASSERT_EQ(line.size(), 2u);
  EXPECT_EQ(line[0].x, 0);
  EXPECT_EQ(line[1].x, 3);
  // A large set on a circle and its inside: the circle's points are the hull.
  std::vector<Point> pts;
  for (int i = 0; i < 360; ++i) pts.push_back({10 * std::cos(i * M_PI / 180), 10 * std::sin(i * M_PI / 180)});
  for (int i = 0; i < 1000; ++i) pts.push_back({std::fmod(i * 0.37, 7.0) - 3.5, std::fmod(i * 0.61, 7.0) - 3.5});
  EXPECT_EQ(QuickHull(pts).size(), 360u);
}

TEST(PgsPlanner, ToursTheHullClockwiseThenCounterClockwiseFromTheNearestVertex) {
  // Keyframes on and inside a 4 x 3 m rectangle; the robot near (4, 0).
  std::vector<Point> kf = {{0, 0}, {1, 0}, {2, 0.05}, {4, 0}, {4, 3}, {0, 3}, {2, 1.5}, {1, 2}, {3.9, 0.1}};
  PgsPlanner pgs;
  pgs.Start(kf, Point{3.5, -0.3});
  ASSERT_EQ(pgs.hull().size(), 4u) << "the corners: points on the edges and inside are no vertices";
  ASSERT_EQ(pgs.tour().size(), 9u) << "start, 4 clockwise, 4 counter-clockwise";
  EXPECT_EQ(pgs.tour().front().x, 4);
  EXPECT_EQ(pgs.tour().front().y, 0);
  // The first pass is clockwise (negative area), the second counter-clockwise.
  const std::vector<Point> cw(pgs.tour().begin(), pgs.tour().begin() + 4);
  const std::vector<Point> ccw(pgs.tour().begin() + 4, pgs.tour().begin() + 8);
  EXPECT_LT(SignedArea(cw), 0);
  EXPECT_GT(SignedArea(ccw), 0);
  EXPECT_EQ(pgs.tour()[4].x, 4);  // back at the start between the passes
  EXPECT_EQ(pgs.tour()[8].x, 4);
  // Facing along the tour: from (4, 0) clockwise is to (0, 0), west.
  ASSERT_TRUE(pgs.Current());
  EXPECT_NEAR(pgs.Current()->yaw, M_PI, 1e-9);
  // Walk it, one vertex unreachable.
  int steps = 0;
  while (!pgs.done()) {
    if (steps == 2) {
      pgs.Unreachable("unreachable: no path");
    } else {
      pgs.Reached();
    }
    ++steps;
  }
  EXPECT_EQ(steps, 9);
  EXPECT_EQ(pgs.reached(), 8u);
  ASSERT_EQ(pgs.skipped().size(), 1u);
  EXPECT_EQ(pgs.skipped()[0].index, 2u);
  EXPECT_EQ(pgs.skipped()[0].reason, "unreachable: no path");
  EXPECT_FALSE(pgs.Current());
}

TEST(PgsPlanner, WithoutClosedLoopsGoesRoundClockwiseAndBackTheSameWay) {
  std::vector<Point> kf = {{0, 0}, {4, 0}, {4, 3}, {0, 3}, {2, 1.5}};
  PgsOptions o;
  o.closed_loops = false;
  PgsPlanner pgs(o);
  pgs.Start(kf, Point{3.5, -0.3});
  // (4,0) clockwise: (0,0), (0,3), (4,3); then back: (0,3), (0,0), (4,0).
  const std::vector<Point> want = {{4, 0}, {0, 0}, {0, 3}, {4, 3}, {0, 3}, {0, 0}, {4, 0}};
  ASSERT_EQ(pgs.tour().size(), want.size()) << "2n-1 waypoints";
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(pgs.tour()[i].x, want[i].x) << i;
    EXPECT_EQ(pgs.tour()[i].y, want[i].y) << i;
  }
  double closed = 0, open = 0;  // travel from the start, against the closed loops'
  PgsPlanner loops;
  loops.Start(kf, Point{3.5, -0.3});
  for (std::size_t i = 1; i < loops.tour().size(); ++i) {
    closed += std::hypot(loops.tour()[i].x - loops.tour()[i - 1].x, loops.tour()[i].y - loops.tour()[i - 1].y);
  }
  for (std::size_t i = 1; i < pgs.tour().size(); ++i) {
    open += std::hypot(pgs.tour()[i].x - pgs.tour()[i - 1].x, pgs.tour()[i].y - pgs.tour()[i - 1].y);
  }
  EXPECT_DOUBLE_EQ(closed, 28.0);
  EXPECT_DOUBLE_EQ(open, 22.0);  // the edge (4,3)-(4,0) not driven, either way
}

// SLAM-aware return lap: the counter-clockwise lap visits only the vertices where the clockwise one
// closed no loop; loops closed everywhere end the tour with the first lap; off, both laps in full.
TEST(PgsPlanner, TheSlamAwareReturnLapVisitsOnlyWhereTheFirstLapClosedNoLoop) {
  const std::vector<Point> kf = {{0, 0}, {4, 0}, {4, 3}, {0, 3}, {2, 1.5}};
  PgsOptions o;
  o.slam_aware_return = true;
  PgsPlanner pgs(o);
  pgs.Start(kf, Point{3.5, -0.3});
  ASSERT_EQ(pgs.tour().size(), 9u) << "planned in full: what the first lap closes is not known yet";
  // Lap 1: (4,0) (0,0) (0,3) (4,3) (4,0). Loops closed 0.5 m from (0,0) and at (4,3), 1.5 m from (0,3).
  pgs.Reached();
  pgs.LoopClosed({0.3, 0.4});
  pgs.Reached();
  pgs.LoopClosed({1.5, 3.0});  // 1.5 m from (0,3), 2.5 m from (4,3): neither
  pgs.Reached();
  pgs.LoopClosed({4.0, 2.2});
  pgs.Reached();
  ASSERT_EQ(pgs.tour().size(), 9u);
  pgs.Reached();  // back at the start: the return lap is trimmed now
  // Return lap was (4,3) (0,3) (0,0) (4,0): (4,3) and (0,0) closed, the start (4,0) not.
  ASSERT_EQ(pgs.tour().size(), 7u);
  EXPECT_EQ(pgs.return_skipped(), 2u);
  ASSERT_TRUE(pgs.Current());
  EXPECT_EQ(pgs.Current()->position.x, 0);
  EXPECT_EQ(pgs.Current()->position.y, 3);
  pgs.LoopClosed({4, 0});  // too late: the return lap is fixed once it starts
  pgs.Reached();
  EXPECT_EQ(pgs.Current()->position.x, 4);
  EXPECT_EQ(pgs.Current()->position.y, 0);
  pgs.Reached();
  EXPECT_TRUE(pgs.done());
  EXPECT_EQ(pgs.reached(), 7u);
  EXPECT_TRUE(pgs.skipped().empty()) << "skipped() is for unreachable vertices";

  // Loops closed at every vertex: the tour ends with the first lap.
  PgsPlanner all(o);
  all.Start(kf, Point{3.5, -0.3});
  for (const Point& v : all.hull()) all.LoopClosed(v);
  for (int i = 0; i < 5; ++i) all.Reached();
  EXPECT_TRUE(all.done());
  EXPECT_EQ(all.return_skipped(), 4u);

  // Off (the default): closures change nothing.
  PgsPlanner plain;
  plain.Start(kf, Point{3.5, -0.3});
  for (const Point& v : plain.hull()) plain.LoopClosed(v);
  int steps = 0;
  while (!plain.done()) plain.Reached(), ++steps;
  EXPECT_EQ(steps, 9);

  // The open tour's return lap the same way: (4,0) (0,0) (0,3) (4,3) | (0,3) (0,0) (4,0).
  PgsOptions open = o;
  open.closed_loops = false;
  PgsPlanner back(open);
  back.Start(kf, Point{3.5, -0.3});
  ASSERT_EQ(back.tour().size(), 7u);
  back.LoopClosed({0, 3});
  for (int i = 0; i < 4; ++i) back.Reached();
  ASSERT_EQ(back.tour().size(), 6u);
  EXPECT_EQ(back.Current()->position.x, 0);
  EXPECT_EQ(back.Current()->position.y, 0);
}

TEST(PgsPlanner, MergesCloseVerticesAndHandlesLinesAndNothing) {
  PgsPlanner pgs;
  pgs.Start({}, Point{});
  EXPECT_TRUE(pgs.done());
  // Keyframes along a corridor: there and back.
  pgs.Start({{0, 0}, {1, 0}, {2, 0}, {5, 0}}, Point{0.2, 0});
  ASSERT_EQ(pgs.tour().size(), 3u);
  EXPECT_EQ(pgs.tour()[0].x, 0);
  EXPECT_EQ(pgs.tour()[1].x, 5);
  EXPECT_EQ(pgs.tour()[2].x, 0);
  // A hull with two vertices 0.2 m apart: one of them kept.
  pgs.Start({{0, 0}, {3, 0}, {3, 0.2}, {0, 3}}, Point{});
  EXPECT_EQ(pgs.hull().size(), 3u);
}

TEST(PgsPlanner, KeepsAtMostMaxVerticesDroppingTheLeastSignificant) {
  // A 4 x 4 m square with a slight bulge in the middle of each side (8 hull vertices).
  const std::vector<Point> pts = {{0, 0}, {2, -0.1}, {4, 0}, {4.1, 2}, {4, 4}, {2, 4.1}, {0, 4}, {-0.1, 2}, {2, 2}};
  PgsOptions o;
  o.min_vertex_spacing_m = 0.5;
  PgsPlanner all(o);
  all.Start(pts, {0, 0});
  EXPECT_EQ(all.hull().size(), 8u);
  o.max_vertices = 4;
  PgsPlanner four(o);
  four.Start(pts, {0, 0});
  ASSERT_EQ(four.hull().size(), 4u);
  for (const Point& v : four.hull()) {
    EXPECT_TRUE((v.x == 0 || v.x == 4) && (v.y == 0 || v.y == 4)) << "a corner, not a bulge: " << v.x << ", " << v.y;
  }
  EXPECT_EQ(four.tour().size(), 9u);  // the start, four clockwise, four counter-clockwise
}

}  // namespace
}  // namespace ralc::pgs_planner
