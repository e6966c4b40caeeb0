#include "components/mapper/core/global_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "components/common/core/errors.h"

namespace ralc::mapper {

using common::config::Range;

const common::config::Schema<MapperOptions>& MapperOptions::Schema() {
  static const auto schema =
      common::config::Schema<MapperOptions>()
          .Field("resolution_m", &MapperOptions::resolution_m, "global map cell size", Range<double>{0.01, 1.0})
          .Field("max_log_odds", &MapperOptions::max_log_odds, "clamp of the fused log-odds", Range<double>{0.1, 50.0})
          .Field("occupied_threshold", &MapperOptions::occupied_threshold, "occupied above this probability",
                 Range<double>{0.5, 1.0})
          .Field("free_threshold", &MapperOptions::free_threshold, "free below this probability",
                 Range<double>{0.0, 0.5})
          .Field("move_epsilon_m", &MapperOptions::move_epsilon_m, "keyframe motion that re-renders",
                 Range<double>{0.0, 1.0});
  return schema;
}

namespace {

struct Box {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  void Extend(const Box& b) {
    x0 = std::min(x0, b.x0), y0 = std::min(y0, b.y0), x1 = std::max(x1, b.x1), y1 = std::max(y1, b.y1);
  }
};

// The map-frame bounding box of grid `g` placed at `p`.
Box Footprint(const GridData& g, const Pose2& p) {
  Box b;
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  for (const double lx : {g.origin_x, g.origin_x + g.width * g.resolution_m}) {
    for (const double ly : {g.origin_y, g.origin_y + g.height * g.resolution_m}) {
      const double x = p.x + c * lx - s * ly, y = p.y + s * lx + c * ly;
      if (!std::isfinite(x) || !std::isfinite(y)) {  // NaN would pass min and max unseen
        const double inf = std::numeric_limits<double>::infinity();
        return Box{-inf, -inf, inf, inf};
      }
      b.x0 = std::min(b.x0, x), b.y0 = std::min(b.y0, y), b.x1 = std::max(b.x1, x), b.y1 = std::max(b.y1, y);
    }
  }
  return b;
}

// The union of the submaps' footprints where `pose_of(entry)` places them (nullptr: not placed; empty,
// x0 > x1, when none is).
template <class Submaps, class PoseOf>
Box PlacedBounds(const Submaps& submaps, PoseOf pose_of) {
  Box all;
  for (const auto& [id, e] : submaps) {
    const Pose2* p = pose_of(e);
    if (p == nullptr || e.submap.grid.width == 0) continue;
    all.Extend(Footprint(e.submap.grid, *p));
  }
  return all;
}

// How far from the map's origin a placed submap may reach: its cells' indices must fit the render's
// integers (found by fuzz_checkpoint_state: a submap placed at 2e301 m).
constexpr double kMaxCoordinate = 1e7;

// The cells a render of `b` allocates (at most; 0 when empty; infinite when `b` reaches beyond
// kMaxCoordinate or is not finite).
double Cells(const Box& b, double res) {
  if (b.x0 > b.x1 || b.y0 > b.y1) return 0;
  for (const double v : {b.x0, b.y0, b.x1, b.y1}) {
    if (!(std::abs(v) <= kMaxCoordinate)) return std::numeric_limits<double>::infinity();
  }
  return (std::ceil((b.x1 - b.x0) / res) + 1) * (std::ceil((b.y1 - b.y0) / res) + 1);
}

}  // namespace

GlobalMap::GlobalMap(const MapperOptions& options) : options_(options) { last_.resolution_m = options.resolution_m; }

void GlobalMap::CheckGrid(const GridData& g, std::uint64_t id) {
  if (g.width < 0 || g.height < 0 || g.data.size() != static_cast<std::size_t>(g.width) * g.height ||
      !grid::ValidResolution(g.resolution_m) || !(std::abs(g.origin_x) <= kMaxCoordinate) ||
      !(std::abs(g.origin_y) <= kMaxCoordinate)) {
    char text[160];
    std::snprintf(
        text, sizeof text, "submap %llu: a grid of %d x %d cells (%zu of data) at %.3g m, origin (%.3g, %.3g)",
        static_cast<unsigned long long>(id), g.width, g.height, g.data.size(), g.resolution_m, g.origin_x, g.origin_y);
    throw std::invalid_argument(text);
  }
}

void GlobalMap::AddSubmap(SubmapIn s) {
  const std::uint64_t id = s.submap_id;
  CheckGrid(s.grid, id);
  if (const auto k = keyframes_.find(s.keyframe_id); k != keyframes_.end() && s.grid.width > 0) {
    Box all =
        PlacedBounds(submaps_, [&](const Entry& e) { return e.pose && e.submap.submap_id != id ? &*e.pose : nullptr; });
    all.Extend(Footprint(s.grid, k->second));
    CheckSpan(Cells(all, options_.resolution_m), "submap " + std::to_string(id));
  }
  auto& e = submaps_[id];
  e.submap = std::move(s);
  e.stale = true;
  const auto k = keyframes_.find(e.submap.keyframe_id);
  if (k != keyframes_.end()) e.pose = k->second;
  dirty_ = true;
}

bool GlobalMap::SetKeyframePoses(const std::map<std::uint64_t, Pose2>& poses, bool complete,
                                 const std::set<std::uint64_t>& anchors) {
  for (const auto& [id, p] : poses) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta)) {
      throw std::invalid_argument("keyframe " + std::to_string(id) + ": a pose that is not finite");
    }
  }
  bool moved = false;
  std::map<std::uint64_t, Pose2> placed = poses;
  // Worked out on a copy: nothing changes when the result is refused.
  std::map<std::uint64_t, Attachment> attached = attached_;
  if (complete && !poses.empty()) {
    // Newly missing keyframes attach to the nearest present one (by their last poses).
    for (const auto& [id, last] : keyframes_) {
      if (poses.count(id) != 0 || attached.count(id) != 0) continue;
      std::uint64_t best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (const auto& [other, q] : poses) {
        if (!anchors.empty() && anchors.count(other) == 0) continue;
        const auto known = keyframes_.find(other);
        const Pose2& at = known != keyframes_.end() ? known->second : q;
        const double d = std::hypot(at.x - last.x, at.y - last.y);
        if (d < best_d) best = other, best_d = d;
      }
      const auto known = keyframes_.find(best);
      attached[id] = Attachment{best, (known != keyframes_.end() ? known->second : poses.at(best)).Inverse() * last};
    }
    // Attached keyframes follow their attachment (which may itself be attached).
    std::function<std::optional<Pose2>(std::uint64_t, int)> resolve = [&](std::uint64_t id,
                                                                          int depth) -> std::optional<Pose2> {
      if (const auto it = placed.find(id); it != placed.end()) return it->second;
      const auto a = attached.find(id);
      if (a == attached.end() || depth > 64) return std::nullopt;
      const auto to = resolve(a->second.to, depth + 1);
      if (!to) return std::nullopt;
      return placed[id] = *to * a->second.relative;
    };
    for (const auto& [id, a] : attached) resolve(id, 0);
  }
  // A submap goes to its keyframe's new pose, or stays where it was (its keyframe not yet known, or
  // missing from a partial update).
  const auto new_pose = [&](const Entry& e) -> const Pose2* {
    const auto k = placed.find(e.submap.keyframe_id);
    return k != placed.end() ? &k->second : e.pose ? &*e.pose : nullptr;
  };
  CheckSpan(Cells(PlacedBounds(submaps_, new_pose), options_.resolution_m),
            "the poses of " + std::to_string(poses.size()) + " keyframes");
  attached_ = std::move(attached);
  for (const auto& [id, p] : placed) keyframes_[id] = p;
  for (auto& [id, e] : submaps_) {
    const auto k = placed.find(e.submap.keyframe_id);
    if (k == placed.end()) continue;  // not yet known (or missing from a partial update): keeps its last pose
    const Pose2& p = k->second;
    if (!e.pose || std::hypot(p.x - e.pose->x, p.y - e.pose->y) > options_.move_epsilon_m ||
        std::abs(pose_graph::WrapAngle(p.theta - e.pose->theta)) > 0.002) {
      e.pose = p;
      e.stale = true;
      moved = true;
    }
  }
  dirty_ = dirty_ || moved;
  return moved;
}

std::size_t GlobalMap::placed_count() const {
  std::size_t n = 0;
  for (const auto& [id, e] : submaps_) n += e.pose ? 1 : 0;
  return n;
}

namespace {

constexpr double kFixedPoint = 4096.0;  // a submap's log-odds (|l| <= 4.6) in 1/4096 steps fit an int16
constexpr std::int16_t kUnknown = std::numeric_limits<std::int16_t>::min();

// The log-odds of an occupancy percent (clamped to 1..99 %).
const std::array<double, 101>& LogOdds() {
  static const std::array<double, 101> table = [] {
    std::array<double, 101> t{};
    for (int v = 0; v <= 100; ++v) {
      const double p = std::clamp(v / 100.0, 0.01, 0.99);
      t[static_cast<std::size_t>(v)] = std::log(p / (1.0 - p));
    }
    return t;
  }();
  return table;
}

}  // namespace

GlobalMap::Contribution GlobalMap::Draw(const Entry& e) const {
  const GridData& g = e.submap.grid;
  const Pose2& p = *e.pose;
  const double res = options_.resolution_m;
  const Box b = Footprint(g, p);
  Contribution out;
  out.col0 = static_cast<std::int64_t>(std::floor(b.x0 / res));
  out.row0 = static_cast<std::int64_t>(std::floor(b.y0 / res));
  out.width = static_cast<int>(static_cast<std::int64_t>(std::floor(b.x1 / res)) - out.col0 + 1);
  out.height = static_cast<int>(static_cast<std::int64_t>(std::floor(b.y1 / res)) - out.row0 + 1);
  out.cells.assign(static_cast<std::size_t>(out.width) * out.height, kUnknown);
  const auto& lut = LogOdds();
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  for (int row = 0; row < out.height; ++row) {
    for (int col = 0; col < out.width; ++col) {
      // Global cell centre into the submap's frame (inverse of T_map_keyframe).
      const double x = (static_cast<double>(out.col0 + col) + 0.5) * res - p.x;
      const double y = (static_cast<double>(out.row0 + row) + 0.5) * res - p.y;
      const double lx = c * x + s * y, ly = -s * x + c * y;
      // Bilinear interpolation of the submap's log-odds between the four nearest cell centres (over the
      // known ones): nearest-cell sampling would alias one-cell walls differently for every pose.
      const double fx = (lx - g.origin_x) / g.resolution_m - 0.5, fy = (ly - g.origin_y) / g.resolution_m - 0.5;
      const int sc = static_cast<int>(std::floor(fx)), sr = static_cast<int>(std::floor(fy));
      const double ax = fx - sc, ay = fy - sr;
      double sum = 0, weight = 0;
      for (int dr = 0; dr <= 1; ++dr) {
        for (int dc = 0; dc <= 1; ++dc) {
          const int cc = sc + dc, rr = sr + dr;
          if (cc < 0 || rr < 0 || cc >= g.width || rr >= g.height) continue;
          const int v = g.at(cc, rr);
          if (v < 0) continue;
          const double wgt = (dc ? ax : 1 - ax) * (dr ? ay : 1 - ay);
          sum += wgt * lut[static_cast<std::size_t>(std::min(v, 100))];
          weight += wgt;
        }
      }
      if (weight < 0.25) continue;
      out.cells[static_cast<std::size_t>(row) * out.width + col] =
          static_cast<std::int16_t>(std::clamp<long>(std::lround(sum / weight * kFixedPoint), kUnknown + 1, 32767));
    }
  }
  return out;
}

void GlobalMap::MakeRoom(const Contribution& c) {
  Sums& m = sums_;
  if (m.width > 0 && c.col0 >= m.col0 && c.row0 >= m.row0 && c.col0 + c.width <= m.col0 + m.width &&
      c.row0 + c.height <= m.row0 + m.height) {
    return;
  }
  // Grow to the union, with a margin so that exploring outwards does not reallocate at every submap.
  std::int64_t col0 = c.col0, row0 = c.row0, col1 = c.col0 + c.width, row1 = c.row0 + c.height;
  const auto cells = [&] { return static_cast<double>(col1 - col0) * static_cast<double>(row1 - row0); };
  bool rebuild = false;
  if (m.width > 0) {
    col0 = std::min(col0, m.col0), row0 = std::min(row0, m.row0);
    col1 = std::max(col1, m.col0 + m.width), row1 = std::max(row1, m.row0 + m.height);
    if (cells() > static_cast<double>(kMaxRenderCells)) {
      // The union with where the map was (submaps moved far, all together) is too large: only what is
      // drawn now, and `c`, count (within the bound: SetKeyframePoses and AddSubmap check it).
      rebuild = true;
      col0 = c.col0, row0 = c.row0, col1 = c.col0 + c.width, row1 = c.row0 + c.height;
      for (const auto& [id, e] : submaps_) {
        if (!e.drawn || e.drawn->width <= 0 || e.drawn->height <= 0) continue;
        const Contribution& d = *e.drawn;
        col0 = std::min(col0, d.col0), row0 = std::min(row0, d.row0);
        col1 = std::max(col1, d.col0 + d.width), row1 = std::max(row1, d.row0 + d.height);
      }
    }
  }
  constexpr std::int64_t kMargin = 64;
  if ((static_cast<double>(col1 - col0) + 2 * kMargin) * (static_cast<double>(row1 - row0) + 2 * kMargin) <=
      static_cast<double>(kMaxRenderCells)) {
    col0 -= kMargin, row0 -= kMargin, col1 += kMargin, row1 += kMargin;
  }
  if (!(cells() <= static_cast<double>(kMaxRenderCells))) {
    throw std::logic_error("GlobalMap: the drawn submaps span more than kMaxRenderCells (unchecked placement)");
  }
  Sums grown;
  grown.col0 = col0, grown.row0 = row0;
  grown.width = static_cast<int>(col1 - col0);
  grown.height = static_cast<int>(row1 - row0);
  grown.logodds.assign(static_cast<std::size_t>(grown.width) * grown.height, 0);
  grown.count.assign(grown.logodds.size(), 0);
  if (!rebuild) {
    for (int r = 0; r < m.height; ++r) {
      const std::size_t from = static_cast<std::size_t>(r) * m.width;
      const std::size_t to = static_cast<std::size_t>(m.row0 - grown.row0 + r) * grown.width + (m.col0 - grown.col0);
      std::copy_n(m.logodds.begin() + from, m.width, grown.logodds.begin() + to);
      std::copy_n(m.count.begin() + from, m.width, grown.count.begin() + to);
    }
    m = std::move(grown);
    return;
  }
  m = std::move(grown);
  for (const auto& [id, e] : submaps_) {
    if (e.drawn) Apply(*e.drawn, +1);
  }
}

void GlobalMap::Apply(const Contribution& c, int sign) {
  if (c.width <= 0 || c.height <= 0) return;
  Sums& m = sums_;
  if (sign > 0) MakeRoom(c);
  for (int r = 0; r < c.height; ++r) {
    const std::size_t to = static_cast<std::size_t>(c.row0 - m.row0 + r) * m.width + (c.col0 - m.col0);
    const std::int16_t* from = c.cells.data() + static_cast<std::size_t>(r) * c.width;
    for (int k = 0; k < c.width; ++k) {
      if (from[k] == kUnknown) continue;
      m.logodds[to + k] += sign * from[k];
      m.count[to + k] = static_cast<std::uint16_t>(m.count[to + k] + sign);
    }
  }
}

void GlobalMap::Redraw() {
  // Everything out of date is taken out first, then drawn at its new place: the sums never need to hold
  // old and new places at once (a whole map moved far would not fit).
  const auto wanted = [](const Entry& e) { return e.pose && e.submap.grid.width > 0 && e.submap.grid.height > 0; };
  for (auto& [id, e] : submaps_) {
    if (e.drawn && (e.stale || !wanted(e))) {
      Apply(*e.drawn, -1);
      e.drawn.reset();
    }
  }
  for (auto& [id, e] : submaps_) {
    if (wanted(e) && !e.drawn) {
      Contribution c = Draw(e);
      Apply(c, +1);  // before it counts as drawn: a rebuild of the sums applies the drawn ones
      e.drawn = std::move(c);
    }
    e.stale = false;
  }
}

double GlobalMap::SpannedCells(const std::map<std::uint64_t, Entry>& submaps) const {
  return Cells(PlacedBounds(submaps, [](const Entry& e) { return e.pose ? &*e.pose : nullptr; }),
               options_.resolution_m);
}

void GlobalMap::CheckSpan(double cells, const std::string& what) {
  if (cells <= static_cast<double>(kMaxRenderCells)) return;
  if (!std::isfinite(cells)) {
    throw std::invalid_argument(what + " would place a submap beyond 10,000 km of the map's origin, or nowhere (NaN)");
  }
  char text[64];
  std::snprintf(text, sizeof text, "%.3g", cells);
  throw std::invalid_argument(what + " would make the placed submaps span " + text + " cells, more than " +
                              std::to_string(kMaxRenderCells) + " (0.25 km^2 at 5 cm)");
}

std::optional<GridData> GlobalMap::Render(bool force) {
  if (!dirty_ && !force) return std::nullopt;
  dirty_ = false;
  Redraw();
  const double res = options_.resolution_m;
  const Box all = PlacedBounds(submaps_, [](const Entry& e) { return e.pose ? &*e.pose : nullptr; });
  GridData out;
  out.resolution_m = res;
  if (all.x0 > all.x1) {
    last_ = out;
    return out;
  }
  const std::int64_t col0 = static_cast<std::int64_t>(std::floor(all.x0 / res));
  const std::int64_t row0 = static_cast<std::int64_t>(std::floor(all.y0 / res));
  out.origin_x = static_cast<double>(col0) * res;
  out.origin_y = static_cast<double>(row0) * res;
  out.width = static_cast<int>(std::ceil((all.x1 - out.origin_x) / res));
  out.height = static_cast<int>(std::ceil((all.y1 - out.origin_y) / res));
  out.data.assign(static_cast<std::size_t>(out.width) * out.height, -1);
  const double lim = options_.max_log_odds;
  const Sums& m = sums_;
  for (int row = 0; row < out.height; ++row) {
    const std::int64_t r = row0 + row - m.row0;
    if (r < 0 || r >= m.height) continue;
    for (int col = 0; col < out.width; ++col) {
      const std::int64_t c = col0 + col - m.col0;
      if (c < 0 || c >= m.width) continue;
      const std::size_t k = static_cast<std::size_t>(r) * m.width + static_cast<std::size_t>(c);
      if (m.count[k] == 0) continue;
      const double l = std::clamp(m.logodds[k] / kFixedPoint, -lim, lim);
      out.data[static_cast<std::size_t>(row) * out.width + col] =
          static_cast<std::int8_t>(std::lround(100.0 / (1.0 + std::exp(-l))));
    }
  }
  last_ = out;
  return out;
}

void ExportMapServer(const GridData& grid, const std::string& stem, const MapperOptions& options) {
  // Each file written beside its final name and renamed over it: a reader (or a process that dies
  // mid-export) never leaves half a map.
  const std::string pgm = stem + ".pgm", yaml = stem + ".yaml";
  const std::string pgm_tmp = pgm + ".tmp", yaml_tmp = yaml + ".tmp";
  std::ofstream img(pgm_tmp, std::ios::binary);
  if (!img) throw common::InputError(pgm, "", "cannot write file");
  img << "P5\n# ralc mapper\n" << grid.width << ' ' << grid.height << "\n255\n";
  // PGM rows run from the top: the highest y first.
  for (int row = grid.height - 1; row >= 0; --row) {
    for (int col = 0; col < grid.width; ++col) {
      const int v = grid.at(col, row);
      unsigned char px = 205;
      if (v >= 0) {
        const double p = v / 100.0;
        px = p > options.occupied_threshold ? 0 : (p < options.free_threshold ? 254 : 205);
      }
      img.put(static_cast<char>(px));
    }
  }
  img.close();
  if (!img) throw common::InputError(pgm, "", "write failed");
  std::ofstream y(yaml_tmp);
  if (!y) throw common::InputError(yaml, "", "cannot write file");
  const auto slash = pgm.find_last_of('/');
  y << "image: " << (slash == std::string::npos ? pgm : pgm.substr(slash + 1)) << "\n"
    << "mode: trinary\n"
    << "resolution: " << grid.resolution_m << "\n"
    << "origin: [" << grid.origin_x << ", " << grid.origin_y << ", 0.0]\n"
    << "negate: 0\n"
    << "occupied_thresh: " << options.occupied_threshold << "\n"
    << "free_thresh: " << options.free_threshold << "\n";
  y.close();
  if (!y) throw common::InputError(yaml, "", "write failed");
  if (std::rename(pgm_tmp.c_str(), pgm.c_str()) != 0) throw common::InputError(pgm, "", "cannot rename into place");
  if (std::rename(yaml_tmp.c_str(), yaml.c_str()) != 0) throw common::InputError(yaml, "", "cannot rename into place");
}

}  // namespace ralc::mapper
