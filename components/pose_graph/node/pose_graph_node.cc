#include "components/pose_graph/node/pose_graph_node.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "components/checkpointer/proto/pose_codec.h"
#include "components/common/core/errors.h"
#include "components/common/core/files.h"
#include "components/common/core/topics.h"
#include "components/common/dds/sensor_conversion.h"
#include "components/pose_graph/core/io.h"

namespace ralc::pose_graph {

namespace topics = common::topics;
using common::config::Range;

const common::config::Schema<PoseGraphNodeOptions>& PoseGraphNodeOptions::Schema() {
  static const auto schema =
      common::config::Schema<PoseGraphNodeOptions>()
          .Nested("backend", &PoseGraphNodeOptions::backend, BackendOptions::Schema(), "graph, closures, optimizer")
          .Field("publish_period_s", &PoseGraphNodeOptions::publish_period_s,
                 "the graph without a new optimization is published at most this often", Range<double>{0.05, 600.0})
          .Field("graph_out", &PoseGraphNodeOptions::graph_out, "write the final graph here (g2o)")
          .Field("keyframes_csv", &PoseGraphNodeOptions::keyframes_csv,
                 "write every keyframe's final pose here (id, stamp_ns, x, y, yaw; marginalized ones through their "
                 "anchor)")
          .Field("report_json", &PoseGraphNodeOptions::report_json,
                 "write the counts and every accepted loop closure here (docs/evaluation.md)")
          .Field("outputs_period_s", &PoseGraphNodeOptions::outputs_period_s,
                 "rewrite keyframes_csv and report_json this often (wall s) while running; 0: only at exit",
                 Range<double>{0.0, 3600.0})
          .Field("state_file", &PoseGraphNodeOptions::state_file,
                 "keep the whole graph here (every state_period_s and after each marginalization); a restarted "
                 "process takes it back")
          .Field("state_period_s", &PoseGraphNodeOptions::state_period_s,
                 "rewrite state_file this often (component time) when the graph changed", Range<double>{0.1, 3600.0});
  return schema;
}

namespace {

bool Finite(const ralc_msgs::Pose2D& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.yaw());
}

ralc_msgs::EdgeKind ToKind(FactorKind k) {
  switch (k) {
    case FactorKind::kOdometry: return ralc_msgs::EDGE_ODOMETRY;
    case FactorKind::kLoopClosure: return ralc_msgs::EDGE_LOOP_CLOSURE;
    case FactorKind::kMarginal: return ralc_msgs::EDGE_MARGINAL;
    case FactorKind::kPrior: return ralc_msgs::EDGE_PRIOR;
  }
  return ralc_msgs::EDGE_ODOMETRY;
}

}  // namespace

PoseGraphNode::PoseGraphNode(runtime::NodeContext& ctx, const PoseGraphNodeOptions& options)
    : ctx_(ctx), options_(options), backend_(options.backend) {
  graph_pub_ = ctx_.Advertise<ralc_msgs::PoseGraph>(topics::kPoseGraph);
  cov_pub_ = ctx_.Advertise<ralc_msgs::CovarianceReply>(topics::kCovarianceReply);
  marg_pub_ = ctx_.Advertise<ralc_msgs::MarginalizeResult>(topics::kMarginalizeResult);
  keyframe_sub_ =
      ctx_.Subscribe<ralc_msgs::Keyframe>(topics::kKeyframe, [this](const ralc_msgs::Keyframe& m) { OnKeyframe(m); });
  cov_sub_ = ctx_.Subscribe<ralc_msgs::CovarianceRequest>(
      topics::kCovarianceRequest, [this](const ralc_msgs::CovarianceRequest& m) { OnCovarianceRequest(m); });
  marg_sub_ = ctx_.Subscribe<ralc_msgs::MarginalizeRequest>(
      topics::kMarginalizeRequest, [this](const ralc_msgs::MarginalizeRequest& m) { OnMarginalizeRequest(m); });
  snapshots_ = std::make_unique<checkpointer::SnapshotResponder>(
      ctx_, "pose_graph", [this] { return TakeSnapshot(); },
      [this](const std::string& b, const ralc_msgs::SnapshotRequest& q) {
        RestoreSnapshot(b, q.robot(), q.request_id());
        // At once: a restart within state_period_s would take back the graph the restore abandoned.
        SaveState(true);
      });
  if (!options_.state_file.empty()) {
    if (ctx_.restarts() > 0) LoadState();
    ctx_.AddTimer(options_.state_period_s, [this] { SaveState(false); });
  } else if (ctx_.restarts() > 0) {
    ctx_.log().warn("restart {}: no state_file configured; the graph starts empty", ctx_.restarts());
  }
}

void PoseGraphNode::SaveState(bool force) {
  if (options_.state_file.empty()) return;
  const BackendStats& st = backend_.stats();
  const std::uint64_t key = (static_cast<std::uint64_t>(st.keyframes) << 40) ^
                            (static_cast<std::uint64_t>(st.closures_accepted) << 24) ^
                            (static_cast<std::uint64_t>(st.optimizations) << 8) ^ st.marginalized;
  if (!force && key == state_key_) return;
  const common::TimeNs t0 = wall_.Now();
  try {
    common::ReplaceFile(options_.state_file, TakeSnapshot());
    state_key_ = key;
    ++state_writes_;
  } catch (const std::exception& e) {
    if (!state_write_failed_) ctx_.log().warn("state_file: {} (a restart will start an empty graph)", e.what());
    state_write_failed_ = true;
  }
  state_write_s_ += common::NsToSeconds(wall_.Now() - t0);
}

void PoseGraphNode::LoadState() {
  // A restarted pose graph (docs/faults.md): the graph as its earlier run last kept it. What that run
  // added after (at most state_period_s of keyframes, and their closures) is lost: the next keyframe,
  // whose edge names a keyframe this graph does not have, joins the newest one it has by the odometry
  // between them (Backend::Rejoin), as the lost keyframes' odometry edges would have.
  std::string bytes;
  try {
    std::ifstream in(options_.state_file, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read it");
    std::ostringstream whole;  // not istreambuf_iterator: GCC 12 warns a false null dereference in it
    whole << in.rdbuf();
    bytes = whole.str();
    RestoreSnapshot(bytes, ralc_msgs::RobotAt{}, std::nullopt);
  } catch (const std::exception& e) {
    ctx_.log().error("restart {}: {} does not restore ({}); the graph starts empty", ctx_.restarts(),
                     options_.state_file, e.what());
    return;
  }
  const auto poses = backend_.AllKeyframePoses();
  const auto newest = poses.find(newest_keyframe_);
  if (newest == poses.end()) {
    ctx_.log().warn(
        "restart {}: the newest keyframe {} is not in the restored graph; the next keyframes start a new "
        "piece",
        ctx_.restarts(), newest_keyframe_);
    return;
  }
  // The odometry's uncertainty over the lost stretch (a few metres at most) rather than a closure's.
  constexpr double kSigmaM = 0.1, kSigmaRad = 0.05;
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  info(0, 0) = info(1, 1) = 1.0 / (kSigmaM * kSigmaM);
  info(2, 2) = 1.0 / (kSigmaRad * kSigmaRad);
  const Pose2 T_map_base = newest->second.pose;
  backend_.Rejoin(T_map_base, newest_T_odom_base_, info);
  rejoin_after_restart_ = true;
  map_from_odom_after_restore_ = T_map_base * newest_T_odom_base_.Inverse();
  state_key_ = 0;  // written again at the next period
  ctx_.log().info("restart {}: {} keyframes taken back from {}; the next joins keyframe {} at ({:.2f}, {:.2f})",
                  ctx_.restarts(), backend_.stats().keyframes, options_.state_file, newest_keyframe_, T_map_base.x,
                  T_map_base.y);
  PublishGraph(ctx_.Now());
}

std::string PoseGraphNode::TakeSnapshot() const {
  checkpoint::PoseGraphState s;
  backend_.Snapshot(&s);
  for (const NodeId id : anchors_) s.add_anchors(id);
  s.set_newest_keyframe(newest_keyframe_);
  checkpoint::PutPose(newest_T_odom_base_, s.mutable_newest_t_odom_base());
  s.set_restore_id(restore_id_);
  return s.SerializeAsString();
}

void PoseGraphNode::RestoreSnapshot(const std::string& bytes, const ralc_msgs::RobotAt& robot,
                                    std::optional<std::uint64_t> restore_id) {
  checkpoint::PoseGraphState s;
  if (!s.ParseFromString(bytes)) throw std::invalid_argument("the pose graph's state does not parse");
  backend_.Restore(s);                                     // throws, changing nothing, on an inconsistent state
  logged_optimizations_ = backend_.stats().optimizations;  // the log goes on from the restored counters
  logged_optimization_s_ = backend_.stats().total_optimization_s;
  anchors_ = std::set<NodeId>(s.anchors().begin(), s.anchors().end());
  newest_keyframe_ = s.newest_keyframe();
  newest_T_odom_base_ = checkpoint::GetPose(s.newest_t_odom_base());
  restore_id_ = restore_id ? *restore_id : s.restore_id();
  ctx_.log().info("restored: {} nodes, {} keyframes kept, {} marginalized, newest keyframe {}",
                  backend_.graph().num_nodes(), s.keyframes_size(), s.marginalized_size(), newest_keyframe_);
  if (robot.known()) {
    // The robot was brought back (the dock): the next keyframe joins the restored graph there.
    const auto& p = robot.T_map_base();
    const auto& o = robot.T_odom_base();
    Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
    info(0, 0) = info(1, 1) = 1.0 / (robot.sigma_m() * robot.sigma_m());
    info(2, 2) = 1.0 / (robot.sigma_rad() * robot.sigma_rad());
    backend_.Rejoin(Pose2{p.x(), p.y(), p.yaw()}, Pose2{o.x(), o.y(), o.yaw()}, info);
    // Until that keyframe, the robot is where it was put.
    map_from_odom_after_restore_ = Pose2{p.x(), p.y(), p.yaw()} * Pose2{o.x(), o.y(), o.yaw()}.Inverse();
    ctx_.log().info("the next keyframe joins the graph at ({:.2f}, {:.2f}, {:.2f}) +- {:.2f} m, {:.2f} rad", p.x(),
                    p.y(), p.yaw(), robot.sigma_m(), robot.sigma_rad());
  }
  PublishGraph(ctx_.Now());
}

PoseGraphNode::~PoseGraphNode() {
  const BackendStats& s = backend_.stats();
  ctx_.log().info(
      "{} keyframes, {} nodes, {} loop closures ({} candidates tried; rejected {} few inliers, {} rms, {} weak, {} "
      "inconsistent, {} unconfirmed, {} redundant; depth rows refined {}, failed {}, disagreed {}), {} optimizations "
      "(mean {:.2f} ms), {} marginalized",
      s.keyframes, backend_.graph().num_nodes(), s.closures_accepted, s.candidates_tried, s.rejected_few_inliers,
      s.rejected_rms, s.rejected_weak, s.rejected_inconsistent, s.rejected_unconfirmed, s.rejected_redundant,
      s.scan_refined, s.scan_failed, s.scan_inconsistent, s.optimizations,
      s.optimizations ? 1e3 * s.total_optimization_s / s.optimizations : 0.0, s.marginalized);
  if (state_writes_ > 0) {
    ctx_.log().info("{} writes of {} ({:.1f} ms each)", state_writes_, options_.state_file,
                    1e3 * state_write_s_ / static_cast<double>(state_writes_));
  }
  WriteOutputs();
  if (!options_.graph_out.empty()) {
    try {
      WriteGraphFile(backend_.graph(), options_.graph_out, GraphFormat::kG2o);
    } catch (const std::exception& e) {
      ctx_.log().warn("cannot write {}: {}", options_.graph_out, e.what());
    }
  }
}

void PoseGraphNode::WriteOutputs() const {
  if (!options_.keyframes_csv.empty()) {
    // Every keyframe: the marginalized ones where their attachment puts them (evaluation scores the whole
    // trajectory; keyframes_final is the report's node count).
    std::vector<KeyframeRow> rows;
    for (const auto& [id, k] : backend_.AllKeyframePoses()) rows.push_back({id, k.stamp_ns, k.pose});
    try {
      common::ReplaceFile(options_.keyframes_csv, KeyframesCsv(rows));
    } catch (const std::exception& e) {
      ctx_.log().warn("{}", e.what());
    }
  }
  if (!options_.report_json.empty()) WriteReport();
}

void PoseGraphNode::WriteReport() const {
  const BackendStats& s = backend_.stats();
  nlohmann::json closures = nlohmann::json::array();
  for (const auto& c : backend_.closures()) {
    closures.push_back(
        {{"from", c.from},
         {"to", c.to},
         {"from_stamp_ns", backend_.stamp_of(c.from)},
         {"to_stamp_ns", backend_.stamp_of(c.to)},
         {"x", c.measurement.x},
         {"y", c.measurement.y},
         {"theta", c.measurement.theta},
         {"inliers", c.inliers},
         {"rms_sigmas", c.rms_sigmas},
         {"scan_refined", c.scan_refined},
         {"scan_pairs", c.scan_pairs},
         {"scan", ScanOutcomeName(c.scan_outcome)},
         {"scan_rms_m", c.scan_rms_m},
         {"scan_chi2", c.scan_chi2},
         {"free_in_view", c.free_in_view},
         {"free_violations", c.free_violations},
         {"sigma", {std::sqrt(c.covariance(0, 0)), std::sqrt(c.covariance(1, 1)), std::sqrt(c.covariance(2, 2))}}});
  }
  const nlohmann::json report = {
      {"keyframes", s.keyframes},
      {"nodes", backend_.graph().num_nodes()},
      {"candidates_tried", s.candidates_tried},
      {"closures_accepted", s.closures_accepted},
      {"rejected",
       {{"few_inliers", s.rejected_few_inliers},
        {"rms", s.rejected_rms},
        {"weak", s.rejected_weak},
        {"unconfirmed", s.rejected_unconfirmed},
        {"inconsistent", s.rejected_inconsistent},
        {"redundant", s.rejected_redundant}}},
      {"scan_refinement",
       {{"refined", s.scan_refined}, {"failed", s.scan_failed}, {"inconsistent", s.scan_inconsistent}}},
      {"optimizations", s.optimizations},
      {"total_optimization_s", s.total_optimization_s},
      {"total_optimization_cpu_s", s.total_optimization_cpu_s},
      {"marginalized", s.marginalized},
      {"closures_marginalized", s.closures_marginalized},
      {"relocalizations", s.relocalizations},
      {"marginalizations", marginalizations_},
      {"optimization_log_columns", {"t_s", "nodes", "ms"}},
      {"optimization_log", optimization_log_},
      {"closures", closures}};
  try {
    common::ReplaceFile(options_.report_json, report.dump(1) + "\n");
  } catch (const std::exception& e) {
    ctx_.log().warn("{}", e.what());
  }
}

void PoseGraphNode::LogOptimizations(common::TimeNs stamp) {
  const BackendStats& s = backend_.stats();
  if (s.optimizations <= logged_optimizations_) return;
  // Usually one optimization per call; several share their mean.
  const double ms = 1e3 * (s.total_optimization_s - logged_optimization_s_) /
                    static_cast<double>(s.optimizations - logged_optimizations_);
  for (; logged_optimizations_ < s.optimizations; ++logged_optimizations_) {
    optimization_log_.push_back({common::NsToSeconds(stamp), backend_.graph().num_nodes(), ms});
  }
  logged_optimization_s_ = s.total_optimization_s;
}

void PoseGraphNode::OnKeyframe(const ralc_msgs::Keyframe& m) {
  if (!Finite(m.T_odom_base()) || (m.has_odometry_edge() && !Finite(m.odometry_edge().delta()))) return;
  KeyframeInput k;
  k.id = m.keyframe_id();
  k.stamp_ns = m.header().stamp_ns();
  k.T_odom_base = Pose2{m.T_odom_base().x(), m.T_odom_base().y(), m.T_odom_base().yaw()};
  k.has_edge = m.has_odometry_edge();
  if (k.has_edge) {
    const auto& e = m.odometry_edge();
    k.from_id = e.from_id();
    k.delta = Pose2{e.delta().x(), e.delta().y(), e.delta().yaw()};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) k.information(r, c) = e.information()[3 * r + c];
    }
    if (!IsSymmetricPositiveDefinite(0.5 * (k.information + k.information.transpose()))) {
      ctx_.log().warn("keyframe {}: odometry information is not positive definite; edge dropped", k.id);
      k.has_edge = false;
    }
  }
  for (const auto& o : m.features()) {
    if (std::isfinite(o.bearing_rad()) && std::isfinite(o.range_m()) && o.range_m() > 0) {
      k.features.push_back(vio::Feature{o.descriptor_id(), o.bearing_rad(), o.range_m(), o.response()});
    }
  }
  if (!m.depth().ranges().empty()) {
    if (auto row = dds::ToDepthRow(m.depth())) k.depth = std::move(*row);
  }
  if (backend_.graph().HasNode(k.id)) return;  // a repeat
  const std::uint64_t before = backend_.stats().optimizations;
  const std::uint64_t relocalized = backend_.stats().relocalizations;
  try {
    backend_.AddKeyframe(k);
  } catch (const std::exception& e) {
    ctx_.log().warn("keyframe {} rejected: {}", k.id, e.what());
    return;
  }
  if (backend_.stats().relocalizations != relocalized) {
    ctx_.log().info("keyframe {}: relocalized, a closure with the dock's views; the rejoin's factor dropped", k.id);
  }
  LogOptimizations(k.stamp_ns);
  if (rejoin_after_restart_) {
    // The restart's join is for this keyframe only: one chained to the restored graph (none was lost)
    // leaves it unused, and a later piece (a vio restart with no graph) must not take it.
    rejoin_after_restart_ = false;
    if (backend_.rejoin_pending()) backend_.CancelRejoin();
  }
  newest_keyframe_ = k.id;
  newest_T_odom_base_ = k.T_odom_base;
  map_from_odom_after_restore_.reset();
  const bool optimized = backend_.stats().optimizations != before;
  const common::TimeNs period = common::SecondsToNs(options_.publish_period_s);
  if (optimized || last_publish_ < 0 || k.stamp_ns - last_publish_ >= period) PublishGraph(k.stamp_ns);
}

void PoseGraphNode::PublishGraph(common::TimeNs stamp) {
  if (options_.outputs_period_s > 0 && (!options_.keyframes_csv.empty() || !options_.report_json.empty())) {
    const common::TimeNs wall = wall_.Now();
    if (last_outputs_wall_ns_ == 0 || wall - last_outputs_wall_ns_ >= common::SecondsToNs(options_.outputs_period_s)) {
      WriteOutputs();
      last_outputs_wall_ns_ = wall;
    }
  }
  const PoseGraph& g = backend_.graph();
  const BackendStats& s = backend_.stats();
  ralc_msgs::PoseGraph m;
  m.header().stamp_ns(stamp);
  m.header().frame_id("map");
  m.header().seq(graph_seq_++);
  if (g.HasNode(newest_keyframe_) || map_from_odom_after_restore_) {
    const Pose2 T_map_odom = map_from_odom_after_restore_
                                 ? *map_from_odom_after_restore_
                                 : g.nodes().at(newest_keyframe_).pose * newest_T_odom_base_.Inverse();
    m.T_map_odom().x(T_map_odom.x);
    m.T_map_odom().y(T_map_odom.y);
    m.T_map_odom().yaw(T_map_odom.theta);
    m.T_map_odom_keyframe_id(newest_keyframe_);
  }
  m.nodes().reserve(g.num_nodes());
  for (const auto& [id, n] : g.nodes()) {
    ralc_msgs::PoseGraphNode pn;
    pn.id(id);
    pn.T_map_base().x(n.pose.x);
    pn.T_map_base().y(n.pose.y);
    pn.T_map_base().yaw(n.pose.theta);
    pn.feature_count(static_cast<std::uint32_t>(backend_.features_of(id)));
    pn.is_fixed(n.fixed);
    pn.is_anchor(anchors_.count(id) != 0);
    m.nodes().push_back(pn);
  }
  for (const auto& f : g.relatives()) {
    ralc_msgs::PoseGraphEdge e;
    e.from_id(f.from);
    e.to_id(f.to);
    e.measurement().x(f.measurement.x);
    e.measurement().y(f.measurement.y);
    e.measurement().yaw(f.measurement.theta);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) e.information()[3 * r + c] = f.information(r, c);
    }
    e.kind(ToKind(f.kind));
    m.edges().push_back(e);
  }
  auto& st = m.stats();
  st.node_count(static_cast<std::uint32_t>(g.num_nodes()));
  st.edge_count(static_cast<std::uint32_t>(g.num_factors()));
  st.loop_closure_count(static_cast<std::uint32_t>(s.closures_accepted));
  st.marginalized_count(static_cast<std::uint32_t>(s.marginalized));
  st.optimization_count(static_cast<std::uint32_t>(s.optimizations));
  st.last_optimization_ms(1e3 * s.last_optimization_s);
  st.mean_optimization_ms(s.optimizations ? 1e3 * s.total_optimization_s / s.optimizations : 0.0);
  st.chi2(s.last_chi2);
  st.iterations(static_cast<std::uint32_t>(std::max(0, s.last_iterations)));
  st.restore_id(restore_id_);
  graph_pub_->Write(m);
  last_publish_ = stamp;
}

void PoseGraphNode::OnCovarianceRequest(const ralc_msgs::CovarianceRequest& m) {
  ralc_msgs::CovarianceReply reply;
  reply.header().stamp_ns(ctx_.Now());
  reply.header().frame_id("map");
  reply.header().seq(cov_seq_++);
  reply.request_id(m.request_id());
  reply.requester(m.requester());
  CovarianceQuery q;
  for (const auto& p : m.pairs()) {
    if (backend_.graph().HasNode(p.a()) && backend_.graph().HasNode(p.b()) && p.a() != p.b())
      q.pairs.emplace_back(p.a(), p.b());
  }
  const CovarianceResult r = ComputeCovariances(backend_.graph(), q);
  for (const auto& p : m.pairs()) {
    ralc_msgs::JointCovariance jc;
    jc.a(p.a());
    jc.b(p.b());
    const auto it = r.joints.find({p.a(), p.b()});
    jc.valid(r.ok && it != r.joints.end());
    if (jc.valid()) {
      for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) jc.covariance()[6 * i + j] = it->second(i, j);
      }
    }
    reply.covariances().push_back(jc);
  }
  cov_pub_->Write(reply);
}

void PoseGraphNode::OnMarginalizeRequest(const ralc_msgs::MarginalizeRequest& m) {
  ralc_msgs::MarginalizeResult res;
  res.header().stamp_ns(ctx_.Now());
  res.header().frame_id("map");
  res.header().seq(marg_seq_++);
  res.region_id(m.region_id());
  const auto& b = m.bounds();
  if (!(b.min_x() <= b.max_x() && b.min_y() <= b.max_y()) || m.max_anchors() == 0) {
    res.success(false);
    res.message("bad request: empty bounds or no anchors");
    marg_pub_->Write(res);
    return;
  }
  try {
    std::vector<NodeId> kept;
    const std::size_t before = backend_.graph().num_nodes();
    const MarginalizationReport r = backend_.MarginalizeRegion(b.min_x(), b.min_y(), b.max_x(), b.max_y(),
                                                               static_cast<int>(m.max_anchors()), &kept, anchors_);
    for (const NodeId id : kept) anchors_.insert(id);
    const OptimizationReport opt = backend_.Optimize();
    LogOptimizations(ctx_.Now());
    const std::size_t after = backend_.graph().num_nodes();
    res.success(true);
    res.removed_count(static_cast<std::uint32_t>(r.removed));
    res.keyframes_before(static_cast<std::uint32_t>(before));
    res.keyframes_after(static_cast<std::uint32_t>(after));
    res.kld(r.kld);
    res.marginalize_ms(1e3 * r.time_s);
    res.optimize_ms(1e3 * opt.time_s);
    for (const NodeId id : kept) res.anchor_ids().push_back(id);
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "region %u: %zu -> %zu keyframes (%zu removed, %zu anchors), KLD %.3g, %.1f ms + optimize %.1f ms",
                  m.region_id(), before, after, r.removed, kept.size(), r.kld, 1e3 * r.time_s, 1e3 * opt.time_s);
    res.message(buf);
    ctx_.log().info("marginalized {}", buf);
    marginalizations_.push_back({{"region", m.region_id()},
                                 {"keyframes_before", before},
                                 {"keyframes_after", after},
                                 {"removed", r.removed},
                                 {"anchors", kept.size()},
                                 {"kld", r.kld},
                                 {"marginalize_ms", 1e3 * r.time_s},
                                 {"optimize_ms", 1e3 * opt.time_s}});
    PublishGraph(ctx_.Now());
    SaveState(true);
  } catch (const std::exception& e) {
    res.success(false);
    res.message(e.what());
    ctx_.log().warn("marginalization of region {} failed: {}", m.region_id(), e.what());
  }
  marg_pub_->Write(res);
}

}  // namespace ralc::pose_graph
