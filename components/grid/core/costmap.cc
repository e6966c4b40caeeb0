#include "components/grid/core/costmap.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include "components/grid/core/distance_transform.h"

namespace ralc::grid {

using common::config::Range;

const common::config::Schema<CostmapOptions>& CostmapOptions::Schema() {
  static const auto schema =
      common::config::Schema<CostmapOptions>()
          .Field("robot_radius_m", &CostmapOptions::robot_radius_m, "the robot's disc", Range<double>{0.01, 5.0})
          .Field("safety_margin_m", &CostmapOptions::safety_margin_m,
                 "lethal closer than radius + margin to an occupied cell", Range<double>{0.0, 2.0})
          .Field("inflation_m", &CostmapOptions::inflation_m,
                 "beyond the lethal distance the extra cost decays to 0 over this", Range<double>{0.0, 5.0})
          .Field("clearance_cost", &CostmapOptions::clearance_cost, "extra cost per metre right at the lethal distance",
                 Range<double>{0.0, 100.0})
          .Field("occupied_percent", &CostmapOptions::occupied_percent, "a cell at or above this is an obstacle",
                 Range<int>{1, 100})
          .Field("free_percent", &CostmapOptions::free_percent, "a known cell below this is free", Range<int>{1, 100})
          .Check([](const CostmapOptions& o) -> std::optional<common::config::Violation> {
            if (o.free_percent > o.occupied_percent)
              return common::config::Violation{"free_percent", "must not exceed occupied_percent"};
            return std::nullopt;
          });
  return schema;
}

Costmap::Costmap(const OccupancyGrid& grid, const CostmapOptions& options) { Assign(grid, options); }

void Costmap::Assign(const OccupancyGrid& grid, const CostmapOptions& options) {
  if (grid.width < 0 || grid.height < 0 ||
      grid.data.size() != static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height)) {
    grid_ = OccupancyGrid{};
    free_.clear(), traversable_.clear(), obstacle_.clear(), clearance_.clear(), step_cost_.clear();
    throw std::invalid_argument("Costmap: grid data has " + std::to_string(grid.data.size()) + " cells for " +
                                std::to_string(grid.width) + " x " + std::to_string(grid.height));
  }
  grid_ = grid;  // reuses data's storage
  options_ = options;
  const int n = size();
  free_.assign(n, false);
  std::vector<bool>& occupied = occupied_;
  occupied.assign(n, false);
  for (int k = 0; k < n; ++k) {
    const int v = grid_.data[k];
    occupied[k] = v >= options_.occupied_percent;
    free_[k] = v >= 0 && v < options_.free_percent;
  }
  // An obstacle's fringe (a cell seen too little to classify, next to an occupied one) keeps the robot
  // away as the obstacle does: furniture corners, seen at grazing angles, are often that, and paths
  // passing one cell from them brought the robot's disc against the real corner.
  auto touches_occupied = [&](int c, int r) {
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        if (grid_.InBounds(c + dc, r + dr) && occupied[grid_.Index(c + dc, r + dr)]) return true;
      }
    }
    return false;
  };
  obstacle_ = occupied;
  for (int r = 0; r < grid_.height; ++r) {
    for (int c = 0; c < grid_.width; ++c) {
      const int k = grid_.Index(c, r);
      if (!occupied[k] && grid_.data[k] >= options_.free_percent && touches_occupied(c, r)) obstacle_[k] = true;
    }
  }
  const double res = grid_.resolution_m;
  DistanceTransform(obstacle_, grid_.width, grid_.height, 1e6, &distance_);
  const std::vector<double>& d = distance_;
  clearance_.resize(n);
  step_cost_.resize(n);
  traversable_.assign(n, 0);
  const double lethal = options_.robot_radius_m + options_.safety_margin_m;
  for (int k = 0; k < n; ++k) {
    const double c = d[k] * res;
    clearance_[k] = static_cast<float>(c);
    traversable_[k] = free_[k] && c >= lethal ? 1 : 0;
    const double beyond = c - lethal;
    double extra = 0;
    if (options_.inflation_m > 0 && beyond < options_.inflation_m) {
      const double t = 1.0 - std::max(0.0, beyond) / options_.inflation_m;
      extra = options_.clearance_cost * t * t;
    }
    step_cost_[k] = static_cast<float>(1.0 + extra);
  }
}

int Costmap::CellAt(double x, double y) const {
  const int c = grid_.Col(x), r = grid_.Row(y);
  return grid_.InBounds(c, r) ? grid_.Index(c, r) : -1;
}

std::pair<double, double> Costmap::Centre(int cell) const {
  return {grid_.CellX(cell % grid_.width), grid_.CellY(cell / grid_.width)};
}

int Costmap::NearestTraversable(int cell, double radius_m) const {
  if (cell < 0 || cell >= size()) return -1;
  if (traversable_[cell]) return cell;
  const int w = grid_.width;
  const int reach = static_cast<int>(std::ceil(radius_m / grid_.resolution_m));
  const int c0 = cell % w, r0 = cell / w;
  int best = -1;
  double best_d2 = 1e300;
  for (int r = r0 - reach; r <= r0 + reach; ++r) {
    for (int c = c0 - reach; c <= c0 + reach; ++c) {
      if (!grid_.InBounds(c, r)) continue;
      const double d2 = 1.0 * (c - c0) * (c - c0) + 1.0 * (r - r0) * (r - r0);
      if (d2 > 1.0 * reach * reach || d2 >= best_d2) continue;
      if (traversable_[grid_.Index(c, r)]) best = grid_.Index(c, r), best_d2 = d2;
    }
  }
  return best;
}

bool Costmap::LineOfSight(int a, int b) const {
  // Samples every quarter cell along the segment between the centres: a corner touched for less than a
  // quarter cell is missed, which the safety margin of the traversable cells covers.
  const auto [xa, ya] = Centre(a);
  const auto [xb, yb] = Centre(b);
  const double len = std::hypot(xb - xa, yb - ya);
  const int steps = std::max(1, static_cast<int>(std::ceil(len / (0.25 * grid_.resolution_m))));
  for (int k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / steps;
    const int cell = CellAt(xa + t * (xb - xa), ya + t * (yb - ya));
    if (cell < 0 || !traversable_[cell]) return false;
  }
  return true;
}

namespace {

constexpr int kDc[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDr[8] = {0, 0, 1, -1, 1, -1, 1, -1};
constexpr double kLen[8] = {1, 1, 1, 1, M_SQRT2, M_SQRT2, M_SQRT2, M_SQRT2};

// A binary min-heap on a kept vector: the order std::priority_queue<OpenEntry, ..., std::greater<>> pops in.
void PushOpen(std::vector<OpenEntry>& open, double f, int cell) {
  open.push_back({f, cell});
  std::push_heap(open.begin(), open.end(), std::greater<>{});
}
int PopOpen(std::vector<OpenEntry>& open) {
  const int cell = open.front().cell;
  std::pop_heap(open.begin(), open.end(), std::greater<>{});
  open.pop_back();
  return cell;
}

// The sides of each diagonal step (k = 4..7: (+1,+1), (+1,-1), (-1,+1), (-1,-1)) among k = 0..3.
constexpr int kSideA[8] = {0, 1, 2, 3, 0, 0, 1, 1}, kSideB[8] = {0, 1, 2, 3, 2, 3, 2, 3};

// The 8-connected steps every search here takes, in one place: f(v, k) for each neighbour v of `u` the
// robot may step to (traversable and in bounds; a diagonal step may not cut the corner of a
// non-traversable cell), k indexing kDc/kDr/kLen. The four side neighbours are looked up once (a diagonal
// step needs both of its sides).
template <typename F>
inline void ForEachStep(const Costmap& m, int u, const F& f) {
  const auto& g = m.grid();
  const int w = g.width;
  const int c = u % w, r = u / w;
  bool side[4];
  for (int k = 0; k < 4; ++k) {
    const int nc = c + kDc[k], nr = r + kDr[k];
    side[k] = g.InBounds(nc, nr) && m.Traversable(g.Index(nc, nr));
  }
  for (int k = 0; k < 8; ++k) {
    if (!side[kSideA[k]] || !side[kSideB[k]]) continue;
    const int v = g.Index(c + kDc[k], r + kDr[k]);
    if (k >= 4 && !m.Traversable(v)) continue;
    f(v, k);
  }
}

// A step's cost is its length times the mean of its two cells' step costs: half_len[k] * (StepCost(u) +
// StepCost(v)), half_len computed once per search, the same arithmetic for A* and Dijkstra.
struct StepLengths {
  explicit StepLengths(double resolution_m) {
    for (int k = 0; k < 8; ++k) {
      full[k] = kLen[k] * resolution_m;
      half[k] = kLen[k] * resolution_m * 0.5;
    }
  }
  double full[8], half[8];
};

}  // namespace

int Costmap::NearestTraversable(int cell, double radius_m, int min_cells) const {
  if (cell < 0 || cell >= size()) return -1;
  const int w = grid_.width;
  const int reach = static_cast<int>(std::ceil(radius_m / grid_.resolution_m));
  const int c0 = cell % w, r0 = cell / w;
  std::vector<std::pair<double, int>> candidates;  // (squared distance in cells, cell), nearest first
  for (int r = r0 - reach; r <= r0 + reach; ++r) {
    for (int c = c0 - reach; c <= c0 + reach; ++c) {
      if (!grid_.InBounds(c, r)) continue;
      const double d2 = 1.0 * (c - c0) * (c - c0) + 1.0 * (r - r0) * (r - r0);
      if (d2 <= 1.0 * reach * reach && traversable_[grid_.Index(c, r)]) candidates.emplace_back(d2, grid_.Index(c, r));
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::unordered_set<int> small;  // cells of the components found smaller than min_cells
  for (const auto& [d2, start] : candidates) {
    if (small.count(start) != 0) continue;
    // Flood the candidate's component until it is large enough (or is all there is).
    std::vector<int> queue{start};
    std::unordered_set<int> in{start};
    while (!queue.empty() && static_cast<int>(in.size()) < min_cells) {
      const int u = queue.back();
      queue.pop_back();
      ForEachStep(*this, u, [&](int v, int) {
        if (in.insert(v).second) queue.push_back(v);
      });
    }
    if (static_cast<int>(in.size()) >= min_cells) return start;
    small.insert(in.begin(), in.end());
  }
  return -1;
}

std::optional<Path> AStar(const Costmap& m, int start, int goal, SearchStats* stats, SearchWorkspace* workspace) {
  const int n = m.size();
  if (start < 0 || goal < 0 || start >= n || goal >= n || !m.Traversable(start) || !m.Traversable(goal))
    return std::nullopt;
  const auto& g = m.grid();
  const int w = g.width;
  const int gc = goal % w, gr = goal / w;
  auto h = [&](int cell) {
    const int dc = std::abs(cell % w - gc), dr = std::abs(cell / w - gr);
    return g.resolution_m * (std::max(dc, dr) + (M_SQRT2 - 1.0) * std::min(dc, dr));
  };
  SearchWorkspace own;
  SearchWorkspace& ws = workspace != nullptr ? *workspace : own;
  std::vector<double>& cost = ws.cost;
  std::vector<int>& parent = ws.parent;
  std::vector<std::uint8_t>& closed = ws.closed;
  std::vector<OpenEntry>& open = ws.open;
  cost.assign(n, std::numeric_limits<double>::infinity());
  parent.assign(n, -1);
  closed.assign(n, 0);
  open.clear();
  cost[start] = 0;
  PushOpen(open, h(start), start);
  const StepLengths len(g.resolution_m);
  std::size_t expanded = 0;
  while (!open.empty()) {
    const int u = PopOpen(open);
    if (closed[u]) continue;
    closed[u] = true;
    ++expanded;
    if (u == goal) break;
    const double cost_u = cost[u], step_u = m.StepCost(u);
    ForEachStep(m, u, [&](int v, int k) {
      const double nc = cost_u + len.half[k] * (step_u + m.StepCost(v));
      if (nc < cost[v]) {
        cost[v] = nc;
        parent[v] = u;
        PushOpen(open, nc + h(v), v);
      }
    });
  }
  if (stats != nullptr) stats->expanded = expanded;
  if (!closed[goal]) return std::nullopt;
  Path p;
  p.cost = cost[goal];
  for (int v = goal; v >= 0; v = parent[v]) p.cells.push_back(v);
  std::reverse(p.cells.begin(), p.cells.end());
  for (std::size_t i = 1; i < p.cells.size(); ++i) {
    const int a = p.cells[i - 1], b = p.cells[i];
    p.length_m += std::hypot(a % w - b % w, a / w - b / w) * g.resolution_m;
  }
  return p;
}

std::vector<int> Wavefront::PathTo(int cell) const {
  std::vector<int> out;
  if (!Reached(cell)) return out;
  for (int v = cell; v >= 0; v = parent[v]) out.push_back(v);
  std::reverse(out.begin(), out.end());
  return out;
}

Wavefront Dijkstra(const Costmap& m, int start, double max_cost) {
  Wavefront wf;
  Dijkstra(m, start, &wf, max_cost);
  return wf;
}

void Dijkstra(const Costmap& m, int start, Wavefront* into, double max_cost) {
  constexpr float kUnreached = std::numeric_limits<float>::infinity();
  const int n = m.size();
  Wavefront& wf = *into;
  wf.cost.assign(n, kUnreached);
  wf.length.assign(n, kUnreached);
  wf.parent.assign(n, -1);
  if (start < 0 || start >= n || !m.Traversable(start)) return;
  const auto& g = m.grid();
  // Tentative costs and lengths in double; a cell is closed once its final cost is written to wf.cost
  // (finite from then on, +inf before).
  std::vector<double>& cost = wf.work_cost;
  std::vector<double>& length = wf.work_length;
  cost.assign(n, std::numeric_limits<double>::infinity());
  length.assign(n, 0.0);
  std::vector<OpenEntry>& open = wf.work_open;
  open.clear();
  cost[start] = 0;
  PushOpen(open, 0, start);
  const StepLengths len(g.resolution_m);
  while (!open.empty()) {
    const int u = PopOpen(open);
    if (wf.cost[u] != kUnreached) continue;  // closed
    wf.cost[u] = static_cast<float>(cost[u]);
    wf.length[u] = static_cast<float>(length[u]);
    const double cost_u = cost[u], step_u = m.StepCost(u);
    ForEachStep(m, u, [&](int v, int k) {
      const double nc = cost_u + len.half[k] * (step_u + m.StepCost(v));
      if (nc < cost[v] && nc <= max_cost) {
        cost[v] = nc;
        length[v] = length[u] + len.full[k];
        wf.parent[v] = u;
        PushOpen(open, nc, v);
      }
    });
  }
}

namespace {

// The smallest clearance along the straight segment between two cell centres, or -1 when it leaves the
// traversable cells.
double SegmentClearance(const Costmap& m, int a, int b) {
  const auto [xa, ya] = m.Centre(a);
  const auto [xb, yb] = m.Centre(b);
  const double len = std::hypot(xb - xa, yb - ya);
  const int steps = std::max(1, static_cast<int>(std::ceil(len / (0.25 * m.grid().resolution_m))));
  double lowest = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / steps;
    const int cell = m.CellAt(xa + t * (xb - xa), ya + t * (yb - ya));
    if (cell < 0 || !m.Traversable(cell)) return -1;
    lowest = std::min(lowest, m.Clearance(cell));
  }
  return lowest;
}

}  // namespace

std::vector<std::pair<double, double>> ShortenPath(const Costmap& m, const std::vector<int>& cells) {
  std::vector<std::pair<double, double>> out;
  if (cells.empty()) return out;
  out.push_back(m.Centre(cells.front()));
  const double slack = 0.5 * m.grid().resolution_m;
  std::size_t last = 0;
  while (last + 1 < cells.size()) {
    // Forward while the straight segment from the last kept cell stays on traversable cells and comes no
    // nearer to obstacles than the stretch of path it replaces does (half a cell of slack): corners keep
    // the clearance A* paid for, the approach to a goal near a wall is as direct as the path's own.
    std::size_t next = last + 1;
    double stretch = std::min(m.Clearance(cells[last]), m.Clearance(cells[next]));
    while (next + 1 < cells.size()) {
      const double with_next = std::min(stretch, static_cast<double>(m.Clearance(cells[next + 1])));
      const double seg = SegmentClearance(m, cells[last], cells[next + 1]);
      if (seg < 0 || seg < with_next - slack) break;
      stretch = with_next;
      ++next;
    }
    out.push_back(m.Centre(cells[next]));
    last = next;
  }
  return out;
}

}  // namespace ralc::grid
