#include "sim_bridge/probe/sim_probe.h"

#include <cmath>

#include "components/common/core/errors.h"
#include "components/common/core/topics.h"
#include "components/common/runtime/component.h"

namespace ralc::sim {

namespace topics = common::topics;
using common::config::Range;

const common::config::Schema<ProbeOptions>& ProbeOptions::Schema() {
  static const auto schema =
      common::config::Schema<ProbeOptions>()
          .Choice("drive", &ProbeOptions::drive, "scripted command", {"none", "weave", "tour"})
          .Field("plan", &ProbeOptions::plan, "plan the tour runs on (the simulator's)")
          .Field("tour_seed", &ProbeOptions::tour_seed, "the tour's random targets", Range<std::int64_t>{0, 1LL << 62})
          .Field("command_rate_hz", &ProbeOptions::command_rate_hz, "command rate (sim time)",
                 Range<double>{0.1, 1000.0})
          .Field("duration_s", &ProbeOptions::duration_s, "stop at this sim time (0: never)", Range<double>{0.0, 1e9})
          .Field("route", &ProbeOptions::route,
                 "the tour's route, [x0, y0, x1, y1, ...] in the plan's frame, visited in order and repeated "
                 "([]: random targets from tour_seed)")
          .Field("trajectory_csv", &ProbeOptions::trajectory_csv, "write the ground truth here")
          .Check([](const ProbeOptions& o) -> std::optional<common::config::Violation> {
            if (o.route.size() % 2 != 0)
              return common::config::Violation{"route", "expected pairs [x0, y0, x1, y1, ...]"};
            for (const double v : o.route)
              if (!std::isfinite(v)) return common::config::Violation{"route", "coordinates must be finite"};
            return std::nullopt;
          });
  return schema;
}

SimProbeNode::SimProbeNode(runtime::NodeContext& ctx, const ProbeOptions& options) : ctx_(ctx), options_(options) {
  if (!options_.trajectory_csv.empty()) {
    csv_ = std::fopen(options_.trajectory_csv.c_str(), "w");
    if (csv_ == nullptr) throw common::InputError("", "trajectory_csv", "cannot write " + options_.trajectory_csv);
    std::fprintf(csv_, "stamp_ns,x,y,yaw\n");
  }
  if (options_.drive == "tour") {
    plan_ = std::make_unique<FloorPlan>(LoadPlan(options_.plan, DefaultPlansDir()));
  }
  cmd_pub_ = ctx_.Advertise<ralc_msgs::TwistStamped2D>(topics::kCmdVel);
  gt_sub_ = ctx_.Subscribe<ralc_msgs::PoseStamped2D>(topics::kGroundTruth, [this](const ralc_msgs::PoseStamped2D& m) {
    // The run is [0, duration]: what arrives while the process winds down is not part of it.
    if (options_.duration_s > 0 && m.header().stamp_ns() > common::SecondsToNs(options_.duration_s)) return;
    ++gt_;
    pose_ = Pose2{m.pose().x(), m.pose().y(), m.pose().yaw()};
    have_pose_ = true;
    if (csv_ != nullptr) {
      std::fprintf(csv_, "%lld,%.17g,%.17g,%.17g\n", static_cast<long long>(m.header().stamp_ns()), m.pose().x(),
                   m.pose().y(), m.pose().yaw());
    }
  });
  imu_sub_ = ctx_.Subscribe<ralc_msgs::Imu>(topics::kImu, [this](const ralc_msgs::Imu&) { ++imu_; });
  wheel_sub_ =
      ctx_.Subscribe<ralc_msgs::WheelTicks>(topics::kWheel, [this](const ralc_msgs::WheelTicks&) { ++wheel_; });
  depth_sub_ = ctx_.Subscribe<ralc_msgs::DepthScan>(topics::kDepth, [this](const ralc_msgs::DepthScan&) { ++depth_; });
  features_sub_ = ctx_.Subscribe<ralc_msgs::FeatureFrame>(topics::kFeatures, [this](const ralc_msgs::FeatureFrame& f) {
    ++features_;
    observations_ += f.observations().size();
  });
  ctx_.AddTimer(1.0 / options_.command_rate_hz, [this] { OnTimer(); });
}

SimProbeNode::~SimProbeNode() {
  ctx_.log().info("received {} ground truth, {} IMU, {} wheel, {} depth, {} feature frames ({} observations)", gt_,
                  imu_, wheel_, depth_, features_, observations_);
  if (csv_ != nullptr) std::fclose(csv_);
}

void SimProbeNode::OnTimer() {
  if (done_) return;
  const double t = common::NsToSeconds(ctx_.Now());
  if (options_.duration_s > 0 && t >= options_.duration_s) {
    done_ = true;
    ctx_.RequestStop(common::kExitOk, "duration reached");
    return;
  }
  if (options_.drive == "none") return;
  ralc_msgs::TwistStamped2D cmd;
  cmd.header().stamp_ns(ctx_.Now());
  cmd.header().frame_id("base");
  cmd.header().seq(cmd_seq_++);
  if (options_.drive == "tour") {
    if (!have_pose_) return;
    if (tour_ == nullptr) {
      if (options_.route.empty()) {
        tour_ = std::make_unique<Tour>(*plan_, pose_, static_cast<std::uint64_t>(options_.tour_seed));
      } else {
        std::vector<std::pair<double, double>> route;
        for (std::size_t k = 0; k + 1 < options_.route.size(); k += 2)
          route.emplace_back(options_.route[k], options_.route[k + 1]);
        try {
          tour_ = std::make_unique<Tour>(*plan_, pose_, std::move(route));
        } catch (const common::InputError& e) {
          done_ = true;
          ctx_.log().error("{}", e.what());
          ctx_.RequestStop(common::kExitBadInput, e.what());
          return;
        }
      }
    }
    const auto [v, w] = tour_->Command(pose_);
    cmd.twist().vx(v);
    cmd.twist().wz(w);
  } else {
    cmd.twist().vx(0.3);
    cmd.twist().wz(0.6 * std::sin(t / 3.0));
  }
  cmd_pub_->Write(cmd);
}

}  // namespace ralc::sim
