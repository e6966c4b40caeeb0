#include "components/mapper/core/global_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>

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

GlobalMap::GlobalMap(const MapperOptions& options) : options_(options) { last_.resolution_m = options.resolution_m; }

void GlobalMap::AddSubmap(SubmapIn s) {
  const std::uint64_t id = s.submap_id;
  auto& e = submaps_[id];
  e.submap = std::move(s);
  const auto k = keyframes_.find(e.submap.keyframe_id);
  if (k != keyframes_.end()) e.pose = k->second;
  dirty_ = true;
}

bool GlobalMap::SetKeyframePoses(const std::map<std::uint64_t, Pose2>& poses, bool complete,
                                 const std::set<std::uint64_t>& anchors) {
  bool moved = false;
  std::map<std::uint64_t, Pose2> placed = poses;
  if (complete && !poses.empty()) {
    // Newly missing keyframes attach to the nearest present one (by their last poses).
    for (const auto& [id, last] : keyframes_) {
      if (poses.count(id) != 0 || attached_.count(id) != 0) continue;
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
      attached_[id] = Attachment{best, (known != keyframes_.end() ? known->second : poses.at(best)).Inverse() * last};
    }
    // Attached keyframes follow their attachment (which may itself be attached).
    std::function<std::optional<Pose2>(std::uint64_t, int)> resolve = [&](std::uint64_t id,
                                                                          int depth) -> std::optional<Pose2> {
      if (const auto it = placed.find(id); it != placed.end()) return it->second;
      const auto a = attached_.find(id);
      if (a == attached_.end() || depth > 64) return std::nullopt;
      const auto to = resolve(a->second.to, depth + 1);
      if (!to) return std::nullopt;
      return placed[id] = *to * a->second.relative;
    };
    for (const auto& [id, a] : attached_) resolve(id, 0);
  }
  for (const auto& [id, p] : placed) keyframes_[id] = p;
  for (auto& [id, e] : submaps_) {
    const auto k = placed.find(e.submap.keyframe_id);
    if (k == placed.end()) continue;  // not yet known (or missing from a partial update): keeps its last pose
    const Pose2& p = k->second;
    if (!e.pose || std::hypot(p.x - e.pose->x, p.y - e.pose->y) > options_.move_epsilon_m ||
        std::abs(pose_graph::WrapAngle(p.theta - e.pose->theta)) > 0.002) {
      e.pose = p;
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

std::optional<GridData> GlobalMap::Render(bool force) {
  if (!dirty_ && !force) return std::nullopt;
  dirty_ = false;
  const double res = options_.resolution_m;
  // Bounds of every placed submap's footprint.
  double minx = 1e300, miny = 1e300, maxx = -1e300, maxy = -1e300;
  for (const auto& [id, e] : submaps_) {
    if (!e.pose || e.submap.grid.width == 0) continue;
    const GridData& g = e.submap.grid;
    const double c = std::cos(e.pose->theta), s = std::sin(e.pose->theta);
    for (const double lx : {g.origin_x, g.origin_x + g.width * g.resolution_m}) {
      for (const double ly : {g.origin_y, g.origin_y + g.height * g.resolution_m}) {
        const double x = e.pose->x + c * lx - s * ly, y = e.pose->y + s * lx + c * ly;
        minx = std::min(minx, x), miny = std::min(miny, y), maxx = std::max(maxx, x), maxy = std::max(maxy, y);
      }
    }
  }
  GridData out;
  out.resolution_m = res;
  if (minx > maxx) {
    last_ = out;
    return out;
  }
  out.origin_x = std::floor(minx / res) * res;
  out.origin_y = std::floor(miny / res) * res;
  out.width = static_cast<int>(std::ceil((maxx - out.origin_x) / res));
  out.height = static_cast<int>(std::ceil((maxy - out.origin_y) / res));
  std::vector<float> logodds(static_cast<std::size_t>(out.width) * out.height, 0.0f);
  std::vector<bool> known(logodds.size(), false);
  for (const auto& [id, e] : submaps_) {
    if (!e.pose || e.submap.grid.width == 0) continue;
    const GridData& g = e.submap.grid;
    const double c = std::cos(e.pose->theta), s = std::sin(e.pose->theta);
    // The submap's footprint in global cells.
    double fx0 = 1e300, fy0 = 1e300, fx1 = -1e300, fy1 = -1e300;
    for (const double lx : {g.origin_x, g.origin_x + g.width * g.resolution_m}) {
      for (const double ly : {g.origin_y, g.origin_y + g.height * g.resolution_m}) {
        const double x = e.pose->x + c * lx - s * ly, y = e.pose->y + s * lx + c * ly;
        fx0 = std::min(fx0, x), fy0 = std::min(fy0, y), fx1 = std::max(fx1, x), fy1 = std::max(fy1, y);
      }
    }
    const int c0 = std::max(0, static_cast<int>(std::floor((fx0 - out.origin_x) / res)));
    const int r0 = std::max(0, static_cast<int>(std::floor((fy0 - out.origin_y) / res)));
    const int c1 = std::min(out.width - 1, static_cast<int>(std::floor((fx1 - out.origin_x) / res)));
    const int r1 = std::min(out.height - 1, static_cast<int>(std::floor((fy1 - out.origin_y) / res)));
    for (int row = r0; row <= r1; ++row) {
      for (int col = c0; col <= c1; ++col) {
        // Global cell centre into the submap's frame (inverse of T_map_keyframe).
        const double x = out.origin_x + (col + 0.5) * res - e.pose->x;
        const double y = out.origin_y + (row + 0.5) * res - e.pose->y;
        const double lx = c * x + s * y, ly = -s * x + c * y;
        // Bilinear interpolation of the submap's log-odds between the four nearest cell centres (over
        // the known ones): nearest-cell sampling would alias one-cell walls differently for every pose.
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
            const double p = std::clamp(v / 100.0, 0.01, 0.99);
            sum += wgt * std::log(p / (1.0 - p));
            weight += wgt;
          }
        }
        if (weight < 0.25) continue;
        const std::size_t k = static_cast<std::size_t>(row) * out.width + col;
        logodds[k] += static_cast<float>(sum / weight);
        known[k] = true;
      }
    }
  }
  out.data.assign(logodds.size(), -1);
  const double lim = options_.max_log_odds;
  for (std::size_t k = 0; k < logodds.size(); ++k) {
    if (!known[k]) continue;
    const double l = std::clamp(static_cast<double>(logodds[k]), -lim, lim);
    out.data[k] = static_cast<std::int8_t>(std::lround(100.0 / (1.0 + std::exp(-l))));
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
