#include "components/vio/node/vio_node.h"

#include <spdlog/fmt/fmt.h>

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "components/common/core/errors.h"
#include "components/common/core/files.h"
#include "components/common/core/topics.h"
#include "components/common/dds/sensor_conversion.h"
#include "components/common/runtime/lockstep_client.h"

namespace ralc::vio {

namespace topics = common::topics;
using common::config::Range;

const common::config::Schema<VioNodeOptions>& VioNodeOptions::Schema() {
  static const auto schema =
      common::config::Schema<VioNodeOptions>()
          .Nested("estimator", &VioNodeOptions::estimator, VioOptions::Schema(), "the odometry filter")
          .Field("max_input_wait_s", &VioNodeOptions::max_input_wait_s,
                 "a silent input stream stops holding the others back after this long", Range<double>{0.01, 10.0})
          .Field("odometry_csv", &VioNodeOptions::odometry_csv, "write every odometry estimate here")
          .Field("odometry_append", &VioNodeOptions::odometry_append,
                 "append to odometry_csv (a resumed run's), the header only into a new or empty file")
          .Field("ground_truth", &VioNodeOptions::ground_truth,
                 "publish the simulator's ground truth instead of the estimate (reference maps)")
          .Field(
              "state_file", &VioNodeOptions::state_file,
              "keep the last keyframes with the encoders and the gyro bias there; a restarted vio goes on from them");
  return schema;
}

namespace {

void ToPose(const pose_graph::Pose2& p, ralc_msgs::Pose2D& out) {
  out.x(p.x);
  out.y(p.y);
  out.yaw(p.theta);
}

template <class Array>
void ToRowMajor(const Eigen::Matrix3d& m, Array& out) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[3 * r + c] = m(r, c);
  }
}

}  // namespace

VioNode::VioNode(runtime::NodeContext& ctx, const VioNodeOptions& options)
    : ctx_(ctx), options_(options), vio_(options.estimator), sequencer_(common::SecondsToNs(options.max_input_wait_s)) {
  // A restarted vio goes on from the pose graph's newest keyframe (docs/faults.md) and appends to the
  // earlier run's odometry file.
  rejoining_ = ctx_.restarts() > 0 && !options_.ground_truth;
  if (!options_.odometry_csv.empty()) {
    csv_ = std::fopen(options_.odometry_csv.c_str(), rejoining_ || options_.odometry_append ? "a" : "w");
    if (csv_ == nullptr) throw common::InputError("", "odometry_csv", "cannot write " + options_.odometry_csv);
    std::fseek(csv_, 0, SEEK_END);  // where "a" starts is the implementation's choice
    if (std::ftell(csv_) == 0) std::fprintf(csv_, "stamp_ns,x,y,yaw,var_x,var_y,var_yaw,gyro_bias\n");
  }
  if (rejoining_) {
    saved_ = LoadState();
    ctx_.log().info("restart {}: waiting for the pose graph's newest keyframe to go on from", ctx_.restarts());
    // A late joiner gets the latched topic's last few graphs at once, oldest first: the newest is kept.
    graph_sub_ = ctx_.Subscribe<ralc_msgs::PoseGraph>(topics::kPoseGraph, [this](const ralc_msgs::PoseGraph& m) {
      if (!rejoining_) return;
      rejoin_wait_.Received(std::string(topics::kPoseGraph.name), m.header().seq());
      if (m.nodes().empty()) return;
      if (!rejoin_graph_ || m.header().stamp_ns() >= rejoin_graph_->header().stamp_ns()) rejoin_graph_ = m;
    });
    // Under lockstep the run waits (the robot stands where it was when the earlier run died) until the
    // graph the tick's watermark names has come: on a large graph the older latched ones come first, and
    // going on from one of them put the robot a metre off (a home run, killed at 1000 s). At most
    // kRejoinWallWaitS of wall time; then the newest that came, with a warning.
    if (ctx_.lockstep() != nullptr) {
      rejoin_wait_.HoldAcks(*ctx_.lockstep(), [this](const std::vector<std::string>& late) {
        if (!late.empty()) {
          ctx_.log().warn("restart {}: {} did not come within {:.0f} s; {}", ctx_.restarts(), late[0], kRejoinWallWaitS,
                          rejoin_graph_
                              ? fmt::format("going on from an older graph (seq {})", rejoin_graph_->header().seq())
                              : std::string("no graph came"));
        }
        Rejoin(rejoin_graph_ ? &*rejoin_graph_ : nullptr);
        rejoin_graph_.reset();
      });
    }
  }
  odom_pub_ = ctx_.Advertise<ralc_msgs::Odometry>(topics::kOdometry);
  keyframe_pub_ = ctx_.Advertise<ralc_msgs::Keyframe>(topics::kKeyframe);
  if (options_.ground_truth) {
    truth_sub_ =
        ctx_.Subscribe<ralc_msgs::PoseStamped2D>(topics::kGroundTruth, [this](const ralc_msgs::PoseStamped2D& m) {
          truth_[m.header().stamp_ns()] = pose_graph::Pose2{m.pose().x(), m.pose().y(), m.pose().yaw()};
          FlushGroundTruthPending();
        });
  }
  imu_sub_ = ctx_.Subscribe<ralc_msgs::Imu>(topics::kImu, [this](const ralc_msgs::Imu& m) {
    if (Rejoining(m.header().stamp_ns())) return;
    if (!std::isfinite(m.angular_velocity()[2])) return;
    sequencer_.Add(GyroSample{m.header().stamp_ns(), m.angular_velocity()[2]});
    Release();
  });
  wheel_sub_ = ctx_.Subscribe<ralc_msgs::WheelTicks>(topics::kWheel, [this](const ralc_msgs::WheelTicks& m) {
    if (Rejoining(m.header().stamp_ns())) return;
    sequencer_.Add(WheelSample{m.header().stamp_ns(), m.left_ticks(), m.right_ticks(), m.ticks_per_revolution()});
    Release();
  });
  // The depth row of each camera frame (same stamp): for the estimator's scan matching (when enabled)
  // and carried by the keyframe for the pose graph's closure refinement. Under lockstep it is delivered
  // before the frame's features (topic order); running free, a row that comes late is not used.
  depth_sub_ = ctx_.Subscribe<ralc_msgs::DepthScan>(topics::kDepth, [this](const ralc_msgs::DepthScan& m) {
    auto row = dds::ToDepthRow(m);
    if (!row) return;
    depth_rows_.push_back(std::move(*row));
    while (depth_rows_.size() > kDepthRowsKept) depth_rows_.pop_front();
  });
  features_sub_ = ctx_.Subscribe<ralc_msgs::FeatureFrame>(topics::kFeatures, [this](const ralc_msgs::FeatureFrame& m) {
    if (Rejoining(m.header().stamp_ns())) return;
    FeatureFrame f;
    f.stamp_ns = m.header().stamp_ns();
    for (const DepthRow& row : depth_rows_) {
      if (row.stamp_ns != f.stamp_ns || !options_.estimator.scan_matching) continue;
      const auto& dm = options_.estimator.depth_mount;
      f.scan = ScanPoints(row, pose_graph::Pose2{dm[0], dm[1], dm[2]},
                          DepthNoise{options_.estimator.depth_sigma_base_m, options_.estimator.depth_sigma_quad_per_m});
    }
    f.features.reserve(m.observations().size());
    for (const auto& o : m.observations()) {
      if (!std::isfinite(o.bearing_rad()) || !std::isfinite(o.range_m()) || o.range_m() <= 0) continue;
      f.features.push_back(Feature{o.descriptor_id(), o.bearing_rad(), o.range_m(), o.response()});
    }
    sequencer_.Add(std::move(f));
    Release();
  });
}

VioNode::~VioNode() {
  const VioStats& s = vio_.stats();
  ctx_.log().info(
      "{} wheel samples, {} frames: {} VO updates ({} against the keyframe), {} with too few matches, {} gated; "
      "{} depth scan updates, {} failed, {} gated; {} zero-velocity updates, {} intervals without gyro, {} stale "
      "inputs; {} keyframes",
      s.wheel_samples, s.frames, s.vo_updates, s.vo_keyframe_updates, s.vo_too_few_matches, s.vo_gated, s.scan_updates,
      s.scan_failed, s.scan_gated, s.zero_velocity_updates, s.intervals_without_gyro, s.stale_inputs, s.keyframes);
  if (csv_ != nullptr) std::fclose(csv_);
}

bool VioNode::Rejoining(common::TimeNs stamp) {
  // (The pose graph subscription stays: deleting a reader from a callback on the strand would wait for
  // the strand; its messages are ignored once rejoined.)
  if (!rejoining_) return false;
  // Under lockstep the ack gate decides (the samples of the ticks it holds are dropped).
  if (ctx_.lockstep() != nullptr) return true;
  if (rejoin_graph_) {
    Rejoin(&*rejoin_graph_);
    rejoin_graph_.reset();
    return false;
  }
  if (rejoin_first_stamp_ < 0) rejoin_first_stamp_ = stamp;
  if (stamp - rejoin_first_stamp_ > common::SecondsToNs(kRejoinWaitS)) Rejoin(nullptr);
  return rejoining_;
}

void VioNode::Rejoin(const ralc_msgs::PoseGraph* graph) {
  rejoining_ = false;
  VioOptions o = options_.estimator;
  const ralc_msgs::PoseGraphNode* newest = nullptr;
  std::uint64_t max_id = 0;
  std::set<std::uint64_t> in_graph;
  if (graph != nullptr) {
    for (const auto& n : graph->nodes()) {
      max_id = std::max<std::uint64_t>(max_id, n.id());
      in_graph.insert(n.id());
      if (n.id() == graph->T_map_odom_keyframe_id()) newest = &n;
    }
  }
  if (newest == nullptr) {
    // Nothing to go on from (no keyframe yet, or no graph within kRejoinWaitS): a new piece of the graph,
    // its ids out of every earlier run's way.
    o.first_keyframe_id = std::max<std::int64_t>(o.first_keyframe_id, std::int64_t{ctx_.restarts()} << 32);
    vio_ = VioEstimator(o);
    ctx_.log().warn("restart {}: no pose graph keyframe to go on from; odometry starts at the origin, keyframes at {}",
                    ctx_.restarts(), o.first_keyframe_id);
    return;
  }
  // The newest keyframe in the odom frame of the earlier run: T_odom_base = T_map_odom^-1 * T_map_base.
  const auto& mo = graph->T_map_odom();
  const auto& mb = newest->T_map_base();
  const pose_graph::Pose2 T_odom_base =
      pose_graph::Pose2{mo.x(), mo.y(), mo.yaw()}.Inverse() * pose_graph::Pose2{mb.x(), mb.y(), mb.yaw()};
  o.first_keyframe_id = std::max<std::int64_t>(o.first_keyframe_id, static_cast<std::int64_t>(max_id + kRejoinIdGap));
  vio_ = VioEstimator(o);
  // The newest of its own last keyframes that the pose graph has: the encoders bring the motion since
  // exactly (up to one wheel interval's interpolation), so the edge needs little widening.
  for (auto it = saved_.rbegin(); it != saved_.rend(); ++it) {
    if (in_graph.count(it->id) == 0) continue;
    constexpr double kSmallM = 0.02, kSmallRad = 0.02;
    try {
      vio_.Resume(it->T_odom_base, it->id,
                  Eigen::Vector3d(kSmallM * kSmallM, kSmallM * kSmallM, kSmallRad * kSmallRad).asDiagonal(), it->wheels,
                  it->gyro_bias, it->gyro_bias_sigma, it->gyro_scale, it->gyro_scale_sigma);
    } catch (const std::invalid_argument& e) {
      ctx_.log().error("restart {}: {}; going on from the pose graph's newest keyframe", ctx_.restarts(), e.what());
      vio_ = VioEstimator(o);
      break;
    }
    ctx_.log().info(
        "restart {}: going on from its own keyframe {} at ({:.2f}, {:.2f}, {:.2f}) in the odom frame, with the "
        "encoders since, gyro bias {:.5f} rad/s and scale error {:.4f} (of {} kept, newest {}); keyframes from {}",
        ctx_.restarts(), it->id, it->T_odom_base.x, it->T_odom_base.y, it->T_odom_base.theta, it->gyro_bias,
        it->gyro_scale, saved_.size(), saved_.back().id, o.first_keyframe_id);
    saved_.clear();  // the new run keeps its own
    return;
  }
  if (!saved_.empty()) {
    ctx_.log().warn("restart {}: none of its last {} keyframes is in the pose graph; going on from the graph's newest",
                    ctx_.restarts(), saved_.size());
    saved_.clear();
  }
  // What the robot moved after that keyframe, before the earlier run ended, is unknown: at most about a
  // keyframe's spacing (under lockstep nothing moves while no vio runs).
  const double d = o.keyframe_distance_m, a = o.keyframe_angle_rad;
  vio_.Resume(T_odom_base, newest->id(), Eigen::Vector3d(d * d, d * d, a * a).asDiagonal());
  ctx_.log().info(
      "restart {}: going on from keyframe {} at ({:.2f}, {:.2f}, {:.2f}) in the odom frame; keyframes from {}",
      ctx_.restarts(), newest->id(), T_odom_base.x, T_odom_base.y, T_odom_base.theta, o.first_keyframe_id);
}

void VioNode::Release() {
  if (options_.ground_truth) {
    sequencer_.Release(vio_, [this](const OdometryEstimate& o) { pending_odometry_.push_back(o); });
    for (KeyframeData& k : vio_.TakeKeyframes()) pending_keyframes_.push_back(std::move(k));
    FlushGroundTruthPending();
    return;
  }
  sequencer_.Release(vio_, [this](const OdometryEstimate& o) { PublishOdometry(o); });
  for (const KeyframeData& k : vio_.TakeKeyframes()) PublishKeyframe(k);
}

std::optional<pose_graph::Pose2> VioNode::TruthAt(common::TimeNs t) const {
  // The sample at t, or the nearest within 20 ms once something newer has arrived.
  const auto it = truth_.lower_bound(t);
  if (it == truth_.end()) return std::nullopt;
  if (it->first == t) return it->second;
  auto best = it;
  if (it != truth_.begin() && t - std::prev(it)->first < it->first - t) best = std::prev(it);
  if (std::abs(best->first - t) > 20'000'000) return std::nullopt;
  return best->second;
}

void VioNode::FlushGroundTruthPending() {
  while (!pending_odometry_.empty()) {
    OdometryEstimate o = pending_odometry_.front();
    const auto g = TruthAt(o.stamp_ns);
    if (!g) break;
    if (!truth_origin_) truth_origin_ = *g;
    o.pose = truth_origin_->Inverse() * *g;
    o.covariance = Eigen::Matrix3d::Identity() * 1e-8;
    pending_odometry_.pop_front();
    PublishOdometry(o);
  }
  while (!pending_keyframes_.empty()) {
    KeyframeData k = pending_keyframes_.front();
    const auto g = TruthAt(k.stamp_ns);
    if (!g || !truth_origin_) break;
    k.T_odom_base = truth_origin_->Inverse() * *g;
    if (k.has_edge && last_keyframe_truth_) {
      k.delta = pose_graph::Between(*last_keyframe_truth_, k.T_odom_base);
      k.covariance = Eigen::Vector3d(1e-8, 1e-8, 1e-9).asDiagonal();
    }
    last_keyframe_truth_ = k.T_odom_base;
    pending_keyframes_.pop_front();
    PublishKeyframe(k);
  }
  // Keep a few seconds of ground truth.
  while (!truth_.empty() && truth_.rbegin()->first - truth_.begin()->first > 5'000'000'000LL)
    truth_.erase(truth_.begin());
}

void VioNode::PublishOdometry(const OdometryEstimate& o) {
  ralc_msgs::Odometry m;
  m.header().stamp_ns(o.stamp_ns);
  m.header().frame_id("odom");
  m.header().seq(odom_seq_++);
  m.child_frame_id("base");
  ToPose(o.pose, m.pose().pose());
  ToRowMajor(o.covariance, m.pose().covariance());
  m.twist().vx(o.v_m_s);
  m.twist().vy(0.0);
  m.twist().wz(o.w_rad_s);
  odom_pub_->Write(m);
  if (csv_ != nullptr) {
    std::fprintf(csv_, "%lld,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g\n", static_cast<long long>(o.stamp_ns), o.pose.x,
                 o.pose.y, o.pose.theta, o.covariance(0, 0), o.covariance(1, 1), o.covariance(2, 2), o.gyro_bias);
  }
}

void VioNode::PublishKeyframe(const KeyframeData& k) {
  ralc_msgs::Keyframe m;
  m.header().stamp_ns(k.stamp_ns);
  m.header().frame_id("odom");
  m.header().seq(keyframe_seq_++);
  m.keyframe_id(k.id);
  ToPose(k.T_odom_base, m.T_odom_base());
  m.has_odometry_edge(k.has_edge);
  if (k.has_edge) {
    m.odometry_edge().from_id(k.from_id);
    m.odometry_edge().to_id(k.id);
    ToPose(k.delta, m.odometry_edge().delta());
    // In the error's frame, as g2o's EDGE_SE2 and the pose graph's factors.
    ToRowMajor(Eigen::Matrix3d(pose_graph::ErrorFrameCovariance(k.covariance, k.delta.theta).inverse()),
               m.odometry_edge().information());
  }
  m.features().reserve(k.features.size());
  for (const Feature& f : k.features) {
    ralc_msgs::FeatureObservation o;
    o.descriptor_id(f.descriptor_id);
    o.bearing_rad(static_cast<float>(f.bearing_rad));
    o.range_m(static_cast<float>(f.range_m));
    o.response(static_cast<float>(f.response));
    m.features().push_back(o);
  }
  // A keyframe is released once the wheels have passed its frame, a few rows later at most.
  for (const DepthRow& row : depth_rows_) {
    if (row.stamp_ns == k.stamp_ns) m.depth(dds::FromDepthRow(row, "depth"));
  }
  keyframe_pub_->Write(m);
  SaveState(k);
}

void VioNode::SaveState(const KeyframeData& k) {
  if (options_.state_file.empty() || options_.ground_truth || !k.wheels) return;
  saved_.push_back(
      SavedKeyframe{k.id, k.T_odom_base, *k.wheels, k.gyro_bias, k.gyro_bias_sigma, k.gyro_scale, k.gyro_scale_sigma});
  while (saved_.size() > kSavedKeyframes) saved_.pop_front();
  nlohmann::json list = nlohmann::json::array();
  for (const SavedKeyframe& s : saved_) {
    list.push_back({{"keyframe_id", s.id},
                    {"T_odom_base", {s.T_odom_base.x, s.T_odom_base.y, s.T_odom_base.theta}},
                    {"wheels",
                     {{"stamp_ns", s.wheels.stamp_ns},
                      {"left_ticks", s.wheels.left_ticks},
                      {"right_ticks", s.wheels.right_ticks},
                      {"ticks_per_revolution", s.wheels.ticks_per_revolution}}},
                    {"gyro_bias", s.gyro_bias},
                    {"gyro_bias_sigma", s.gyro_bias_sigma},
                    {"gyro_scale", s.gyro_scale},
                    {"gyro_scale_sigma", s.gyro_scale_sigma}});
  }
  try {
    common::ReplaceFile(options_.state_file, nlohmann::json{{"keyframes", list}}.dump() + "\n");
  } catch (const std::exception& e) {
    if (!state_write_failed_) ctx_.log().warn("state_file: {}", e.what());
    state_write_failed_ = true;
  }
}

std::deque<VioNode::SavedKeyframe> VioNode::LoadState() {
  std::deque<SavedKeyframe> out;
  if (options_.state_file.empty()) return out;
  std::ifstream in(options_.state_file);
  if (!in) return out;  // no keyframe before the restart
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const auto& k : j.at("keyframes")) {
      SavedKeyframe s;
      s.id = k.at("keyframe_id").get<std::uint64_t>();
      const auto& p = k.at("T_odom_base");
      s.T_odom_base = pose_graph::Pose2{p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>()};
      const auto& w = k.at("wheels");
      s.wheels = WheelTicksAt{w.at("stamp_ns").get<common::TimeNs>(), w.at("left_ticks").get<double>(),
                              w.at("right_ticks").get<double>(), w.at("ticks_per_revolution").get<std::uint32_t>()};
      s.gyro_bias = k.at("gyro_bias").get<double>();
      s.gyro_bias_sigma = k.at("gyro_bias_sigma").get<double>();
      s.gyro_scale = k.value("gyro_scale", 0.0);  // absent in a state file from before it was estimated
      s.gyro_scale_sigma = k.value("gyro_scale_sigma", 0.0);
      out.push_back(s);
    }
  } catch (const std::exception& e) {
    ctx_.log().error("restart {}: {} does not parse ({}); going on from the pose graph alone", ctx_.restarts(),
                     options_.state_file, e.what());
    out.clear();
  }
  return out;
}

}  // namespace ralc::vio
