#include "components/sensing/core/submap_builder.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ralc::sensing {

using common::config::Range;
using pose_graph::Between;
using pose_graph::WrapAngle;

const common::config::Schema<SensingOptions>& SensingOptions::Schema() {
  static const auto schema =
      common::config::Schema<SensingOptions>()
          .Field("first_submap_id", &SensingOptions::first_submap_id,
                 "the first submap's id (ralc explore --resume continues after the checkpoint's)",
                 Range<std::int64_t>{0, std::int64_t{1} << 53})
          .Field("resolution_m", &SensingOptions::resolution_m, "submap cell size", Range<double>{0.01, 1.0})
          .Field("keyframes_per_submap", &SensingOptions::keyframes_per_submap,
                 "a new submap after this many keyframes", Range<int>{1, 10000})
          .Field("submap_distance_m", &SensingOptions::submap_distance_m,
                 "or when the robot is this far from the submap's origin", Range<double>{0.05, 1000.0})
          .Field("max_range_m", &SensingOptions::max_range_m, "free space of a ray without return ends here",
                 Range<double>{0.1, 100.0})
          .Field("prob_hit", &SensingOptions::prob_hit, "occupancy update of an endpoint", Range<double>{0.5, 1.0})
          .Field("prob_miss", &SensingOptions::prob_miss, "occupancy update along a ray", Range<double>{0.0, 0.5})
          .Field("clamp_min", &SensingOptions::clamp_min, "lowest occupancy kept", Range<double>{0.0, 0.5})
          .Field("clamp_max", &SensingOptions::clamp_max, "highest occupancy kept", Range<double>{0.5, 1.0})
          .Field("depth_mount", &SensingOptions::depth_mount, "depth camera in the base frame: [x, y, yaw]")
          .Field("footprint_radius_m", &SensingOptions::footprint_radius_m,
                 "the cells within this of the base are free at every scan (0: off)", Range<double>{0.0, 2.0})
          .Field("max_odometry_gap_s", &SensingOptions::max_odometry_gap_s,
                 "a scan this far from any odometry sample is dropped", Range<double>{0.001, 10.0})
          .Check([](const SensingOptions& o) -> std::optional<common::config::Violation> {
            if (o.depth_mount.size() != 3) return common::config::Violation{"depth_mount", "expected [x, y, yaw]"};
            return std::nullopt;
          });
  return schema;
}

struct SubmapBuilder::Active {
  std::uint64_t submap_id = 0;
  std::uint64_t keyframe_id = 0;
  Pose2 origin;  // T_odom_keyframe
  std::unique_ptr<octomap::OcTree> tree;
  std::size_t scans = 0;
  TimeNs stamp_ns = 0;
  bool changed = false;
};

SubmapBuilder::SubmapBuilder(const SensingOptions& options)
    : options_(options), next_submap_id_(static_cast<std::uint64_t>(options.first_submap_id)) {}
SubmapBuilder::~SubmapBuilder() = default;

void SubmapBuilder::AddOdometry(TimeNs stamp, const Pose2& T_odom_base) {
  if (!odometry_.empty() && stamp <= odometry_.back().first) return;  // stale or repeated
  odometry_.emplace_back(stamp, T_odom_base);
}

void SubmapBuilder::AddScan(Scan scan) {
  scans_.push_back(std::move(scan));
  // Without odometry for a long time, do not hoard scans.
  while (scans_.size() > 200) {
    scans_.pop_front();
    ++stats_.scans_dropped;
  }
}

std::optional<Pose2> SubmapBuilder::OdometryAt(TimeNs t) const {
  if (odometry_.empty()) return std::nullopt;
  const TimeNs gap = common::SecondsToNs(options_.max_odometry_gap_s);
  auto it = std::lower_bound(odometry_.begin(), odometry_.end(), t,
                             [](const std::pair<TimeNs, Pose2>& a, TimeNs b) { return a.first < b; });
  if (it == odometry_.end()) return std::nullopt;
  if (it->first == t) return it->second;
  if (it == odometry_.begin()) {
    if (it->first - t > gap) return std::nullopt;
    return it->second;
  }
  const auto prev = std::prev(it);
  if (it->first - prev->first > gap) return std::nullopt;
  const double f = static_cast<double>(t - prev->first) / static_cast<double>(it->first - prev->first);
  const Pose2& a = prev->second;
  const Pose2& b = it->second;
  return Pose2{a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), WrapAngle(a.theta + f * WrapAngle(b.theta - a.theta))};
}

void SubmapBuilder::AddKeyframe(std::uint64_t keyframe_id, TimeNs stamp, const Pose2& T_odom_base) {
  (void)stamp;
  if (active_ != nullptr) {
    ++keyframes_in_active_;
    const Pose2 rel = Between(active_->origin, T_odom_base);
    if (keyframes_in_active_ < options_.keyframes_per_submap && std::hypot(rel.x, rel.y) < options_.submap_distance_m) {
      return;
    }
    // Scans up to now belong to the submap that closes.
    Flush();
    out_.push_back(Project(*active_, true));
  }
  active_ = std::make_unique<Active>();
  active_->submap_id = next_submap_id_++;
  active_->keyframe_id = keyframe_id;
  active_->origin = T_odom_base;
  active_->tree = std::make_unique<octomap::OcTree>(options_.resolution_m);
  active_->tree->setProbHit(options_.prob_hit);
  active_->tree->setProbMiss(options_.prob_miss);
  active_->tree->setClampingThresMin(options_.clamp_min);
  active_->tree->setClampingThresMax(options_.clamp_max);
  keyframes_in_active_ = 0;
  ++stats_.submaps;
}

void SubmapBuilder::Insert(const Scan& scan, const Pose2& T_odom_base) {
  const Pose2 mount{options_.depth_mount[0], options_.depth_mount[1], options_.depth_mount[2]};
  const Pose2 sensor = Between(active_->origin, T_odom_base * mount);  // in the submap's frame
  octomap::Pointcloud cloud;
  cloud.reserve(scan.ranges.size());
  const double far = options_.max_range_m + options_.resolution_m;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (std::isnan(r) || r < scan.range_min_m) continue;  // invalid: says nothing
    // No return (or beyond what we trust): free space up to max_range_m, no endpoint.
    const double d = (std::isinf(r) || r > scan.range_max_m || r > options_.max_range_m) ? far : r;
    const double a = sensor.theta + scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    cloud.push_back(static_cast<float>(sensor.x + d * std::cos(a)), static_cast<float>(sensor.y + d * std::sin(a)),
                    0.0f);
  }
  active_->tree->insertPointCloud(cloud,
                                  octomap::point3d(static_cast<float>(sensor.x), static_cast<float>(sensor.y), 0.0f),
                                  options_.max_range_m, /*lazy_eval=*/false, /*discretize=*/true);
  if (options_.footprint_radius_m > 0) {
    // The base's disc in the submap's frame, as free updates of the voxels whose centres lie inside it.
    const Pose2 base = Between(active_->origin, T_odom_base);
    const double res = options_.resolution_m, r = options_.footprint_radius_m;
    const int n = static_cast<int>(std::ceil(r / res));
    const double cx = (std::floor(base.x / res) + 0.5) * res, cy = (std::floor(base.y / res) + 0.5) * res;
    for (int i = -n; i <= n; ++i) {
      for (int j = -n; j <= n; ++j) {
        const double x = cx + i * res, y = cy + j * res;
        if (std::hypot(x - base.x, y - base.y) > r) continue;
        active_->tree->updateNode(octomap::point3d(static_cast<float>(x), static_cast<float>(y), 0.0f), false);
      }
    }
  }
  stats_.rays += cloud.size();
  ++stats_.scans_inserted;
  ++active_->scans;
  active_->stamp_ns = std::max(active_->stamp_ns, scan.stamp_ns);
  active_->changed = true;
}

std::vector<SubmapData> SubmapBuilder::Flush(bool include_active) {
  while (!scans_.empty()) {
    const Scan& s = scans_.front();
    if (odometry_.empty() || s.stamp_ns > odometry_.back().first) break;  // wait for the odometry
    const auto pose = OdometryAt(s.stamp_ns);
    if (!pose || active_ == nullptr) {
      ++stats_.scans_dropped;
    } else {
      Insert(s, *pose);
    }
    scans_.pop_front();
  }
  // Odometry older than what any pending scan needs.
  const TimeNs keep_from =
      (scans_.empty() ? (odometry_.empty() ? 0 : odometry_.back().first) : scans_.front().stamp_ns) -
      common::SecondsToNs(1.0);
  while (odometry_.size() > 2 && odometry_[1].first < keep_from) odometry_.pop_front();
  std::vector<SubmapData> out;
  out.swap(out_);
  if (include_active && active_ != nullptr && active_->changed) {
    out.push_back(Project(*active_, false));
    active_->changed = false;
  }
  return out;
}

SubmapData SubmapBuilder::Project(const Active& a, bool finished) const {
  SubmapData d;
  d.submap_id = a.submap_id;
  d.keyframe_id = a.keyframe_id;
  d.stamp_ns = a.stamp_ns;
  d.scans = a.scans;
  d.finished = finished;
  d.grid = ProjectTree(*a.tree, options_.resolution_m);
  return d;
}

Grid ProjectTree(const octomap::OcTree& tree, double res) {
  Grid g;
  g.resolution_m = res;
  if (tree.size() == 0) return g;
  double minx, miny, minz, maxx, maxy, maxz;
  tree.getMetricMin(minx, miny, minz);
  tree.getMetricMax(maxx, maxy, maxz);
  g.origin_x = std::floor(minx / res + 1e-6) * res;
  g.origin_y = std::floor(miny / res + 1e-6) * res;
  g.width = static_cast<int>(std::ceil((maxx - g.origin_x) / res - 1e-6));
  g.height = static_cast<int>(std::ceil((maxy - g.origin_y) / res - 1e-6));
  g.width = std::max(g.width, 1);
  g.height = std::max(g.height, 1);
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, -1);
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const double size = it.getSize();
    const double z = it.getZ();
    if (!(z - size / 2 <= 1e-9 && 0.0 < z + size / 2)) continue;  // the slab holding z = 0
    const auto p = static_cast<std::int8_t>(std::lround(100.0 * it->getOccupancy()));
    const int n = std::max(1, static_cast<int>(std::lround(size / res)));
    const double x0 = it.getX() - size / 2, y0 = it.getY() - size / 2;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const int col = static_cast<int>(std::floor((x0 + (i + 0.5) * res - g.origin_x) / res));
        const int row = static_cast<int>(std::floor((y0 + (j + 0.5) * res - g.origin_y) / res));
        if (col < 0 || row < 0 || col >= g.width || row >= g.height) continue;
        g.data[static_cast<std::size_t>(row) * g.width + col] = p;
      }
    }
  }
  return g;
}

}  // namespace ralc::sensing
