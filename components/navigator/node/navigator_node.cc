#include "components/navigator/node/navigator_node.h"

#include <cmath>

#include "components/common/core/topics.h"
#include "components/common/dds/sensor_conversion.h"

namespace ralc::navigator {

namespace topics = common::topics;
using common::config::Range;

const common::config::Schema<NavigatorNodeOptions>& NavigatorNodeOptions::Schema() {
  static const auto schema =
      common::config::Schema<NavigatorNodeOptions>()
          .Nested("navigator", &NavigatorNodeOptions::navigator, NavigatorOptions::Schema(), "planning and control")
          .Field("control_rate_hz", &NavigatorNodeOptions::control_rate_hz, "control/cmd_vel rate (sim time)",
                 Range<double>{1, 200})
          .Field("status_period_s", &NavigatorNodeOptions::status_period_s, "navigation/status at least this often",
                 Range<double>{0.05, 60})
          .Field("depth_mount", &NavigatorNodeOptions::depth_mount, "depth camera in the base frame: [x, y, yaw]")
          .Check([](const NavigatorNodeOptions& o) -> std::optional<common::config::Violation> {
            if (o.depth_mount.size() != 3) return common::config::Violation{"depth_mount", "expected [x, y, yaw]"};
            return std::nullopt;
          });
  return schema;
}

namespace {

ralc_msgs::NavigationState ToMsg(NavState s) {
  switch (s) {
    case NavState::kIdle: return ralc_msgs::NAV_IDLE;
    case NavState::kFollowing: return ralc_msgs::NAV_FOLLOWING;
    case NavState::kRecovering: return ralc_msgs::NAV_FOLLOWING;
    case NavState::kReached: return ralc_msgs::NAV_REACHED;
    case NavState::kFailed: return ralc_msgs::NAV_FAILED;
    case NavState::kCanceled: return ralc_msgs::NAV_CANCELED;
  }
  return ralc_msgs::NAV_IDLE;
}

ralc_msgs::NavigationFailure ToMsg(FailReason r) {
  switch (r) {
    case FailReason::kNone: return ralc_msgs::NAV_FAILURE_NONE;
    case FailReason::kUnreachable: return ralc_msgs::NAV_FAILURE_UNREACHABLE;
    case FailReason::kBlocked: return ralc_msgs::NAV_FAILURE_BLOCKED;
    case FailReason::kTimeout: return ralc_msgs::NAV_FAILURE_TIMEOUT;
    case FailReason::kStuck: return ralc_msgs::NAV_FAILURE_STUCK;
    case FailReason::kSourceSilent: return ralc_msgs::NAV_FAILURE_SOURCE_SILENT;
    case FailReason::kNoMap: return ralc_msgs::NAV_FAILURE_NO_MAP;
    case FailReason::kNoPose: return ralc_msgs::NAV_FAILURE_NO_POSE;
    case FailReason::kEstop: return ralc_msgs::NAV_FAILURE_ESTOP;
  }
  return ralc_msgs::NAV_FAILURE_NONE;
}

}  // namespace

NavigatorNode::NavigatorNode(runtime::NodeContext& ctx, const NavigatorNodeOptions& options)
    : ctx_(ctx), options_(options), navigator_(options.navigator) {
  cmd_pub_ = ctx_.Advertise<ralc_msgs::TwistStamped2D>(topics::kCmdVel);
  status_pub_ = ctx_.Advertise<ralc_msgs::NavigationStatus>(topics::kNavigationStatus);
  goal_sub_ = ctx_.Subscribe<ralc_msgs::ExplorationGoal>(topics::kGoal, [this](const ralc_msgs::ExplorationGoal& m) {
    if (m.goal_id() == goal_id_) return;
    if (m.cancel()) {
      goal_id_ = m.goal_id();
      navigator_.Cancel(ctx_.Now());
      PublishStatus();
      return;
    }
    if (exploration_over_ && m.source() != ralc_msgs::PLANNER_OPERATOR) return;
    const auto& t = m.target();
    if (!std::isfinite(t.x()) || !std::isfinite(t.y()) || !std::isfinite(t.yaw())) return;
    goal_id_ = m.goal_id();
    ++goals_;
    navigator_.SetGoal(m.goal_id(), Pose2{t.x(), t.y(), t.yaw()}, m.tolerance_m(), ctx_.Now());
    PublishStatus();
  });
  state_sub_ = ctx_.Subscribe<ralc_msgs::ExplorationState>(
      topics::kExplorationState, [this](const ralc_msgs::ExplorationState& m) {
        navigator_.Heartbeat(ctx_.Now());
        explorer_seen_ns_ = ctx_.Now();
        explorer_control_ = m.control();
        explorer_control_id_ = m.control_command_id();
        if (m.control() == ralc_msgs::CONTROL_MODE_ESTOP && !navigator_.estopped() &&
            handled_.Add(m.estop_command_id())) {
          // An e-stop this navigator did not handle (it started after it, or missed the command): latched here
          // too. A report from before a clear this navigator handled does not count (it names an e-stop
          // handled here).
          navigator_.Estop("the explorer reports it latched");
          estop_id_ = m.estop_command_id();
          control_id_ = m.estop_command_id();
          control_accepted_ = true;
          control_message_ = "e-stop latched (the explorer reports it)";
          ctx_.log().warn("{}", control_message_);
          PublishStatus();
        }
        if ((m.phase() == ralc_msgs::EXPLORATION_FINISHED || m.phase() == ralc_msgs::EXPLORATION_FAILED) &&
            !exploration_over_) {
          exploration_over_ = true;
          navigator_.Cancel(ctx_.Now());
          PublishStatus();
        }
      });
  map_sub_ = ctx_.Subscribe<ralc_msgs::OccupancyGrid>(topics::kGlobalMap, [this](const ralc_msgs::OccupancyGrid& m) {
    if (const auto g = grid::FromMsg(m)) navigator_.SetMap(*g, ctx_.Now());
  });
  odom_sub_ = ctx_.Subscribe<ralc_msgs::Odometry>(topics::kOdometry, [this](const ralc_msgs::Odometry& m) {
    pose_.OnOdometry(m);
    if (const auto p = pose_.T_map_base()) navigator_.SetPose(*p, ctx_.Now(), pose_.stamp_ns());
  });
  graph_sub_ = ctx_.Subscribe<ralc_msgs::PoseGraph>(topics::kPoseGraph, [this](const ralc_msgs::PoseGraph& m) {
    pose_.OnPoseGraph(m);
    if (const auto p = pose_.T_map_base()) navigator_.SetPose(*p, ctx_.Now(), pose_.stamp_ns());
  });
  depth_sub_ = ctx_.Subscribe<ralc_msgs::DepthScan>(topics::kDepth, [this](const ralc_msgs::DepthScan& m) {
    auto row = dds::ToDepthRow(m);
    if (!row) return;
    DepthScan s;
    static_cast<common::DepthRow&>(s) = std::move(*row);
    s.mount = Pose2{options_.depth_mount[0], options_.depth_mount[1], options_.depth_mount[2]};
    navigator_.SetDepth(s, ctx_.Now());
  });

  command_sub_ = ctx_.Subscribe<ralc_msgs::ControlCommand>(
      topics::kControlCommand, [this](const ralc_msgs::ControlCommand& m) { OnCommand(m); });

  ctx_.AddTimer(1.0 / options_.control_rate_hz, [this] { OnControl(); });
}

void NavigatorNode::OnCommand(const ralc_msgs::ControlCommand& m) {
  const std::string source = m.source().empty() ? "?" : m.source();
  const common::TimeNs now = ctx_.Now();
  switch (m.kind()) {
    case ralc_msgs::CONTROL_ESTOP:
    case ralc_msgs::CONTROL_ESTOP_CLEAR: {
      if (!handled_.Add(m.command_id())) {
        PublishStatus();  // `ralc ctl` repeats a command until it sees it acknowledged
        break;
      }
      const bool engage = m.kind() == ralc_msgs::CONTROL_ESTOP;
      if (engage) {
        if (!navigator_.estopped()) estop_id_ = m.command_id();
        navigator_.Estop("by " + source);
      } else {
        estop_id_ = 0;
        navigator_.ClearEstop("by " + source);
      }
      control_id_ = m.command_id();
      control_accepted_ = true;
      control_message_ = std::string(engage ? "e-stop latched" : "e-stop cleared") + " (by " + source + ")";
      ctx_.log().warn("{}", control_message_);
      PublishStatus();
      break;
    }
    case ralc_msgs::CONTROL_TELEOP: {
      // With an explorer on the domain, the teleop session it handed control to; without, any.
      const bool explorer_alive =
          explorer_seen_ns_ >= 0 &&
          now - explorer_seen_ns_ <= common::SecondsToNs(options_.navigator.heartbeat_timeout_s);
      const bool handed = !explorer_alive || (explorer_control_ == ralc_msgs::CONTROL_MODE_TELEOP &&
                                              explorer_control_id_ == m.command_id());
      if (!handed) break;
      const bool first = handled_.Add(m.command_id());
      const bool ok = navigator_.Teleop(Command{m.twist().vx(), m.twist().wz()}, now);
      if (first || ok != control_accepted_) {
        control_id_ = m.command_id();
        control_accepted_ = ok;
        control_message_ = ok ? "teleoperated by " + source : "teleop refused: the e-stop is latched";
        ctx_.log().info("{}", control_message_);
        PublishStatus();
      }
      break;
    }
    default: break;  // the explorer's
  }
}

NavigatorNode::~NavigatorNode() {
  ctx_.log().info("{} goals: {} reached, {} failed; last: {}", goals_, reached_, failed_, last_status_.message);
}

void NavigatorNode::OnControl() {
  const Command c = navigator_.Step(ctx_.Now());
  ralc_msgs::TwistStamped2D cmd;
  cmd.header().stamp_ns(ctx_.Now());
  cmd.header().frame_id("base");
  cmd.header().seq(cmd_seq_++);
  cmd.twist().vx(c.v);
  cmd.twist().wz(c.w);
  cmd_pub_->Write(cmd);
  const Status& s = navigator_.status();
  const bool changed = s.state != last_status_.state || s.goal_id != last_status_.goal_id ||
                       s.estop != last_status_.estop || s.teleop != last_status_.teleop;
  if (changed || last_status_ns_ < 0 || ctx_.Now() - last_status_ns_ >= common::SecondsToNs(options_.status_period_s)) {
    PublishStatus();
  }
}

void NavigatorNode::PublishStatus() {
  const Status& s = navigator_.status();
  if (s.state != last_status_.state || s.goal_id != last_status_.goal_id) {
    if (s.state == NavState::kReached) ++reached_;
    if (s.state == NavState::kFailed) ++failed_;
    if (s.state == NavState::kFailed || s.state == NavState::kReached || s.state == NavState::kCanceled) {
      ctx_.log().info("goal {}: {}", s.goal_id, s.message);
    }
  }
  ralc_msgs::NavigationStatus m;
  m.header().stamp_ns(ctx_.Now());
  m.header().frame_id("map");
  m.header().seq(status_seq_++);
  m.goal_id(s.goal_id);
  m.state(ToMsg(s.state));
  m.distance_remaining_m(static_cast<float>(s.distance_remaining_m));
  m.consecutive_failures(s.consecutive_failures);
  m.failure(ToMsg(s.reason));
  m.no_path_from_robot(s.no_path_from_robot);
  m.message(s.message);
  m.estop(s.estop);
  m.teleop(s.teleop);
  m.control_command_id(control_id_);
  m.control_accepted(control_accepted_);
  m.control_message(control_message_);
  m.estop_command_id(estop_id_);
  status_pub_->Write(m);
  last_status_ = s;
  last_status_ns_ = ctx_.Now();
}

}  // namespace ralc::navigator
