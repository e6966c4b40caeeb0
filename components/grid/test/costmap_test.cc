// The costmap's inflation, A* against brute force, the Dijkstra wavefront against A*, and line-of-sight
// shortening.
#include "components/grid/core/costmap.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "components/grid/core/distance_transform.h"

namespace ralc::grid {
namespace {

// A w x h grid at 5 cm, free, with a border wall.
OccupancyGrid Room(int w, int h) {
  OccupancyGrid g;
  g.width = w;
  g.height = h;
  g.data.assign(static_cast<std::size_t>(w) * h, 0);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      if (r == 0 || c == 0 || r == h - 1 || c == w - 1) g.data[g.Index(c, r)] = 100;
  return g;
}

TEST(DistanceTransform, MatchesBruteForce) {
  std::mt19937 rng(3);
  std::bernoulli_distribution on(0.03);
  const int w = 37, h = 23;
  std::vector<bool> mask(w * h);
  for (std::size_t k = 0; k < mask.size(); ++k) mask[k] = on(rng);
  mask[5] = true;
  const auto d = DistanceTransform(mask, w, h, -1);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      double best = 1e9;
      for (int k = 0; k < w * h; ++k)
        if (mask[k]) best = std::min(best, std::hypot(c - k % w, r - k / w));
      ASSERT_NEAR(d[r * w + c], best, 1e-9) << c << "," << r;
    }
  }
}

TEST(Costmap, AnObstaclesFringeIsInflatedButUnknownSpaceIsNot) {
  OccupancyGrid g = Room(80, 80);
  g.data[g.Index(20, 20)] = 100;  // a post, with a cell seen too little to classify east of it
  g.data[g.Index(21, 20)] = 40;
  g.data[g.Index(50, 50)] = 40;  // an unclassified cell in the open
  g.data[g.Index(60, 20)] = -1;  // unknown
  CostmapOptions o;
  o.safety_margin_m = 0.05;  // lethal 0.22 m = 4.4 cells
  const Costmap m(g, o);
  EXPECT_FALSE(m.Traversable(g.Index(25, 20)));  // 4 cells from the fringe cell (5 from the post)
  EXPECT_TRUE(m.Traversable(g.Index(26, 20)));
  EXPECT_NEAR(m.Clearance(g.Index(26, 20)), 0.25, 1e-6);
  EXPECT_TRUE(m.Traversable(g.Index(52, 50)));  // not an obstacle's fringe: only itself is not traversable
  EXPECT_FALSE(m.Traversable(g.Index(50, 50)));
  EXPECT_TRUE(m.Traversable(g.Index(62, 20)));  // unknown is not inflated
}

TEST(Costmap, InflatesOccupiedCellsByTheRadiusAndMargin) {
  OccupancyGrid g = Room(80, 80);
  g.data[g.Index(20, 20)] = 100;  // a post
  g.data[g.Index(5, 30)] = -1;    // unknown
  CostmapOptions o;
  o.safety_margin_m = 0.05;  // 0.17 + 0.05 = 0.22 m = 4.4 cells
  const Costmap m(g, o);
  EXPECT_FALSE(m.Traversable(g.Index(20, 24)));  // 4 cells from the post
  EXPECT_TRUE(m.Traversable(g.Index(20, 25)));   // 5 cells
  EXPECT_FALSE(m.Traversable(g.Index(4, 20)));   // 4 cells from the wall
  EXPECT_TRUE(m.Traversable(g.Index(5, 20)));
  EXPECT_FALSE(m.Traversable(g.Index(5, 30)));  // unknown is not traversable
  EXPECT_TRUE(m.Unknown(g.Index(5, 30)));
  // The cost decays with the distance beyond the lethal one and vanishes after inflation_m.
  EXPECT_GT(m.StepCost(g.Index(20, 25)), m.StepCost(g.Index(20, 28)));
  EXPECT_DOUBLE_EQ(m.StepCost(g.Index(20, 34)), 1.0);  // 0.7 m from the post, 1.3 m from the walls
  EXPECT_NEAR(m.Clearance(g.Index(20, 25)), 0.25, 1e-6);
  // (18, 24): 4.47 cells from the post, 2.83 from (20, 22); nothing nearer is traversable.
  EXPECT_EQ(m.NearestTraversable(g.Index(20, 22), 0.3), g.Index(18, 24));
  EXPECT_EQ(m.NearestTraversable(g.Index(20, 22), 0.1), -1);
}

// A robot in an inflated cell is snapped to the nearest traversable cell that leads somewhere, not onto
// an island the inflation left (after a loop closure moved the map, every goal failed from one: "0.0 m^2
// reachable from the robot").
TEST(Costmap, SnapsToTheNearestCellThatLeadsSomewhereNotOntoAnIsland) {
  OccupancyGrid g = Room(80, 80);
  for (int k = 35; k <= 45; ++k) {  // a square ring around (40, 40), 5 cells from its centre
    g.data[g.Index(k, 35)] = g.data[g.Index(k, 45)] = 100;
    g.data[g.Index(35, k)] = g.data[g.Index(45, k)] = 100;
  }
  CostmapOptions o;
  o.safety_margin_m = 0.05;  // lethal 0.22 m = 4.4 cells: only the ring's centre is traversable inside
  const Costmap m(g, o);
  const int island = g.Index(40, 40), here = g.Index(41, 40);
  ASSERT_TRUE(m.Traversable(island));
  ASSERT_FALSE(m.Traversable(here));
  EXPECT_EQ(m.NearestTraversable(here, 0.5), island);
  SearchStats stats;
  EXPECT_FALSE(AStar(m, island, g.Index(60, 60), &stats).has_value());
  EXPECT_EQ(stats.expanded, 1u) << "the island is one cell";
  // 40 cells (0.1 m^2): the nearest cell outside the ring, 9 cells east (0.45 m).
  const int out = m.NearestTraversable(here, 0.5, 40);
  EXPECT_EQ(out, g.Index(50, 40));
  EXPECT_TRUE(AStar(m, out, g.Index(60, 60)).has_value());
  // From a traversable cell of an island too: the four cells 10 away tie, the first in row order wins.
  EXPECT_EQ(m.NearestTraversable(island, 0.5, 40), g.Index(40, 30));
  EXPECT_EQ(m.NearestTraversable(g.Index(60, 60), 0.5, 40), g.Index(60, 60)) << "in the open: itself";
  EXPECT_EQ(m.NearestTraversable(here, 0.4, 40), -1) << "nothing that leads anywhere within 0.4 m";
  EXPECT_EQ(m.NearestTraversable(here, 0.5, 1), island) << "any cell counts with a minimum of 1";
}

TEST(AStar, FindsTheCheapestPathAroundAWallAndAgreesWithDijkstra) {
  OccupancyGrid g = Room(60, 40);
  for (int r = 0; r < 30; ++r) g.data[g.Index(30, r)] = 100;  // a wall with a gap at the top
  CostmapOptions o;
  o.clearance_cost = 0;  // pure length: compare with the geometric answer
  const Costmap m(g, o);
  const int a = g.Index(10, 10), b = g.Index(50, 10);
  SearchStats stats;
  const auto p = AStar(m, a, b, &stats);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->cells.front(), a);
  EXPECT_EQ(p->cells.back(), b);
  for (const int c : p->cells) EXPECT_TRUE(m.Traversable(c));
  // Around the wall's inflated end (row 34.4): at least the two straight legs via that corner, and not
  // much more on 8-connected cells (at most 8% over the Euclidean length).
  const double legs = 2 * std::hypot(20.0, 24.4) * 0.05;
  EXPECT_GT(p->length_m, legs);
  EXPECT_LT(p->length_m, 1.09 * legs);
  const Wavefront wf = Dijkstra(m, a);
  EXPECT_NEAR(wf.cost[b], p->cost, 1e-4);
  EXPECT_NEAR(wf.length[b], p->length_m, 1e-4);
  EXPECT_EQ(wf.PathTo(b).front(), a);
  EXPECT_EQ(wf.PathTo(b).back(), b);
  EXPECT_GT(stats.expanded, 0u);
  // Closing the gap: no path, and the wavefront does not reach b.
  for (int r = 30; r < 40; ++r) g.data[g.Index(30, r)] = 100;
  const Costmap closed(g, o);
  EXPECT_FALSE(AStar(closed, a, b));
  EXPECT_FALSE(Dijkstra(closed, a).Reached(b));
  EXPECT_FALSE(AStar(closed, g.Index(0, 0), b)) << "a start in the wall";
}

TEST(AStar, KeepsItsDistanceFromWallsWhenTheCostSaysSo) {
  // A 1.5 m wide corridor: with the clearance cost the path runs along the middle.
  OccupancyGrid g = Room(100, 32);
  CostmapOptions o;
  o.inflation_m = 1.0;
  const Costmap m(g, o);
  const auto p = AStar(m, g.Index(10, 8), g.Index(90, 8));
  ASSERT_TRUE(p);
  int max_row = 0;
  for (const int c : p->cells) max_row = std::max(max_row, c / g.width);
  EXPECT_GE(max_row, 14);  // pulled towards the centre line (row 15.5)
}

TEST(Costmap, RefusesAGridWhoseDataDoesNotMatchItsSize) {
  OccupancyGrid g = Room(10, 10);
  g.data.pop_back();
  EXPECT_THROW(Costmap(g, CostmapOptions{}), std::invalid_argument);
}

// A random cluttered room: occupied, unclassified and unknown cells.
OccupancyGrid Cluttered(int w, int h, unsigned seed) {
  OccupancyGrid g = Room(w, h);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> cell(0, w * h - 1), kind(0, 9);
  for (int k = 0; k < w * h / 25; ++k) {
    const int v = kind(rng);
    g.data[cell(rng)] = static_cast<std::int8_t>(v < 5 ? 100 : v < 8 ? -1 : 40);
  }
  return g;
}

void ExpectSameCostmap(const Costmap& a, const Costmap& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.grid().width, b.grid().width);
  EXPECT_EQ(a.grid().data, b.grid().data);
  for (int c = 0; c < a.size(); ++c) {
    ASSERT_EQ(a.Free(c), b.Free(c)) << c;
    ASSERT_EQ(a.Obstacle(c), b.Obstacle(c)) << c;
    ASSERT_EQ(a.Traversable(c), b.Traversable(c)) << c;
    ASSERT_EQ(a.Clearance(c), b.Clearance(c)) << c;
    ASSERT_EQ(a.StepCost(c), b.StepCost(c)) << c;
  }
}

TEST(Costmap, AssignedInKeptStorageEqualsANewOneWhateverItHeldBefore) {
  CostmapOptions o;
  Costmap kept;
  EXPECT_EQ(kept.size(), 0);
  Wavefront kept_wf;
  SearchWorkspace workspace;
  // Larger, smaller, the same size with other contents, other options: each time as a new one.
  const std::vector<std::pair<OccupancyGrid, double>> grids = {{Cluttered(90, 70, 1), 0.08},
                                                               {Cluttered(40, 30, 2), 0.08},
                                                               {Cluttered(40, 30, 3), 0.08},
                                                               {Cluttered(40, 30, 3), 0.0}};
  for (const auto& [g, margin] : grids) {
    o.safety_margin_m = margin;
    kept.Assign(g, o);
    const Costmap fresh(g, o);
    ExpectSameCostmap(kept, fresh);
    const int start = fresh.NearestTraversable(fresh.CellAt(1.0, 0.75), 0.5);
    ASSERT_GE(start, 0);
    Dijkstra(kept, start, &kept_wf);
    const Wavefront wf = Dijkstra(fresh, start);
    EXPECT_EQ(kept_wf.cost, wf.cost);
    EXPECT_EQ(kept_wf.length, wf.length);
    EXPECT_EQ(kept_wf.parent, wf.parent);
    // A* in a kept workspace: the same path as with its own storage, to the farthest reached cell.
    int far = start;
    for (int c = 0; c < fresh.size(); ++c) {
      if (wf.Reached(c) && wf.cost[c] > wf.cost[far]) far = c;
    }
    const auto own = AStar(fresh, start, far);
    const auto reused = AStar(kept, start, far, nullptr, &workspace);
    ASSERT_TRUE(own && reused);
    EXPECT_EQ(reused->cells, own->cells);
    EXPECT_EQ(reused->cost, own->cost);
    // And bounded by a cost.
    Dijkstra(kept, start, &kept_wf, 0.5);
    const Wavefront bounded = Dijkstra(fresh, start, 0.5);
    EXPECT_EQ(kept_wf.cost, bounded.cost);
    EXPECT_EQ(kept_wf.parent, bounded.parent);
  }
  // A start that is not traversable leaves nothing reached, whatever the wavefront held.
  Dijkstra(kept, 0, &kept_wf);
  EXPECT_FALSE(kept_wf.Reached(0));
  EXPECT_EQ(std::count(kept_wf.parent.begin(), kept_wf.parent.end(), -1), kept.size());
}

TEST(Costmap, AssigningAMalformedGridThrowsAndLeavesItEmpty) {
  Costmap m(Room(10, 10), CostmapOptions{});
  OccupancyGrid bad = Room(12, 12);
  bad.data.pop_back();
  EXPECT_THROW(m.Assign(bad, CostmapOptions{}), std::invalid_argument);
  EXPECT_EQ(m.size(), 0);
  EXPECT_EQ(m.CellAt(0.1, 0.1), -1);
}

TEST(ShortenPath, DoesNotCutCornersTheCostSaysToKeepAwayFrom) {
  // Around a wall's end with a strong clearance cost: the shortened path keeps at least the clearance the
  // A* path had at the corner (a pure line-of-sight shortcut hugs the lethal boundary).
  OccupancyGrid h = Room(80, 60);
  for (int r = 0; r < 35; ++r) h.data[h.Index(40, r)] = 100;
  CostmapOptions o;
  o.inflation_m = 0.6;
  o.clearance_cost = 5.0;
  const Costmap m(h, o);
  const auto p = AStar(m, h.Index(20, 10), h.Index(60, 10));
  ASSERT_TRUE(p);
  double path_min = 1e9;
  for (const int c : p->cells) path_min = std::min(path_min, m.Clearance(c));
  const auto s = ShortenPath(m, p->cells);
  double short_min = 1e9;
  for (std::size_t i = 1; i < s.size(); ++i) {
    for (int k = 0; k <= 50; ++k) {
      const double t = k / 50.0;
      const int c = m.CellAt(s[i - 1].first + t * (s[i].first - s[i - 1].first),
                             s[i - 1].second + t * (s[i].second - s[i - 1].second));
      short_min = std::min(short_min, m.Clearance(c));
    }
  }
  EXPECT_GE(short_min, path_min - 0.05 - 1e-9);  // within a cell of the A* path's clearance
  EXPECT_GT(short_min, o.robot_radius_m + o.safety_margin_m + 0.05);
  EXPECT_LT(s.size(), p->cells.size());
}

TEST(ShortenPath, StraightensAnOpenRoomPathToItsEnds) {
  const OccupancyGrid g = Room(40, 40);
  CostmapOptions o;
  o.clearance_cost = 0;
  const Costmap m(g, o);
  const auto p = AStar(m, g.Index(8, 8), g.Index(30, 20));
  ASSERT_TRUE(p);
  const auto s = ShortenPath(m, p->cells);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.front(), m.Centre(g.Index(8, 8)));
  EXPECT_EQ(s.back(), m.Centre(g.Index(30, 20)));
  // Around a wall it keeps the corner.
  OccupancyGrid h = Room(60, 40);
  for (int r = 0; r < 30; ++r) h.data[h.Index(30, r)] = 100;
  const Costmap mh(h, o);
  const auto q = AStar(mh, h.Index(10, 10), h.Index(50, 10));
  ASSERT_TRUE(q);
  const auto sq = ShortenPath(mh, q->cells);
  EXPECT_GE(sq.size(), 3u);
  for (std::size_t i = 1; i < sq.size(); ++i)
    EXPECT_TRUE(mh.LineOfSight(mh.CellAt(sq[i - 1].first, sq[i - 1].second), mh.CellAt(sq[i].first, sq[i].second)));
}

}  // namespace
}  // namespace ralc::grid
