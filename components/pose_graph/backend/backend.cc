#include "components/pose_graph/backend/backend.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

#include "components/vio/core/rigid_alignment.h"

namespace ralc::pose_graph {

using common::config::Range;

const common::config::Schema<ScanRefinementOptions>& ScanRefinementOptions::Schema() {
  using O = ScanRefinementOptions;
  static const auto schema =
      common::config::Schema<O>()
          .Field("enabled", &O::enabled, "refine verified closures by aligning the keyframes' depth rows")
          .Field("depth_mount", &O::depth_mount, "depth camera in the base frame: [x, y, yaw]")
          .Field("depth_sigma_base_m", &O::depth_sigma_base_m, "depth range sigma at 0 m", Range<double>{1e-5, 1.0})
          .Field("depth_sigma_quad_per_m", &O::depth_sigma_quad_per_m, "depth range sigma per m^2",
                 Range<double>{0.0, 1.0})
          .Field("min_pairs", &O::min_pairs, "point-to-line pairs a refinement needs", Range<int>{3, 100000})
          .Field("max_rms_m", &O::max_rms_m, "largest point-to-line RMS of a refinement", Range<double>{1e-4, 1.0})
          .Field("gate_m", &O::gate_m, "first association gate around the feature alignment's pose",
                 Range<double>{0.01, 2.0})
          .Field("covariance_scale", &O::covariance_scale, "on the ICP covariance (correlated point errors)",
                 Range<double>{1e-3, 1e6})
          .Field("consistency_chi2", &O::consistency_chi2,
                 "rows' alignment against the features' (chi2, 3 dof); beyond it the features alone count",
                 Range<double>{0.1, 1e9})
          .Check([](const O& o) -> std::optional<common::config::Violation> {
            if (o.depth_mount.size() != 3) return common::config::Violation{"depth_mount", "expected [x, y, yaw]"};
            return std::nullopt;
          });
  return schema;
}

const common::config::Schema<LoopClosureOptions>& LoopClosureOptions::Schema() {
  using O = LoopClosureOptions;
  static const auto schema =
      common::config::Schema<O>()
          .Field("min_separation", &O::min_separation, "keyframes between a candidate and the new one",
                 Range<int>{1, 1000000})
          .Field("view_overlap_m", &O::view_overlap_m, "keyframes this close may have seen the same landmarks",
                 Range<double>{0.1, 100.0})
          .Field("gate_sigmas", &O::gate_sigmas, "uncertainty gate in standard deviations", Range<double>{0.0, 100.0})
          .Field("max_candidates", &O::max_candidates, "candidates tried per keyframe", Range<int>{1, 1000})
          .Field("unmodelled_sigma_m", &O::unmodelled_sigma_m,
                 "added to every candidate's predicted translation sigma (slips, bumps)", Range<double>{0.0, 100.0})
          .Field("unmodelled_sigma_rad", &O::unmodelled_sigma_rad,
                 "added to every candidate's predicted rotation sigma (slips, bumps)", Range<double>{0.0, 10.0})
          .Field("max_accepted", &O::max_accepted, "verified closures added per keyframe, the most precise first",
                 Range<int>{1, 1000})
          .Field("marginalized_candidates", &O::marginalized_candidates,
                 "match marginalized keyframes too; a closure to one ties its anchor")
          .Field("attachment_sigma_m", &O::attachment_sigma_m,
                 "translation error of a marginalized keyframe's frozen pose relative to its anchor",
                 Range<double>{1e-4, 10.0})
          .Field("attachment_sigma_rad", &O::attachment_sigma_rad,
                 "rotation error of a marginalized keyframe's frozen pose relative to its anchor",
                 Range<double>{1e-5, 1.0})
          .Field("heading_weight_m_per_rad", &O::heading_weight_m_per_rad,
                 "candidates ranked by distance plus this times the heading difference", Range<double>{0, 100})
          .Field("match_gate_m", &O::match_gate_m, "descriptor association gate around the prediction",
                 Range<double>{0.01, 10.0})
          .Field("ransac_iterations", &O::ransac_iterations, "RANSAC hypotheses", Range<int>{1, 1000000})
          .Field("inlier_sigmas", &O::inlier_sigmas, "inlier threshold in sigmas", Range<double>{0.5, 20.0})
          .Field("min_inliers", &O::min_inliers, "inliers a closure needs", Range<int>{3, 10000})
          .Field("max_rms_sigmas", &O::max_rms_sigmas, "largest inlier RMS of a closure, in sigmas",
                 Range<double>{0.1, 100.0})
          .Field("max_sigma_m", &O::max_sigma_m, "largest translation sigma of a closure", Range<double>{1e-4, 100.0})
          .Field("max_sigma_rad", &O::max_sigma_rad, "largest rotation sigma of a closure", Range<double>{1e-5, 10.0})
          .Field("max_sigma_unconfirmed_m", &O::max_sigma_unconfirmed_m,
                 "largest translation sigma of a closure its depth rows do not confirm (scan refinement on)",
                 Range<double>{1e-4, 100.0})
          .Field("consistency_chi2", &O::consistency_chi2, "closure against the prediction (chi2, 3 dof)",
                 Range<double>{0.1, 1e9})
          .Field("information_scale", &O::information_scale, "on the alignment's information", Range<double>{1e-6, 1e6})
          .Field("cauchy_width", &O::cauchy_width, "robust kernel width (whitened units)", Range<double>{0.01, 100.0})
          .Field("camera_mount", &O::camera_mount, "feature camera in the base frame: [x, y, yaw]")
          .Field("range_sigma_base_m", &O::range_sigma_base_m, "feature range sigma at 0 m", Range<double>{1e-4, 1.0})
          .Field("range_sigma_prop", &O::range_sigma_prop, "feature range sigma per metre", Range<double>{0.0, 1.0})
          .Field("range_sigma_quad_per_m", &O::range_sigma_quad_per_m, "feature range sigma per m^2",
                 Range<double>{0.0, 1.0})
          .Field("bearing_sigma_rad", &O::bearing_sigma_rad, "feature bearing sigma", Range<double>{0.0, 0.5})
          .Nested("scan_refinement", &O::scan_refinement, ScanRefinementOptions::Schema(),
                  "closures refined by the keyframes' depth rows")
          .Check([](const O& o) -> std::optional<common::config::Violation> {
            if (o.camera_mount.size() != 3) return common::config::Violation{"camera_mount", "expected [x, y, yaw]"};
            return std::nullopt;
          });
  return schema;
}

const common::config::Schema<BackendOptions>& BackendOptions::Schema() {
  static const auto schema =
      common::config::Schema<BackendOptions>()
          .Nested("loop_closure", &BackendOptions::loop_closure, LoopClosureOptions::Schema(), "loop closures")
          .Nested("optimizer", &BackendOptions::optimizer, OptimizerOptions::Schema(), "the optimizer")
          .Field("optimize_every", &BackendOptions::optimize_every,
                 "keyframes without closure between scheduled optimizations (0: never)", Range<int>{0, 1000000})
          .Field("dock_views_radius_m", &BackendOptions::dock_views_radius_m,
                 "marginalized keyframes this near the first keep their features, for a relocalization (0: none)",
                 Range<double>{0.0, 100.0})
          .Field("relocalize_keyframes", &BackendOptions::relocalize_keyframes,
                 "after a rejoin, keyframes that may close with the dock's views (0: none)", Range<int>{0, 100000});
  return schema;
}

namespace {

// The covariance of C = P * Q over (x, y, theta), P and Q independent with covariances cov_p (P perturbed
// additively in x, y, theta) and cov_q, to first order.
Eigen::Matrix3d ComposedCovariance(const Pose2& p, const Pose2& q, const Eigen::Matrix3d& cov_p,
                                   const Eigen::Matrix3d& cov_q) {
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  Eigen::Matrix3d Jq;  // dC/dQ
  Jq << c, -s, 0, s, c, 0, 0, 0, 1;
  Eigen::Matrix3d Jp = Eigen::Matrix3d::Identity();  // dC/dP
  Jp(0, 2) = -(s * q.x + c * q.y);
  Jp(1, 2) = c * q.x - s * q.y;
  return Jp * cov_p * Jp.transpose() + Jq * cov_q * Jq.transpose();
}

}  // namespace

double TranslationSigma(const Eigen::Matrix3d& covariance) {
  return std::sqrt(
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(covariance.topLeftCorner<2, 2>()).eigenvalues().maxCoeff());
}

const char* ScanOutcomeName(ScanOutcome outcome) {
  switch (outcome) {
    case ScanOutcome::kOff: return "off";
    case ScanOutcome::kNoRows: return "no_rows";
    case ScanOutcome::kFewReturns: return "few_returns";
    case ScanOutcome::kFewPairs: return "few_pairs";
    case ScanOutcome::kPoorFit: return "poor_fit";
    case ScanOutcome::kInconsistent: return "inconsistent";
    case ScanOutcome::kRefined: return "refined";
  }
  return "?";
}

Backend::Backend(const BackendOptions& options) : options_(options) {}

void Backend::Rejoin(const Pose2& T_map_base, const Pose2& T_odom_base, const Eigen::Matrix3d& information) {
  if (!IsSymmetricPositiveDefinite(information)) {
    throw std::invalid_argument("rejoin: the information is not symmetric positive definite");
  }
  rejoin_ = RejoinAt{T_map_base, T_odom_base, information};
}

Pose2 Backend::MapFromOdom() const {
  if (order_.empty() || !graph_.HasNode(last_)) return Pose2{};
  return graph_.node(last_).pose * keyframes_.at(last_).T_odom_base.Inverse();
}

std::size_t Backend::features_of(NodeId id) const {
  const auto it = keyframes_.find(id);
  return it == keyframes_.end() ? 0 : it->second.features.size();
}

common::TimeNs Backend::stamp_of(NodeId id) const {
  if (const auto it = keyframes_.find(id); it != keyframes_.end()) return it->second.stamp_ns;
  const auto m = marginalized_.find(id);
  return m == marginalized_.end() ? -1 : m->second.stamp_ns;
}

OptimizationReport Backend::Optimize() {
  const OptimizationReport r = pose_graph::Optimize(graph_, options_.optimizer);
  ++stats_.optimizations;
  stats_.last_optimization_s = r.time_s;
  stats_.total_optimization_s += r.time_s;
  stats_.total_optimization_cpu_s += r.cpu_time_s;
  stats_.last_chi2 = r.chi2_final;
  stats_.last_iterations = r.iterations;
  since_optimization_ = 0;
  return r;
}

std::vector<LoopClosureRecord> Backend::AddKeyframe(const KeyframeInput& k) {
  if (graph_.HasNode(k.id))
    throw std::invalid_argument("keyframe " + std::to_string(k.id) + " is already in the graph");
  // Without its edge's other end (the first keyframe, a vio restart, a lost message), a keyframe starts a
  // new piece of the graph where the odometry puts it.
  const bool chained = k.has_edge && graph_.HasNode(k.from_id);
  Pose2 initial = chained ? graph_.node(k.from_id).pose * k.delta : MapFromOdom() * k.T_odom_base;
  std::optional<RelativeFactor> rejoin;
  if (!chained && rejoin_ && graph_.num_nodes() > 0) {
    // Where the robot was put back, plus the odometry since (Rejoin): relative to the graph's node
    // nearest to it, so that the factor holds the new piece where the restored map has that place (a
    // relative factor, not a prior: the map keeps its gauge).
    initial = rejoin_->T_map_base * Between(rejoin_->T_odom_base, k.T_odom_base);
    NodeId nearest = graph_.nodes().begin()->first;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [id, n] : graph_.nodes()) {
      const double d = std::hypot(n.pose.x - initial.x, n.pose.y - initial.y);
      if (d < best) best = d, nearest = id;
    }
    RelativeFactor f;
    f.from = nearest;
    f.to = k.id;
    f.measurement = Between(graph_.node(nearest).pose, initial);
    f.information = rejoin_->information;
    f.kind = FactorKind::kLoopClosure;
    rejoin = f;
    rejoin_.reset();
    relocalize_left_ = options_.relocalize_keyframes;
    rejoin_factor_.reset();
    if (relocalize_left_ > 0) rejoin_factor_.emplace(f.from, f.to);
  }
  graph_.AddNode(k.id, initial);
  if (rejoin) graph_.AddRelative(*rejoin);
  if (chained) {
    RelativeFactor f;
    f.from = k.from_id;
    f.to = k.id;
    f.measurement = k.delta;
    f.information = 0.5 * (k.information + k.information.transpose());
    f.kind = FactorKind::kOdometry;
    graph_.AddRelative(f);
  }
  keyframes_[k.id] = k;
  order_.push_back(k.id);
  last_ = k.id;
  ++stats_.keyframes;

  // 1. Candidates: old enough, near enough by the current estimate (NearCandidates); 2. each one's
  // predicted relative pose and its covariance from the joint marginal of the two graph nodes.
  const LoopClosureOptions& lc = options_.loop_closure;
  const std::vector<std::pair<Candidate, double>> near = NearCandidates(k);
  std::vector<VerifiedClosure> verified;
  if (!near.empty()) {
    CovarianceQuery q;
    std::set<NodeId> queried;
    for (const auto& [c, d] : near) {
      if (queried.insert(c.node).second) q.pairs.emplace_back(c.node, k.id);
    }
    const CovarianceResult cov = ComputeCovariances(graph_, q);
    const Pose2& xk = graph_.node(k.id).pose;
    int tried = 0;
    for (const auto& [c, d] : near) {
      if (tried >= lc.max_candidates) break;
      Eigen::Matrix3d rel_cov = Eigen::Matrix3d::Identity() * 1e6;
      if (cov.ok) {
        const Pose2& xn = graph_.node(c.node).pose;
        const RelativeLinearization l = LinearizeRelative(xn, xk, Between(xn, xk));
        Eigen::Matrix<double, 3, 6> J;
        J << l.Ji, l.Jj;
        rel_cov = J * cov.joints.at({c.node, k.id}) * J.transpose();
        if (c.id != c.node) {
          // z_ck = relative^-1 * z_nk: the node's relative pose carried into the marginalized keyframe's
          // frame, plus the frozen relative pose's own error (taken as the inverse's: a gate, not a factor).
          rel_cov = ComposedCovariance(c.relative.Inverse(), Between(xn, xk), AttachmentCovariance(), rel_cov);
        }
      }
      const double um2 = lc.unmodelled_sigma_m * lc.unmodelled_sigma_m;
      rel_cov.diagonal() += Eigen::Vector3d(um2, um2, lc.unmodelled_sigma_rad * lc.unmodelled_sigma_rad);
      const double sigma = std::sqrt(std::max(
          0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(rel_cov.topLeftCorner<2, 2>()).eigenvalues().maxCoeff()));
      if (d - lc.gate_sigmas * sigma > lc.view_overlap_m) continue;
      ++tried;
      ++stats_.candidates_tried;
      if (auto v = TryClosure(c, k.id, rel_cov)) verified.push_back(std::move(*v));
    }
  }
  if (static_cast<int>(verified.size()) > lc.max_accepted) {
    std::stable_sort(verified.begin(), verified.end(), [](const VerifiedClosure& a, const VerifiedClosure& b) {
      return a.record.covariance.determinant() < b.record.covariance.determinant();
    });
    stats_.rejected_redundant += verified.size() - static_cast<std::size_t>(lc.max_accepted);
    verified.resize(static_cast<std::size_t>(lc.max_accepted));
  }
  std::vector<LoopClosureRecord> accepted;
  bool to_marginalized = false;
  for (auto& v : verified) {
    graph_.AddRelative(v.factor);
    if (v.factor.from != v.record.from) ++stats_.closures_marginalized, to_marginalized = true;
    accepted.push_back(v.record);
    closures_.push_back(v.record);
  }
  // Relocalized once a closure reaches the restored map through a marginalized keyframe (a dock view).
  // That closure, not the rejoin, holds the new piece from then on: the rejoin is where the robot
  // believed it was, which is what the recovery doubts (0.35 m off on the home, seed 3); kept, it
  // outweighs the robust closure and the robot stays most of the way off (BackendRelocalization test).
  if (relocalize_left_ > 0) {
    relocalize_left_ = to_marginalized ? 0 : relocalize_left_ - 1;
    if (to_marginalized && rejoin_factor_) {
      auto& rel = graph_.mutable_relatives();
      const auto it = std::find_if(rel.begin(), rel.end(), [&](const RelativeFactor& f) {
        return f.kind == FactorKind::kLoopClosure && f.from == rejoin_factor_->first && f.to == rejoin_factor_->second;
      });
      if (it != rel.end()) {
        rel.erase(it);
        ++stats_.relocalizations;
      }
    }
    if (relocalize_left_ == 0) rejoin_factor_.reset();
  }
  stats_.closures_accepted += accepted.size();
  ++since_optimization_;
  if (!accepted.empty() || (options_.optimize_every > 0 && since_optimization_ >= options_.optimize_every)) {
    Optimize();
  }
  return accepted;
}

std::vector<std::pair<Backend::Candidate, double>> Backend::NearCandidates(const KeyframeInput& k) const {
  const LoopClosureOptions& lc = options_.loop_closure;
  // Ranked by distance plus heading difference (heading_weight_m_per_rad): a forward-looking camera
  // shares landmarks with a keyframe that looked the same way, far more than with a nearer one that faced
  // the other way.
  struct Near {
    double rank, distance;
    Candidate c;
    bool operator<(const Near& o) const { return std::tie(rank, c.id) < std::tie(o.rank, o.c.id); }
  };
  std::vector<Near> near;
  const Pose2& xk = graph_.node(k.id).pose;
  const auto consider = [&](const Candidate& c) {
    const Pose2 xc = graph_.node(c.node).pose * c.relative;
    const double d = std::hypot(xc.x - xk.x, xc.y - xk.y);
    // A cheap pre-filter before the covariances: no plausible gate reaches 10 m beyond the overlap.
    if (d < lc.view_overlap_m + 10.0) {
      near.push_back({d + lc.heading_weight_m_per_rad * std::abs(WrapAngle(xc.theta - xk.theta)), d, c});
    }
  };
  if (static_cast<int>(order_.size()) > lc.min_separation) {
    for (std::size_t i = 0; i + lc.min_separation < order_.size(); ++i) {
      if (graph_.HasNode(order_[i])) consider(Candidate{order_[i], order_[i], Pose2{}});
    }
  }
  if (lc.marginalized_candidates || relocalize_left_ > 0) {
    // Marginalized keyframes are older than every node of their region's: by id, as vio numbers them,
    // at least min_separation before this one; never through the new keyframe itself. (Relocalizing
    // with the option off: only the dock's views kept their features.)
    for (const auto& [id, a] : marginalized_) {
      if (id + static_cast<NodeId>(lc.min_separation) >= k.id || keyframes_.count(id) == 0) continue;
      const std::optional<Candidate> c = Resolve(id);
      if (c && c->node != k.id) consider(*c);
    }
  }
  std::sort(near.begin(), near.end());
  if (near.size() > 10) near.resize(10);  // joint marginals for the 10 best ranked only (one Covariance call)
  std::vector<std::pair<Candidate, double>> out;
  for (const Near& n : near) out.emplace_back(n.c, n.distance);
  return out;
}

std::optional<Backend::Candidate> Backend::Resolve(NodeId id) const {
  Candidate c{id, id, Pose2{}};
  for (int depth = 0; depth <= 64; ++depth) {
    if (graph_.HasNode(c.node)) return c;
    const auto a = marginalized_.find(c.node);
    if (a == marginalized_.end()) return std::nullopt;
    c.relative = a->second.relative * c.relative;
    c.node = a->second.to;
  }
  return std::nullopt;
}

Eigen::Matrix3d Backend::AttachmentCovariance() const {
  const LoopClosureOptions& lc = options_.loop_closure;
  const double m2 = lc.attachment_sigma_m * lc.attachment_sigma_m;
  return Eigen::Vector3d(m2, m2, lc.attachment_sigma_rad * lc.attachment_sigma_rad).asDiagonal();
}

std::optional<Backend::VerifiedClosure> Backend::TryClosure(const Candidate& candidate, NodeId current,
                                                            const Eigen::Matrix3d& rel_cov) {
  const LoopClosureOptions& lc = options_.loop_closure;
  const KeyframeInput& a = keyframes_.at(candidate.id);
  const KeyframeInput& b = keyframes_.at(current);
  const Pose2 mount{lc.camera_mount[0], lc.camera_mount[1], lc.camera_mount[2]};
  const Pose2 predicted = Between(graph_.node(candidate.node).pose * candidate.relative, graph_.node(current).pose);
  const vio::FeatureNoise noise{lc.range_sigma_base_m, lc.range_sigma_prop, lc.range_sigma_quad_per_m,
                                lc.bearing_sigma_rad};
  vio::MatchGate gate;  // grows with the relative pose's uncertainty
  gate.base_m = lc.match_gate_m;
  gate.pose_sigmas = lc.gate_sigmas;
  gate.pos_var = rel_cov.topLeftCorner<2, 2>().trace();
  gate.theta_var = rel_cov(2, 2);
  vio::AlignmentOptions ao;
  ao.iterations = lc.ransac_iterations;
  ao.inlier_sigmas = lc.inlier_sigmas;
  ao.min_inliers = lc.min_inliers;
  ao.seed = candidate.id * 1000003ull + current;
  const vio::FrameAlignment fa = vio::MatchAndAlign(a.features, b.features, predicted, mount, noise, gate, ao);
  const vio::AlignmentResult& al = fa.alignment;
  if (!fa.ok) {
    ++stats_.rejected_few_inliers;
    return std::nullopt;
  }
  if (al.rms_sigmas > lc.max_rms_sigmas) {
    ++stats_.rejected_rms;
    return std::nullopt;
  }
  const Eigen::Matrix3d& R = fa.covariance;
  const Eigen::Vector3d zb(fa.T_base.x, fa.T_base.y, fa.T_base.theta);
  if (TranslationSigma(R) / std::sqrt(lc.information_scale) > lc.max_sigma_m ||
      std::sqrt(R(2, 2) / lc.information_scale) > lc.max_sigma_rad) {
    ++stats_.rejected_weak;
    return std::nullopt;
  }
  const Eigen::Vector3d y(zb.x() - predicted.x, zb.y() - predicted.y, WrapAngle(zb.z() - predicted.theta));
  const Eigen::Matrix3d S = rel_cov + R / lc.information_scale;
  if (!(y.dot(S.ldlt().solve(y)) <= lc.consistency_chi2)) {
    ++stats_.rejected_inconsistent;
    return std::nullopt;
  }
  LoopClosureRecord record{candidate.id,
                           current,
                           Pose2{zb.x(), zb.y(), WrapAngle(zb.z())},
                           static_cast<int>(al.inliers.size()),
                           al.rms_m,
                           al.rms_sigmas,
                           R / lc.information_scale};
  if (lc.scan_refinement.enabled) {
    RefineByDepthRows(a.depth, b.depth, &record);
    const ScanRefinementOptions& so = lc.scan_refinement;
    vio::FreeSpaceOptions fo;
    fo.mount = Pose2{so.depth_mount[0], so.depth_mount[1], so.depth_mount[2]};
    const vio::FreeSpaceCheck fs = vio::CheckFreeSpace(
        a.depth, b.depth, record.measurement, vio::DepthNoise{so.depth_sigma_base_m, so.depth_sigma_quad_per_m}, fo);
    record.free_in_view = fs.in_view;
    record.free_violations = fs.violations;
    // At max_sigma_m or above (the default) the weak check above has decided already.
    if (!record.scan_refined && lc.max_sigma_unconfirmed_m < lc.max_sigma_m &&
        TranslationSigma(record.covariance) > lc.max_sigma_unconfirmed_m) {
      ++stats_.rejected_unconfirmed;
      return std::nullopt;
    }
  }
  RelativeFactor f;
  f.from = candidate.node;
  f.to = current;
  f.measurement = candidate.relative * record.measurement;
  Eigen::Matrix3d covariance = record.covariance;
  if (candidate.id != candidate.node) {
    // z_nk = relative * z_ck, with the frozen relative pose's error.
    covariance = ComposedCovariance(candidate.relative, record.measurement, AttachmentCovariance(), covariance);
  }
  Eigen::Matrix3d info = ErrorFrameCovariance(covariance, f.measurement.theta).inverse();
  f.information = 0.5 * (info + info.transpose());
  f.kind = FactorKind::kLoopClosure;
  f.kernel = RobustKernel::kCauchy;
  f.kernel_width = lc.cauchy_width;
  return VerifiedClosure{record, f};
}

void Backend::RefineByDepthRows(const common::DepthRow& reference, const common::DepthRow& current,
                                LoopClosureRecord* record) {
  const ScanRefinementOptions& o = options_.loop_closure.scan_refinement;
  if (reference.ranges.empty() || current.ranges.empty()) {
    record->scan_outcome = ScanOutcome::kNoRows;
    ++stats_.scan_failed;
    return;
  }
  const Pose2 mount{o.depth_mount[0], o.depth_mount[1], o.depth_mount[2]};
  const vio::DepthNoise noise{o.depth_sigma_base_m, o.depth_sigma_quad_per_m};
  vio::ScanMatchOptions so;
  so.gate_m = o.gate_m;
  so.min_pairs = o.min_pairs;
  so.max_rms_m = o.max_rms_m;
  so.mount = mount;
  const vio::ScanAlignment s = vio::AlignScans(vio::ScanPoints(reference, mount, noise),
                                               vio::ScanPoints(current, mount, noise), record->measurement, so);
  record->scan_pairs = s.pairs;
  record->scan_rms_m = s.rms_m;
  if (!s.ok) {
    switch (s.failure) {
      case vio::ScanFailure::kFewReturns: record->scan_outcome = ScanOutcome::kFewReturns; break;
      case vio::ScanFailure::kFewPairs: record->scan_outcome = ScanOutcome::kFewPairs; break;
      default: record->scan_outcome = ScanOutcome::kPoorFit; break;
    }
    ++stats_.scan_failed;
    return;
  }
  // Both are (x, y, theta) of the same relative pose; they differ by centimetres and milliradians, so
  // the fusion is linear around the rows' pose.
  const Eigen::Matrix3d Rs = o.covariance_scale * s.covariance;
  const Eigen::Matrix3d& Rf = record->covariance;
  const Pose2& zf = record->measurement;
  const Eigen::Vector3d d(zf.x - s.T.x, zf.y - s.T.y, WrapAngle(zf.theta - s.T.theta));
  record->scan_chi2 = d.dot((Rf + Rs).ldlt().solve(d));
  if (!(record->scan_chi2 <= o.consistency_chi2)) {
    record->scan_outcome = ScanOutcome::kInconsistent;
    ++stats_.scan_inconsistent;
    return;
  }
  const Eigen::Matrix3d If = Rf.inverse();
  Eigen::Matrix3d R = (If + Rs.inverse()).inverse();
  R = 0.5 * (R + R.transpose());
  const Eigen::Vector3d z = Eigen::Vector3d(s.T.x, s.T.y, s.T.theta) + R * (If * d);
  record->measurement = Pose2{z.x(), z.y(), WrapAngle(z.z())};
  record->covariance = R;
  record->scan_refined = true;
  record->scan_outcome = ScanOutcome::kRefined;
  ++stats_.scan_refined;
}

std::set<NodeId> Backend::DockViews(const std::set<NodeId>& among) const {
  if (options_.dock_views_radius_m <= 0 || graph_.num_nodes() == 0) return {};
  // The dock: the first keyframe (the lowest id, in the graph or marginalized), where it is now.
  NodeId first = graph_.nodes().begin()->first;
  if (!marginalized_.empty()) first = std::min(first, marginalized_.begin()->first);
  Pose2 dock;
  if (graph_.HasNode(first)) {
    dock = graph_.node(first).pose;
  } else if (const std::optional<Candidate> c = Resolve(first)) {
    dock = graph_.node(c->node).pose * c->relative;
  } else {
    return {};
  }
  std::set<NodeId> out;
  for (const NodeId id : among) {
    if (!graph_.HasNode(id)) continue;
    const Pose2& p = graph_.node(id).pose;
    if (std::hypot(p.x - dock.x, p.y - dock.y) <= options_.dock_views_radius_m) out.insert(id);
  }
  return out;
}

MarginalizationReport Backend::MarginalizeRegion(double min_x, double min_y, double max_x, double max_y, int anchors,
                                                 std::vector<NodeId>* kept, const std::set<NodeId>& protect) {
  std::vector<NodeId> region;
  std::map<NodeId, std::size_t> features;
  for (const auto& [id, n] : graph_.nodes()) {
    if (n.pose.x >= min_x && n.pose.x <= max_x && n.pose.y >= min_y && n.pose.y <= max_y && !n.fixed &&
        protect.count(id) == 0 && id != last_) {
      region.push_back(id);
      features[id] = features_of(id);
    }
  }
  const std::vector<NodeId> keep = SelectAnchors(graph_, region, features, anchors);
  if (kept != nullptr) *kept = keep;
  std::set<NodeId> remove(region.begin(), region.end());
  for (const NodeId id : keep) remove.erase(id);
  if (remove.empty()) return MarginalizationReport{};
  // Attach each removed keyframe to the nearest anchor (this region's or an earlier one's) or, without
  // any, the nearest node that stays (before the graph changes): the region then moves as a whole with
  // its anchors, not with whatever later keyframe passed nearby.
  std::vector<NodeId> attach_to(keep.begin(), keep.end());
  for (const NodeId id : protect) {
    if (graph_.HasNode(id) && remove.count(id) == 0) attach_to.push_back(id);
  }
  if (attach_to.empty()) {
    for (const auto& [other, n] : graph_.nodes()) {
      if (remove.count(other) == 0) attach_to.push_back(other);
    }
  }
  for (const NodeId id : remove) {
    const Pose2& p = graph_.node(id).pose;
    NodeId best = attach_to.front();
    double best_d = std::numeric_limits<double>::infinity();
    for (const NodeId other : attach_to) {
      const Pose2& q = graph_.node(other).pose;
      const double d = std::hypot(q.x - p.x, q.y - p.y);
      if (d < best_d) best = other, best_d = d;
    }
    marginalized_[id] = Attachment{best, graph_.node(best).pose.Inverse() * p, stamp_of(id)};
  }
  // The dock's views keep their features for a relocalization after a rejoin (none when it is off),
  // chosen before the graph changes.
  const std::set<NodeId> dock_views = options_.relocalize_keyframes > 0 ? DockViews(remove) : std::set<NodeId>{};
  const MarginalizationReport r = Marginalize(graph_, remove);
  if (!options_.loop_closure.marginalized_candidates) {
    for (const NodeId id : remove) {
      if (dock_views.count(id) == 0) keyframes_.erase(id);
    }
  }
  order_.erase(std::remove_if(order_.begin(), order_.end(), [&](NodeId id) { return remove.count(id) != 0; }),
               order_.end());
  stats_.marginalized += r.removed;
  return r;
}

std::map<NodeId, Backend::KeyframePose> Backend::AllKeyframePoses() const {
  std::map<NodeId, KeyframePose> out;
  for (const auto& [id, n] : graph_.nodes()) out[id] = KeyframePose{stamp_of(id), n.pose, true};
  // Attachments point to nodes kept at the time, which may have been marginalized later (Resolve).
  for (const auto& [id, a] : marginalized_) {
    const std::optional<Candidate> c = Resolve(id);
    out[id] = KeyframePose{a.stamp_ns, c ? graph_.node(c->node).pose * c->relative : Pose2{}, false};
  }
  return out;
}

}  // namespace ralc::pose_graph
