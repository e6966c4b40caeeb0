// Backend::Snapshot / Restore: the back end's whole state as checkpoint.proto's PoseGraphState (issue #8).
// Doubles go through protobuf unchanged (IEEE binary64), so a restored back end computes bit for bit what
// the original would have.
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "components/checkpointer/proto/checkpoint.pb.h"
#include "components/checkpointer/proto/pose_codec.h"
#include "components/pose_graph/backend/backend.h"

namespace ralc::pose_graph {

namespace {

using checkpoint::GetPose;
using checkpoint::PutPose;

template <class Repeated>
void PutMatrix3(const Eigen::Matrix3d& m, Repeated* out) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out->Add(m(r, c));
  }
}

template <class Repeated>
Eigen::Matrix3d GetMatrix3(const Repeated& in, const std::string& what) {
  if (in.size() != 9)
    throw std::invalid_argument(what + ": a 3x3 matrix needs 9 values, got " + std::to_string(in.size()));
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = in.Get(3 * r + c);
  }
  return m;
}

checkpoint::FactorKind Put(FactorKind k) {
  switch (k) {
    case FactorKind::kOdometry: return checkpoint::FACTOR_ODOMETRY;
    case FactorKind::kLoopClosure: return checkpoint::FACTOR_LOOP_CLOSURE;
    case FactorKind::kMarginal: return checkpoint::FACTOR_MARGINAL;
    case FactorKind::kPrior: return checkpoint::FACTOR_PRIOR;
  }
  return checkpoint::FACTOR_ODOMETRY;
}

FactorKind Get(checkpoint::FactorKind k) {
  switch (k) {
    case checkpoint::FACTOR_ODOMETRY: return FactorKind::kOdometry;
    case checkpoint::FACTOR_LOOP_CLOSURE: return FactorKind::kLoopClosure;
    case checkpoint::FACTOR_MARGINAL: return FactorKind::kMarginal;
    case checkpoint::FACTOR_PRIOR: return FactorKind::kPrior;
    default: throw std::invalid_argument("unknown factor kind " + std::to_string(static_cast<int>(k)));
  }
}

checkpoint::RobustKernel Put(RobustKernel k) {
  switch (k) {
    case RobustKernel::kNone: return checkpoint::KERNEL_NONE;
    case RobustKernel::kHuber: return checkpoint::KERNEL_HUBER;
    case RobustKernel::kCauchy: return checkpoint::KERNEL_CAUCHY;
  }
  return checkpoint::KERNEL_NONE;
}

RobustKernel Get(checkpoint::RobustKernel k) {
  switch (k) {
    case checkpoint::KERNEL_NONE: return RobustKernel::kNone;
    case checkpoint::KERNEL_HUBER: return RobustKernel::kHuber;
    case checkpoint::KERNEL_CAUCHY: return RobustKernel::kCauchy;
    default: throw std::invalid_argument("unknown robust kernel " + std::to_string(static_cast<int>(k)));
  }
}

// BackendStats by name, both ways.
template <class Stats, class F>
void ForEachStat(Stats& s, F&& f) {
  f("keyframes", s.keyframes);
  f("candidates_tried", s.candidates_tried);
  f("closures_accepted", s.closures_accepted);
  f("rejected_few_inliers", s.rejected_few_inliers);
  f("rejected_rms", s.rejected_rms);
  f("rejected_inconsistent", s.rejected_inconsistent);
  f("rejected_weak", s.rejected_weak);
  f("rejected_unconfirmed", s.rejected_unconfirmed);
  f("rejected_redundant", s.rejected_redundant);
  f("closures_marginalized", s.closures_marginalized);
  f("relocalizations", s.relocalizations);
  f("scan_refined", s.scan_refined);
  f("scan_failed", s.scan_failed);
  f("scan_inconsistent", s.scan_inconsistent);
  f("optimizations", s.optimizations);
  f("last_optimization_s", s.last_optimization_s);
  f("total_optimization_s", s.total_optimization_s);
  f("total_optimization_cpu_s", s.total_optimization_cpu_s);
  f("last_chi2", s.last_chi2);
  f("last_iterations", s.last_iterations);
  f("marginalized", s.marginalized);
}

}  // namespace

void Backend::Snapshot(checkpoint::PoseGraphState* out) const {
  out->Clear();
  for (const auto& [id, n] : graph_.nodes()) {
    auto* m = out->add_nodes();
    m->set_id(id);
    PutPose(n.pose, m->mutable_pose());
    m->set_fixed(n.fixed);
  }
  for (const RelativeFactor& f : graph_.relatives()) {
    auto* m = out->add_relatives();
    m->set_from(f.from);
    m->set_to(f.to);
    PutPose(f.measurement, m->mutable_measurement());
    PutMatrix3(f.information, m->mutable_information());
    m->set_kind(Put(f.kind));
    m->set_kernel(Put(f.kernel));
    m->set_kernel_width(f.kernel_width);
  }
  for (const PriorFactor& f : graph_.priors()) {
    auto* m = out->add_priors();
    m->set_node(f.node);
    PutPose(f.measurement, m->mutable_measurement());
    PutMatrix3(f.information, m->mutable_information());
  }
  for (const DenseFactor& f : graph_.denses()) {
    auto* m = out->add_denses();
    for (NodeId id : f.nodes) m->add_nodes(id);
    for (const Pose2& z : f.measurements) PutPose(z, m->add_measurements());
    m->set_rows(static_cast<std::uint32_t>(f.sqrt_information.rows()));
    for (Eigen::Index r = 0; r < f.sqrt_information.rows(); ++r) {
      for (Eigen::Index c = 0; c < f.sqrt_information.cols(); ++c) m->add_sqrt_information(f.sqrt_information(r, c));
    }
    for (Eigen::Index i = 0; i < f.offset.size(); ++i) m->add_offset(f.offset(i));
    m->set_kind(Put(f.kind));
  }
  for (const auto& [id, k] : keyframes_) {
    auto* m = out->add_keyframes();
    m->set_id(id);
    m->set_stamp_ns(k.stamp_ns);
    PutPose(k.T_odom_base, m->mutable_t_odom_base());
    m->set_has_edge(k.has_edge);
    m->set_from_id(k.from_id);
    PutPose(k.delta, m->mutable_delta());
    PutMatrix3(k.information, m->mutable_information());
    for (const vio::Feature& f : k.features) {
      auto* fm = m->add_features();
      fm->set_descriptor_id(f.descriptor_id);
      fm->set_bearing_rad(f.bearing_rad);
      fm->set_range_m(f.range_m);
      fm->set_response(f.response);
    }
    if (!k.depth.ranges.empty()) {
      auto* d = m->mutable_depth();
      d->set_angle_min_rad(k.depth.angle_min_rad);
      d->set_angle_increment_rad(k.depth.angle_increment_rad);
      d->set_range_min_m(k.depth.range_min_m);
      d->set_range_max_m(k.depth.range_max_m);
      // A dropout (NaN) is stored as 0, below every range_min: states compare field by field.
      for (const float r : k.depth.ranges) d->add_ranges(std::isnan(r) ? 0.0f : r);
    }
  }
  for (const auto& [id, a] : marginalized_) {
    auto* m = out->add_marginalized();
    m->set_id(id);
    m->set_to(a.to);
    PutPose(a.relative, m->mutable_relative());
    m->set_stamp_ns(a.stamp_ns);
  }
  for (NodeId id : order_) out->add_order(id);
  for (const LoopClosureRecord& c : closures_) {
    auto* m = out->add_closures();
    m->set_from(c.from);
    m->set_to(c.to);
    PutPose(c.measurement, m->mutable_measurement());
    m->set_inliers(c.inliers);
    m->set_rms_m(c.rms_m);
    m->set_rms_sigmas(c.rms_sigmas);
    PutMatrix3(c.covariance, m->mutable_covariance());
    m->set_scan_refined(c.scan_refined);
    m->set_scan_pairs(c.scan_pairs);
    m->set_scan_outcome(static_cast<int>(c.scan_outcome));
    m->set_scan_rms_m(c.scan_rms_m);
    m->set_scan_chi2(c.scan_chi2);
    m->set_free_in_view(c.free_in_view);
    m->set_free_violations(c.free_violations);
  }
  out->set_since_optimization(since_optimization_);
  out->set_last(last_);
  auto& stats = *out->mutable_stats();
  ForEachStat(stats_, [&stats](const char* name, const auto& v) { stats[name] = static_cast<double>(v); });
}

void Backend::Restore(const checkpoint::PoseGraphState& s) {
  // Built aside, swapped in at the end: a bad state leaves this back end as it was.
  PoseGraph graph;
  for (const auto& n : s.nodes()) {
    if (graph.HasNode(n.id())) throw std::invalid_argument("node " + std::to_string(n.id()) + " twice");
    graph.AddNode(n.id(), GetPose(n.pose()), n.fixed());
  }
  for (const auto& m : s.relatives()) {
    RelativeFactor f;
    f.from = m.from();
    f.to = m.to();
    f.measurement = GetPose(m.measurement());
    f.information = GetMatrix3(m.information(), "relative factor information");
    f.kind = Get(m.kind());
    f.kernel = Get(m.kernel());
    f.kernel_width = m.kernel_width();
    graph.AddRelative(f);  // throws for a missing node or a bad information
  }
  for (const auto& m : s.priors()) {
    PriorFactor f;
    f.node = m.node();
    f.measurement = GetPose(m.measurement());
    f.information = GetMatrix3(m.information(), "prior information");
    graph.AddPrior(f);
  }
  for (const auto& m : s.denses()) {
    DenseFactor f;
    f.nodes.assign(m.nodes().begin(), m.nodes().end());
    for (const auto& z : m.measurements()) f.measurements.push_back(GetPose(z));
    const auto cols = static_cast<Eigen::Index>(3 * f.nodes.size());
    const auto rows = static_cast<Eigen::Index>(m.rows());
    if (m.sqrt_information_size() != rows * cols) {
      throw std::invalid_argument("dense factor: " + std::to_string(m.sqrt_information_size()) + " values for a " +
                                  std::to_string(rows) + "x" + std::to_string(cols) + " matrix");
    }
    f.sqrt_information.resize(rows, cols);
    for (Eigen::Index r = 0; r < rows; ++r) {
      for (Eigen::Index c = 0; c < cols; ++c)
        f.sqrt_information(r, c) = m.sqrt_information(static_cast<int>(r * cols + c));
    }
    if (m.offset_size() != 0) {
      f.offset.resize(m.offset_size());
      for (int i = 0; i < m.offset_size(); ++i) f.offset(i) = m.offset(i);
    }
    f.kind = Get(m.kind());
    graph.AddDense(std::move(f));
  }
  std::map<NodeId, KeyframeInput> keyframes;
  for (const auto& m : s.keyframes()) {
    KeyframeInput k;
    k.id = m.id();
    k.stamp_ns = m.stamp_ns();
    k.T_odom_base = GetPose(m.t_odom_base());
    k.has_edge = m.has_edge();
    k.from_id = m.from_id();
    k.delta = GetPose(m.delta());
    k.information = GetMatrix3(m.information(), "keyframe " + std::to_string(k.id) + " information");
    for (const auto& fm : m.features()) {
      vio::Feature f;
      f.descriptor_id = fm.descriptor_id();
      f.bearing_rad = fm.bearing_rad();
      f.range_m = fm.range_m();
      f.response = fm.response();
      k.features.push_back(f);
    }
    if (m.has_depth()) {
      const auto& d = m.depth();
      k.depth.stamp_ns = k.stamp_ns;
      k.depth.angle_min_rad = d.angle_min_rad();
      k.depth.angle_increment_rad = d.angle_increment_rad();
      k.depth.range_min_m = d.range_min_m();
      k.depth.range_max_m = d.range_max_m();
      for (const float r : d.ranges()) k.depth.ranges.push_back(r == 0.0f ? std::nanf("") : r);
    }
    if (!keyframes.emplace(k.id, std::move(k)).second) {
      throw std::invalid_argument("keyframe " + std::to_string(m.id()) + " twice");
    }
  }
  std::map<NodeId, Attachment> marginalized;
  for (const auto& m : s.marginalized()) {
    if (graph.HasNode(m.id())) {
      throw std::invalid_argument("keyframe " + std::to_string(m.id()) + " both in the graph and marginalized");
    }
    if (!graph.HasNode(m.to()) && std::none_of(s.marginalized().begin(), s.marginalized().end(),
                                               [&m](const auto& o) { return o.id() == m.to(); })) {
      throw std::invalid_argument("marginalized keyframe " + std::to_string(m.id()) + " attached to " +
                                  std::to_string(m.to()) + ", which is nowhere");
    }
    marginalized[m.id()] = Attachment{m.to(), GetPose(m.relative()), m.stamp_ns()};
  }
  std::vector<NodeId> order(s.order().begin(), s.order().end());
  for (NodeId id : order) {
    if (keyframes.count(id) == 0)
      throw std::invalid_argument("keyframe " + std::to_string(id) + " in the order, not kept");
  }
  for (const auto& [id, k] : keyframes) {
    (void)k;
    if (!graph.HasNode(id) && marginalized.count(id) == 0) {
      throw std::invalid_argument("keyframe " + std::to_string(id) + " neither in the graph nor marginalized");
    }
  }
  if (!order.empty() && !graph.HasNode(s.last())) {
    throw std::invalid_argument("the newest keyframe " + std::to_string(s.last()) + " is not in the graph");
  }
  std::vector<LoopClosureRecord> closures;
  for (const auto& m : s.closures()) {
    LoopClosureRecord c;
    c.from = m.from();
    c.to = m.to();
    c.measurement = GetPose(m.measurement());
    c.inliers = m.inliers();
    c.rms_m = m.rms_m();
    c.rms_sigmas = m.rms_sigmas();
    c.covariance = GetMatrix3(m.covariance(), "loop closure covariance");
    c.scan_refined = m.scan_refined();
    c.scan_pairs = m.scan_pairs();
    if (m.scan_outcome() < 0 || m.scan_outcome() > static_cast<int>(ScanOutcome::kRefined)) {
      throw std::invalid_argument("loop closure " + std::to_string(c.from) + "->" + std::to_string(c.to) +
                                  ": unknown scan outcome " + std::to_string(m.scan_outcome()));
    }
    c.scan_outcome = static_cast<ScanOutcome>(m.scan_outcome());
    c.scan_rms_m = m.scan_rms_m();
    c.scan_chi2 = m.scan_chi2();
    c.free_in_view = m.free_in_view();
    c.free_violations = m.free_violations();
    closures.push_back(c);
  }
  BackendStats stats;
  ForEachStat(stats, [&s](const char* name, auto& v) {
    using V = std::remove_reference_t<decltype(v)>;
    const auto it = s.stats().find(name);
    if (it == s.stats().end()) return;
    const double x = it->second;
    // A counter is a whole number a double holds exactly and its type holds (some are int: found by
    // fuzz_checkpoint_state, 5.6e14 into an int); a time or a chi2 is finite.
    const double most = std::min(9007199254740992.0, static_cast<double>(std::numeric_limits<V>::max()));
    const bool ok = std::is_integral_v<V> ? (x >= 0 && x <= most && x == std::floor(x)) : std::isfinite(x);
    if (!ok) throw std::invalid_argument(std::string("statistic ") + name + " out of range: " + std::to_string(x));
    v = static_cast<V>(x);
  });

  graph_ = std::move(graph);
  keyframes_ = std::move(keyframes);
  marginalized_ = std::move(marginalized);
  order_ = std::move(order);
  closures_ = std::move(closures);
  stats_ = stats;
  since_optimization_ = s.since_optimization();
  last_ = s.last();
}

}  // namespace ralc::pose_graph
