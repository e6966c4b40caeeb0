#include "components/vio/core/scan_matching.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <limits>

namespace ralc::vio {

std::vector<ScanPoint> ScanPoints(const DepthRow& row, const Pose2& mount, const DepthNoise& noise) {
  std::vector<ScanPoint> out;
  out.reserve(row.ranges.size());
  const double c = std::cos(mount.theta), s = std::sin(mount.theta);
  for (std::size_t i = 0; i < row.ranges.size(); ++i) {
    const double r = row.ranges[i];
    if (!std::isfinite(r) || r < row.range_min_m || (row.range_max_m > 0 && r > row.range_max_m)) continue;
    const double a = row.angle_min_rad + static_cast<double>(i) * row.angle_increment_rad;
    const double xs = r * std::cos(a), ys = r * std::sin(a);
    out.push_back({Eigen::Vector2d(mount.x + c * xs - s * ys, mount.y + s * xs + c * ys), noise.Sigma(r),
                   static_cast<int>(i), a});
  }
  return out;
}

namespace {

struct Line {
  Eigen::Vector2d p, n;  // a point on it and its unit normal
  double sigma;
  bool ok;
};

// The line through each reference point's two neighbours in the row. Two adjacent
// returns give a normal as noisy as the range noise over their spacing, which shows as some information
// along a lone wall (ScanMatching.AgainstALoneWall...: 30x less than across it); a principal-direction
// fit over +-4 neighbours was measured less accurate in rooms (corners inside the window) and not kept.
std::vector<Line> Lines(const std::vector<ScanPoint>& ref, double max_neighbour_m) {
  std::vector<Line> lines(ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    auto near = [&](std::size_t j) {
      return std::abs(ref[j].ray - ref[i].ray) <= 2 && (ref[j].p - ref[i].p).norm() <= max_neighbour_m;
    };
    // Both neighbours: a row's ends and the edges of gaps (occlusions) get no line, their one-sided
    // lines bend round the edge.
    const bool has_prev = i > 0 && near(i - 1), has_next = i + 1 < ref.size() && near(i + 1);
    if (!has_prev || !has_next) {
      lines[i].ok = false;
      continue;
    }
    const Eigen::Vector2d t0 = ref[i + 1].p - ref[i - 1].p;
    if (t0.norm() < 1e-6) {
      lines[i].ok = false;
      continue;
    }
    Eigen::Vector2d t = t0;
    t.normalize();
    lines[i] = Line{ref[i].p, Eigen::Vector2d(-t.y(), t.x()), ref[i].sigma, true};
  }
  return lines;
}

}  // namespace

ScanAlignment AlignScans(const std::vector<ScanPoint>& reference, const std::vector<ScanPoint>& current,
                         const Pose2& predicted, const ScanMatchOptions& o) {
  ScanAlignment out;
  out.T = predicted;
  if (static_cast<int>(reference.size()) < o.min_pairs || static_cast<int>(current.size()) < o.min_pairs) {
    out.failure = ScanFailure::kFewReturns;
    out.why = "too few returns";
    return out;
  }
  const std::vector<Line> lines = Lines(reference, o.max_neighbour_m);
  double fov_lo = 1e9, fov_hi = -1e9;
  for (const ScanPoint& r : reference) {
    fov_lo = std::min(fov_lo, r.bearing);
    fov_hi = std::max(fov_hi, r.bearing);
  }
  fov_lo += o.fov_margin_rad;
  fov_hi -= o.fov_margin_rad;
  const double mc = std::cos(o.mount.theta), ms = std::sin(o.mount.theta);
  Eigen::Vector3d x(predicted.x, predicted.y, predicted.theta);
  double gate = o.gate_m, rms = 0;
  int pairs = 0;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  for (int it = 0; it < o.iterations; ++it) {
    const double c = std::cos(x.z()), s = std::sin(x.z());
    A.setZero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    double sum2 = 0;
    pairs = 0;
    for (const ScanPoint& cp : current) {
      const Eigen::Vector2d q(c * cp.p.x() - s * cp.p.y() + x.x(), s * cp.p.x() + c * cp.p.y() + x.y());
      const double dx = q.x() - o.mount.x, dy = q.y() - o.mount.y;
      const double bearing = std::atan2(-ms * dx + mc * dy, mc * dx + ms * dy);
      if (bearing < fov_lo || bearing > fov_hi) continue;
      // The nearest reference point with a line (brute force: a row has ~100 returns).
      double best = gate * gate;
      int k = -1;
      for (std::size_t j = 0; j < reference.size(); ++j) {
        if (!lines[j].ok) continue;
        const double d2 = (reference[j].p - q).squaredNorm();
        if (d2 < best) {
          best = d2;
          k = static_cast<int>(j);
        }
      }
      if (k < 0) continue;
      const Line& l = lines[static_cast<std::size_t>(k)];
      const double e = l.n.dot(q - l.p);
      const double sigma = std::sqrt(l.sigma * l.sigma + cp.sigma * cp.sigma + o.line_sigma_m * o.line_sigma_m);
      double w = 1.0 / (sigma * sigma);
      if (std::abs(e) > o.huber_sigmas * sigma) w *= o.huber_sigmas * sigma / std::abs(e);
      const Eigen::Vector2d dq_dtheta(-s * cp.p.x() - c * cp.p.y(), c * cp.p.x() - s * cp.p.y());
      const Eigen::Vector3d J(l.n.x(), l.n.y(), l.n.dot(dq_dtheta));
      A += w * J * J.transpose();
      b += w * J * e;
      sum2 += e * e;
      ++pairs;
    }
    if (pairs < o.min_pairs) {
      out.failure = ScanFailure::kFewPairs;
      out.pairs = pairs;
      out.why = "too few pairs (" + std::to_string(pairs) + ")";
      return out;
    }
    rms = std::sqrt(sum2 / pairs);
    // Regularized: a direction no line constrains (along a lone wall) stays where the prediction put it.
    const Eigen::Matrix3d Areg = A + 1e-6 * A.trace() * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d dx = -Areg.ldlt().solve(b);
    x += dx;
    x.z() = pose_graph::WrapAngle(x.z());
    gate = std::min(o.gate_m, std::max(0.05, 3.0 * rms));
    if (dx.head<2>().norm() < 1e-5 && std::abs(dx.z()) < 1e-5) break;
  }
  out.pairs = pairs;
  out.rms_m = rms;
  out.T = Pose2{x.x(), x.y(), x.z()};
  if (rms > o.max_rms_m) {
    out.failure = ScanFailure::kPoorFit;
    out.why = "rms " + std::to_string(rms) + " m";
    return out;
  }
  // The covariance: the inverse of the information, with the unconstrained directions given a large
  // (not infinite) variance.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
  Eigen::Vector3d inv = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) inv(i) = 1.0 / std::max(eig.eigenvalues()(i), 1e-2);
  out.covariance = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
  out.ok = true;
  return out;
}

namespace {

// The returns of `row` (sensor at `from_sensor` in some frame) against the ray fan of `other` (sensor at
// `to_sensor` in the same frame).
void CountAgainst(const DepthRow& row, const Pose2& from_sensor, const DepthRow& other, const Pose2& to_sensor,
                  const DepthNoise& noise, const FreeSpaceOptions& o, FreeSpaceCheck* out) {
  const int n = static_cast<int>(other.ranges.size());
  if (n == 0 || !(other.angle_increment_rad > 0)) return;
  const Pose2 T = to_sensor.Inverse() * from_sensor;  // row's sensor in other's sensor frame
  const double c = std::cos(T.theta), s = std::sin(T.theta);
  const auto seen_up_to = [&](int i) {  // how far ray i of `other` saw empty space (-1: no valid reading)
    const double r = other.ranges[static_cast<std::size_t>(i)];
    if (std::isnan(r)) return -1.0;
    if (std::isinf(r) || (other.range_max_m > 0 && r > other.range_max_m)) return other.range_max_m;
    return r < other.range_min_m ? -1.0 : r;
  };
  for (std::size_t k = 0; k < row.ranges.size(); ++k) {
    const double r = row.ranges[k];
    if (!std::isfinite(r) || r < row.range_min_m || (row.range_max_m > 0 && r > row.range_max_m)) continue;
    const double a = row.angle_min_rad + static_cast<double>(k) * row.angle_increment_rad;
    const double xs = r * std::cos(a), ys = r * std::sin(a);
    const double x = T.x + c * xs - s * ys, y = T.y + s * xs + c * ys;
    const double d = std::hypot(x, y);
    if (d < other.range_min_m || d > other.range_max_m) continue;
    const double b = std::atan2(y, x);
    const double f = (b - other.angle_min_rad) / other.angle_increment_rad;
    const int i = static_cast<int>(std::lround(f));
    if (i < 0 || i >= n) continue;
    // The window's nearest: a return beside a depth edge, where a neighbouring ray sees past the edge,
    // is not a contradiction; every ray round its bearing must have seen past it.
    double nearest = std::numeric_limits<double>::infinity();
    for (int j = std::max(0, i - o.window); j <= std::min(n - 1, i + o.window); ++j) {
      const double seen = seen_up_to(j);
      if (seen >= 0) nearest = std::min(nearest, seen);
    }
    if (!std::isfinite(nearest)) continue;
    ++out->in_view;
    if (d < nearest - o.margin_m - 3.0 * (noise.Sigma(r) + noise.Sigma(nearest))) ++out->violations;
  }
}

}  // namespace

FreeSpaceCheck CheckFreeSpace(const DepthRow& reference, const DepthRow& current, const Pose2& T,
                              const DepthNoise& noise, const FreeSpaceOptions& o) {
  FreeSpaceCheck out;
  const Pose2 ref_sensor = o.mount, cur_sensor = T * o.mount;
  CountAgainst(current, cur_sensor, reference, ref_sensor, noise, o, &out);
  CountAgainst(reference, ref_sensor, current, cur_sensor, noise, o, &out);
  return out;
}

}  // namespace ralc::vio
