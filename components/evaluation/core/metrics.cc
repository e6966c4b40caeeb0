#include "components/evaluation/core/metrics.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "components/vio/core/rigid_alignment.h"

namespace ralc::evaluation {

namespace {

CellClass ClassOf(int v, const ClassOptions& o) {
  if (v < 0) return CellClass::kUnknown;
  const double p = v / 100.0;
  if (p > o.occupied_threshold) return CellClass::kOccupied;
  if (p < o.free_threshold) return CellClass::kFree;
  return CellClass::kUnknown;
}

}  // namespace

std::vector<CellClass> Classify(const Grid& g, const ClassOptions& o) {
  std::vector<CellClass> out(g.data.size());
  for (std::size_t k = 0; k < g.data.size(); ++k) out[k] = ClassOf(g.data[k], o);
  return out;
}

std::vector<CellClass> ResampleInto(const Grid& test, const Pose2& T_test_ref, const Grid& ref, const ClassOptions& o) {
  std::vector<CellClass> out(static_cast<std::size_t>(ref.width) * ref.height, CellClass::kUnknown);
  const double c = std::cos(T_test_ref.theta), s = std::sin(T_test_ref.theta);
  for (int row = 0; row < ref.height; ++row) {
    for (int col = 0; col < ref.width; ++col) {
      const double x = ref.origin_x + (col + 0.5) * ref.resolution_m, y = ref.origin_y + (row + 0.5) * ref.resolution_m;
      const double tx = T_test_ref.x + c * x - s * y, ty = T_test_ref.y + s * x + c * y;
      const int tc = static_cast<int>(std::floor((tx - test.origin_x) / test.resolution_m));
      const int tr = static_cast<int>(std::floor((ty - test.origin_y) / test.resolution_m));
      if (tc < 0 || tr < 0 || tc >= test.width || tr >= test.height) continue;
      out[static_cast<std::size_t>(row) * ref.width + col] = ClassOf(test.at(tc, tr), o);
    }
  }
  return out;
}

Pose2 RegisterMaps(const Grid& test, const Grid& ref, const Pose2& T_test_ref, const RegistrationOptions& r,
                   const ClassOptions& o) {
  // The reference's occupied cell centres, once.
  std::vector<std::pair<double, double>> occupied;
  for (int row = 0; row < ref.height; ++row) {
    for (int col = 0; col < ref.width; ++col) {
      if (ClassOf(ref.at(col, row), o) == CellClass::kOccupied) {
        occupied.emplace_back(ref.origin_x + (col + 0.5) * ref.resolution_m,
                              ref.origin_y + (row + 0.5) * ref.resolution_m);
      }
    }
  }
  auto agreement = [&](const Pose2& T) {
    const double c = std::cos(T.theta), s = std::sin(T.theta);
    std::size_t hits = 0;
    for (const auto& [x, y] : occupied) {
      const int tc = static_cast<int>(std::floor((T.x + c * x - s * y - test.origin_x) / test.resolution_m));
      const int tr = static_cast<int>(std::floor((T.y + s * x + c * y - test.origin_y) / test.resolution_m));
      if (tc < 0 || tr < 0 || tc >= test.width || tr >= test.height) continue;
      hits += ClassOf(test.at(tc, tr), o) == CellClass::kOccupied ? 1 : 0;
    }
    return hits;
  };
  Pose2 best = T_test_ref;
  std::size_t best_hits = agreement(T_test_ref);
  const int ns = static_cast<int>(std::floor(r.max_shift_cells / r.shift_step_cells + 1e-9));
  const int nr =
      r.rotation_step_rad > 0 ? static_cast<int>(std::floor(r.max_rotation_rad / r.rotation_step_rad + 1e-9)) : 0;
  const double step_m = r.shift_step_cells * test.resolution_m;
  for (int k = -nr; k <= nr; ++k) {
    for (int i = -ns; i <= ns; ++i) {
      for (int j = -ns; j <= ns; ++j) {
        // A perturbation in the test map's frame, applied on the left.
        const Pose2 T = Pose2{i * step_m, j * step_m, k * r.rotation_step_rad} * T_test_ref;
        const std::size_t hits = agreement(T);
        if (hits > best_hits) best_hits = hits, best = T;
      }
    }
  }
  return best;
}

MapScores CompareMaps(const std::vector<CellClass>& test, const std::vector<CellClass>& ref, int width, int height,
                      double resolution_m) {
  MapScores s;
  const std::size_t n = ref.size();
  const double none = std::hypot(width, height);  // no cell of the class at all: the map's diagonal
  double iou[2] = {0, 0}, dte[2] = {0, 0};
  const CellClass classes[2] = {CellClass::kOccupied, CellClass::kFree};
  for (int k = 0; k < 2; ++k) {
    const CellClass c = classes[k];
    std::size_t inter = 0, uni = 0;
    std::vector<bool> mt(n), mr(n);
    for (std::size_t i = 0; i < n; ++i) {
      mt[i] = test[i] == c;
      mr[i] = ref[i] == c;
      if (ref[i] == CellClass::kUnknown) continue;  // D: cells the reference knows
      inter += (mt[i] && mr[i]) ? 1 : 0;
      uni += (mt[i] || mr[i]) ? 1 : 0;
    }
    iou[k] = uni ? static_cast<double>(inter) / uni : 1.0;
    const auto tt = DistanceTransform(mt, width, height, none);
    const auto tr = DistanceTransform(mr, width, height, none);
    double sum = 0;
    std::size_t known = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (ref[i] == CellClass::kUnknown) continue;
      sum += std::abs(tt[i] - tr[i]);
      ++known;
    }
    dte[k] = known ? resolution_m * sum / known : 0.0;
    s.known_reference_cells = known;
  }
  s.iou_occupied = iou[0];
  s.iou_free = iou[1];
  s.miou = 0.5 * (iou[0] + iou[1]);
  s.dte_occupied_m = dte[0];
  s.dte_free_m = dte[1];
  s.mdte_m = 0.5 * (dte[0] + dte[1]);
  return s;
}

double Coverage(const std::vector<CellClass>& test, const std::vector<CellClass>& ref, const Grid& g, double start_x,
                double start_y, double robot_radius_m) {
  const int w = g.width, h = g.height;
  // Clearance: distance from every cell to the nearest non-free reference cell.
  std::vector<bool> blocked(ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) blocked[i] = ref[i] != CellClass::kFree;
  const auto clearance = DistanceTransform(blocked, w, h, 1e9);
  auto fits = [&](int i) { return clearance[i] * g.resolution_m >= robot_radius_m; };
  const int sc = static_cast<int>(std::floor((start_x - g.origin_x) / g.resolution_m));
  const int sr = static_cast<int>(std::floor((start_y - g.origin_y) / g.resolution_m));
  if (sc < 0 || sr < 0 || sc >= w || sr >= h || !fits(sr * w + sc)) return 0.0;
  // Centres the disc can reach, then every free cell those discs cover.
  std::vector<bool> seen(ref.size(), false), covered(ref.size(), false);
  std::deque<int> q{sr * w + sc};
  seen[sr * w + sc] = true;
  const int rad = static_cast<int>(std::ceil(robot_radius_m / g.resolution_m));
  while (!q.empty()) {
    const int u = q.front();
    q.pop_front();
    const int uc = u % w, ur = u / w;
    for (int dr = -rad; dr <= rad; ++dr) {
      for (int dc = -rad; dc <= rad; ++dc) {
        const int c = uc + dc, r = ur + dr;
        if (c < 0 || r < 0 || c >= w || r >= h || dc * dc + dr * dr > rad * rad) continue;
        covered[r * w + c] = ref[r * w + c] == CellClass::kFree;
      }
    }
    for (const auto& [dc, dr] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
      const int c = uc + dc, r = ur + dr;
      if (c < 0 || r < 0 || c >= w || r >= h) continue;
      const int v = r * w + c;
      if (!seen[v] && fits(v)) {
        seen[v] = true;
        q.push_back(v);
      }
    }
  }
  // Free cells reachable by the footprint: those the discs cover, and the free space around them up to
  // the walls (a sensor sees past the footprint): the free component containing the reachable discs.
  std::deque<int> fq;
  for (std::size_t i = 0; i < covered.size(); ++i) {
    if (covered[i]) fq.push_back(static_cast<int>(i));
  }
  std::vector<bool> reach = covered;
  while (!fq.empty()) {
    const int u = fq.front();
    fq.pop_front();
    const int uc = u % w, ur = u / w;
    for (const auto& [dc, dr] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
      const int c = uc + dc, r = ur + dr;
      if (c < 0 || r < 0 || c >= w || r >= h) continue;
      const int v = r * w + c;
      if (!reach[v] && ref[v] == CellClass::kFree) {
        reach[v] = true;
        fq.push_back(v);
      }
    }
  }
  std::size_t total = 0, known = 0;
  for (std::size_t i = 0; i < reach.size(); ++i) {
    if (!reach[i]) continue;
    ++total;
    known += test[i] != CellClass::kUnknown ? 1 : 0;
  }
  return total ? static_cast<double>(known) / total : 0.0;
}

TrajectoryScores CompareTrajectories(const std::vector<Pose2>& estimate, const std::vector<Pose2>& truth,
                                     double segment_m) {
  TrajectoryScores s;
  const std::size_t n = std::min(estimate.size(), truth.size());
  s.poses = n;
  if (n == 0) return s;
  // Best rigid alignment of the estimate onto the truth (positions, equal weights).
  std::vector<vio::PointPair> pairs;
  std::vector<int> all;
  for (std::size_t i = 0; i < n; ++i) {
    pairs.push_back({{truth[i].x, truth[i].y}, {estimate[i].x, estimate[i].y}, 1.0});
    all.push_back(static_cast<int>(i));
  }
  const Pose2 T = n >= 2 ? vio::FitRigid(pairs, all) : truth[0] * estimate[0].Inverse();
  double sq = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Pose2 e = T * estimate[i];
    sq += (e.x - truth[i].x) * (e.x - truth[i].x) + (e.y - truth[i].y) * (e.y - truth[i].y);
  }
  s.ate_m = std::sqrt(sq / n);
  // RPE over segment_m of ground-truth travel.
  std::vector<double> dist(n, 0.0);
  for (std::size_t i = 1; i < n; ++i)
    dist[i] = dist[i - 1] + std::hypot(truth[i].x - truth[i - 1].x, truth[i].y - truth[i - 1].y);
  double st = 0, sr = 0;
  std::size_t m = 0, j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (j < n && dist[j] - dist[i] < segment_m) ++j;
    if (j >= n) break;
    const Pose2 de = Between(estimate[i], estimate[j]), dg = Between(truth[i], truth[j]);
    st += std::hypot(de.x - dg.x, de.y - dg.y);
    sr += std::abs(pose_graph::WrapAngle(de.theta - dg.theta));
    ++m;
  }
  s.rpe_m = m ? st / m : 0.0;
  s.rpe_rad = m ? sr / m : 0.0;
  return s;
}

}  // namespace ralc::evaluation
