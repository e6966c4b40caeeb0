#include "components/explorer/node/explorer_node.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "components/checkpointer/proto/pose_codec.h"
#include "components/common/core/errors.h"
#include "components/common/core/topics.h"

namespace ralc::explorer {

namespace topics = common::topics;

const common::config::Schema<ExplorerNodeOptions>& ExplorerNodeOptions::Schema() {
  static const auto schema =
      common::config::Schema<ExplorerNodeOptions>()
          .Nested("explorer", &ExplorerNodeOptions::explorer, ExplorerOptions::Schema(), "the flow chart")
          .Field("exit_when_done", &ExplorerNodeOptions::exit_when_done,
                 "end the process when the exploration finished (exit 0) or failed (exit 1)")
          .Field("report_json", &ExplorerNodeOptions::report_json, "write the outcome here when the process ends")
          .Choice("return_by", &ExplorerNodeOptions::return_by,
                  "how a recovery's return by hand is done: the simulator's teleport, or an operator",
                  {"teleport", "operator"});
  return schema;
}

namespace {

ralc_msgs::ExplorationPhase ToMsg(Phase p) {
  switch (p) {
    case Phase::kWaiting: return ralc_msgs::EXPLORATION_IDLE;
    case Phase::kExploring: return ralc_msgs::EXPLORATION_REGION_DISCOVERY;
    case Phase::kRefinement: return ralc_msgs::EXPLORATION_REGION_REFINEMENT;
    case Phase::kStabilizing: return ralc_msgs::EXPLORATION_GLOBAL_STABILIZATION;
    case Phase::kRecovering: return ralc_msgs::EXPLORATION_RECOVERY;
    case Phase::kReturning: return ralc_msgs::EXPLORATION_RETURNING;
    case Phase::kFinished: return ralc_msgs::EXPLORATION_FINISHED;
    case Phase::kFailed: return ralc_msgs::EXPLORATION_FAILED;
  }
  return ralc_msgs::EXPLORATION_IDLE;
}

ralc_msgs::PlannerKind ToMsg(Planner p) {
  switch (p) {
    case Planner::kNone: return ralc_msgs::PLANNER_NONE;
    case Planner::kFrontier: return ralc_msgs::PLANNER_FRONTIER;
    case Planner::kAlc: return ralc_msgs::PLANNER_ALC;
    case Planner::kPgs: return ralc_msgs::PLANNER_PGS;
    case Planner::kOperator: return ralc_msgs::PLANNER_OPERATOR;
  }
  return ralc_msgs::PLANNER_NONE;
}

ralc_msgs::ControlMode ToMsg(ControlMode m) {
  switch (m) {
    case ControlMode::kAuto: return ralc_msgs::CONTROL_MODE_AUTO;
    case ControlMode::kPaused: return ralc_msgs::CONTROL_MODE_PAUSED;
    case ControlMode::kGoto: return ralc_msgs::CONTROL_MODE_GOTO;
    case ControlMode::kTeleop: return ralc_msgs::CONTROL_MODE_TELEOP;
    case ControlMode::kEstop: return ralc_msgs::CONTROL_MODE_ESTOP;
  }
  return ralc_msgs::CONTROL_MODE_AUTO;
}

std::optional<ControlRequest::Kind> FromMsg(ralc_msgs::ControlKind k) {
  using Kind = ControlRequest::Kind;
  switch (k) {
    case ralc_msgs::CONTROL_PAUSE: return Kind::kPause;
    case ralc_msgs::CONTROL_RESUME: return Kind::kResume;
    case ralc_msgs::CONTROL_DOCK: return Kind::kDock;
    case ralc_msgs::CONTROL_GOTO: return Kind::kGoto;
    case ralc_msgs::CONTROL_ESTOP: return Kind::kEstop;
    case ralc_msgs::CONTROL_ESTOP_CLEAR: return Kind::kEstopClear;
    case ralc_msgs::CONTROL_TELEOP: return Kind::kTeleop;
  }
  return std::nullopt;
}

PlannerProposal FromMsg(const ralc_msgs::PlannerProposal& m) {
  PlannerProposal p;
  p.cycle = m.cycle();
  p.region_id = m.region_id();
  p.valid = m.valid();
  p.done = m.done();
  p.target = Pose2{m.target().x(), m.target().y(), m.target().yaw()};
  p.utility = m.utility();
  p.reason = m.reason();
  return p;
}

}  // namespace

ExplorerNode::ExplorerNode(runtime::NodeContext& ctx, const ExplorerNodeOptions& options)
    : ctx_(ctx), options_(options), explorer_(options.explorer) {
  goal_pub_ = ctx_.Advertise<ralc_msgs::ExplorationGoal>(topics::kGoal);
  state_pub_ = ctx_.Advertise<ralc_msgs::ExplorationState>(topics::kExplorationState);
  proposal_sub_ = ctx_.Subscribe<ralc_msgs::PlannerProposal>(topics::kFrontierProposals,
                                                             [this](const ralc_msgs::PlannerProposal& m) {
                                                               if (m.planner() == ralc_msgs::PLANNER_FRONTIER)
                                                                 explorer_.OnProposal(FromMsg(m));
                                                             });
  if (options_.explorer.alc()) {
    alc_sub_ = ctx_.Subscribe<ralc_msgs::PlannerProposal>(
        topics::kAlcProposals, [this](const ralc_msgs::PlannerProposal& m) { explorer_.OnAlcProposal(FromMsg(m)); });
    pgs_sub_ = ctx_.Subscribe<ralc_msgs::PlannerProposal>(
        topics::kPgsProposals, [this](const ralc_msgs::PlannerProposal& m) { explorer_.OnPgsProposal(FromMsg(m)); });
  }
  if (options_.explorer.regions()) {
    regions_sub_ = ctx_.Subscribe<ralc_msgs::RegionArray>(topics::kRegions, [this](const ralc_msgs::RegionArray& m) {
      explorer_.SetActiveRegion(m.active_region_id());
      if (!taking_over_) return;
      completed_by_manager_.clear();
      for (const auto& r : m.regions()) {
        if (r.phase() == ralc_msgs::REGION_COMPLETED) completed_by_manager_.push_back(r.id());
      }
      std::sort(completed_by_manager_.begin(), completed_by_manager_.end());  // ids grow with opening order
    });
    // The explorer's section of a checkpoint: its progress (completed regions, dock) and counters.
    snapshots_ = std::make_unique<checkpointer::SnapshotResponder>(
        ctx_, "explorer",
        [this] {
          const State& st = explorer_.state();
          const Progress p = explorer_.progress();
          checkpoint::ExplorerState s;
          s.set_method(options_.explorer.method);
          s.set_cycle(st.cycle);
          s.set_regions_completed(st.completed_regions);
          for (const auto id : p.completed_ids) s.add_completed_region_ids(id);
          for (const auto g : p.region_tour_goals) s.add_region_tour_goals(g);
          if (p.dock) checkpoint::PutPose(*p.dock, s.mutable_dock());
          auto& c = *s.mutable_counters();
          c["elapsed_s"] = st.elapsed_s;
          c["goals_sent"] = st.goals_sent;
          c["goals_reached"] = st.goals_reached;
          c["goals_failed"] = st.goals_failed;
          c["alc_goals"] = st.alc_goals;
          c["pgs_goals"] = st.pgs_goals;
          return s.SerializeAsString();
        },
        [this](const std::string& bytes, const ralc_msgs::SnapshotRequest&) {
          checkpoint::ExplorerState s;
          if (!s.ParseFromString(bytes)) throw std::invalid_argument("the explorer's state does not parse");
          if (s.method() != options_.explorer.method) {
            throw std::invalid_argument("a checkpoint of method " + s.method() + ", this explorer runs " +
                                        options_.explorer.method);
          }
          Progress p;
          p.completed_ids.assign(s.completed_region_ids().begin(), s.completed_region_ids().end());
          p.region_tour_goals.assign(s.region_tour_goals().begin(), s.region_tour_goals().end());
          if (s.has_dock()) p.dock = checkpoint::GetPose(s.dock());
          explorer_.RestoreProgress(p, "restored from the checkpoint after region " +
                                           std::to_string(p.completed_ids.empty() ? 0 : p.completed_ids.back()));
          ctx_.log().info("cycle {}: {}", explorer_.state().cycle, explorer_.state().message);
          PublishState();
        });
    if (options_.return_by == "teleport") teleport_pub_ = ctx_.Advertise<ralc_msgs::SimTeleport>(topics::kTeleport);
    recover_pub_ = ctx_.Advertise<ralc_msgs::CheckpointRecover>(topics::kCheckpointRecover);
    checkpoint_sub_ = ctx_.Subscribe<ralc_msgs::CheckpointEvent>(
        topics::kCheckpointEvents, [this](const ralc_msgs::CheckpointEvent& m) {
          if (m.kind() == ralc_msgs::CHECKPOINT_RESTORE_FAILED) {
            explorer_.OnRestoreFailed(static_cast<std::uint32_t>(m.request_id()), m.message());
          } else if (m.kind() == ralc_msgs::CHECKPOINT_RESTORED) {
            ctx_.log().info("checkpoint of region {} restored ({})", m.region_id(), m.path());
          }
        });
  }
  nav_sub_ = ctx_.Subscribe<ralc_msgs::NavigationStatus>(
      topics::kNavigationStatus, [this](const ralc_msgs::NavigationStatus& m) {
        NavOutcome o = NavOutcome::kActive;
        if (m.state() == ralc_msgs::NAV_REACHED) o = NavOutcome::kReached;
        if (m.state() == ralc_msgs::NAV_FAILED) o = NavOutcome::kFailed;
        if (m.state() == ralc_msgs::NAV_CANCELED) o = NavOutcome::kCanceled;
        explorer_.OnNavigation({m.goal_id(), o, m.message(), m.no_path_from_robot()});
        if (m.estop() && explorer_.state().control != ControlMode::kEstop && handled_.Add(m.estop_command_id())) {
          // The navigator latched an e-stop this explorer did not handle (it started after it, or missed the
          // command): latched here too. A report from before a clear this explorer handled does not count
          // (it names an e-stop handled here).
          ControlRequest r;
          r.id = m.estop_command_id();
          r.kind = ControlRequest::Kind::kEstop;
          r.source = "the navigator's latched e-stop";
          const auto reply = explorer_.Control(r);
          ctx_.log().warn("{}", reply.message);
          if (reply.goal) PublishGoal(*reply.goal);
          PublishState();
        } else if (!m.estop() && explorer_.state().control == ControlMode::kEstop && m.control_command_id() != 0 &&
                   handled_.Add(m.control_command_id())) {
          // The navigator cleared its e-stop with a command this explorer did not get (an id the navigator acts
          // on with the e-stop off can only be a clear: it refuses teleop while latched, and its adopted
          // e-stops carry this explorer's ids): cleared here too, paused. The navigator never follows the
          // explorer's clears: the side that holds the robot releases it on an operator's command only.
          ControlRequest r;
          r.id = m.control_command_id();
          r.kind = ControlRequest::Kind::kEstopClear;
          r.source = "the navigator's clear";
          ctx_.log().warn("{}", explorer_.Control(r).message);
          PublishState();
        }
      });
  control_sub_ = ctx_.Subscribe<ralc_msgs::ControlCommand>(
      topics::kControlCommand, [this](const ralc_msgs::ControlCommand& m) { OnControl(m); });
  map_sub_ = ctx_.Subscribe<ralc_msgs::OccupancyGrid>(topics::kGlobalMap, [this](const ralc_msgs::OccupancyGrid& m) {
    std::size_t known = 0;
    for (const auto v : m.data()) known += v >= 0 ? 1 : 0;
    explored_m2_ = known * static_cast<double>(m.resolution_m()) * m.resolution_m();
    explorer_.SetMapReceived(ctx_.Now());
  });
  odom_sub_ = ctx_.Subscribe<ralc_msgs::Odometry>(topics::kOdometry, [this](const ralc_msgs::Odometry& m) {
    pose_.OnOdometry(m);
    if (const auto p = pose_.T_map_base()) {
      // Distance from odometry alone (a pose graph correction is no travel).
      const Pose2 o{m.pose().pose().x(), m.pose().pose().y(), m.pose().pose().yaw()};
      if (last_pose_) distance_m_ += std::hypot(o.x - last_pose_->x, o.y - last_pose_->y);
      last_pose_ = o;
      explorer_.SetPose(*p, m.header().stamp_ns());
    }
  });
  // A restarted explorer (docs/faults.md) takes over the running exploration from the latched pose graph
  // (the dock: the map's first keyframe, where the exploration began) and regions (those completed).
  taking_over_ = ctx_.restarts() > 0;
  graph_sub_ = ctx_.Subscribe<ralc_msgs::PoseGraph>(topics::kPoseGraph, [this](const ralc_msgs::PoseGraph& m) {
    pose_.OnPoseGraph(m);
    if (!taking_over_ || m.nodes().empty()) return;
    const ralc_msgs::PoseGraphNode* first = &m.nodes()[0];
    for (const auto& n : m.nodes()) {
      if (n.is_fixed() || n.id() < first->id()) first = &n;
      if (n.is_fixed()) break;
    }
    origin_ = Pose2{first->T_map_base().x(), first->T_map_base().y(), first->T_map_base().yaw()};
  });
  ctx_.AddTimer(options_.explorer.cycle_period_s, [this] { OnCycle(); });
}

ExplorerNode::~ExplorerNode() {
  const State& s = explorer_.state();
  ctx_.log().info("{} after {} cycles ({:.1f} s): {} goals sent, {} reached, {} failed; {:.1f} m travelled",
                  ToString(s.phase), s.cycle, s.elapsed_s, s.goals_sent, s.goals_reached, s.goals_failed, distance_m_);
  if (options_.report_json.empty()) return;
  const nlohmann::json report = {{"phase", ToString(s.phase)},
                                 {"finished", s.finished},
                                 {"returned_to_dock", s.returned_to_dock},
                                 {"reason", s.phase == Phase::kFinished || s.phase == Phase::kFailed
                                                ? final_message_
                                                : std::string("stopped while ") + ToString(s.phase)},
                                 {"cycles", s.cycle},
                                 {"elapsed_s", s.elapsed_s},
                                 {"goals_sent", s.goals_sent},
                                 {"goals_reached", s.goals_reached},
                                 {"goals_failed", s.goals_failed},
                                 {"method", options_.explorer.method},
                                 {"regions_completed", s.completed_regions},
                                 {"alc_goals", s.alc_goals},
                                 {"pgs_goals", s.pgs_goals},
                                 {"region_tour_goals", s.region_tour_goals},
                                 {"global_tour_goals", s.global_tour_goals},
                                 {"recoveries", s.recoveries},
                                 {"explored_area_m2", explored_m2_},
                                 {"odometry_distance_m", distance_m_},
                                 {"timeline_columns", {"t_s", "explored_area_m2", "distance_m"}},
                                 {"timeline", timeline_}};
  std::ofstream out(options_.report_json);
  out << report.dump(1) << "\n";
  if (!out) ctx_.log().warn("cannot write {}", options_.report_json);
}

double ExplorerNode::WallSinceFirstCycle() {
  const common::TimeNs now = wall_.Now();
  if (!first_cycle_wall_) first_cycle_wall_ = now;
  return common::NsToSeconds(now - *first_cycle_wall_);
}

void ExplorerNode::OnCycle() {
  const State& s = explorer_.state();
  if (s.phase == Phase::kFinished || s.phase == Phase::kFailed) {
    // Keep publishing the final state (the navigator stops on it) for two cycles, then end. An operator
    // goal after the end is followed to its outcome.
    if (s.control != ControlMode::kAuto) explorer_.Cycle(ctx_.Now());
    PublishState();
    if (options_.exit_when_done && ++done_cycles_ == 2) {
      ctx_.RequestStop(s.phase == Phase::kFinished ? common::kExitOk : common::kExitFailure, final_message_);
    }
    return;
  }
  const auto goal = explorer_.Cycle(ctx_.Now(), WallSinceFirstCycle());
  if (taking_over_ && s.phase != Phase::kWaiting) TakeOver();
  CarryOutRecovery();
  if (goal) PublishGoal(*goal);
  if (!s.message.empty()) {
    if (s.phase != last_phase_ || goal || s.active_region != last_region_) {
      ctx_.log().info("cycle {}: {}", s.cycle, s.message);
    }
    if (s.phase == Phase::kFinished || s.phase == Phase::kFailed) final_message_ = s.message;
  }
  last_phase_ = s.phase;
  last_region_ = s.active_region;
  PublishState();
}

void ExplorerNode::TakeOver() {
  taking_over_ = false;
  Progress p;
  p.completed_ids = completed_by_manager_;
  p.dock = origin_;
  explorer_.TakeOver(p);
  ctx_.log().warn("restart {}: {}; dock {}", ctx_.restarts(), explorer_.state().message,
                  origin_ ? "at the map's first keyframe" : "where the robot is (no pose graph yet)");
}

void ExplorerNode::PublishGoal(const Goal& goal) {
  ralc_msgs::ExplorationGoal g;
  g.header().stamp_ns(ctx_.Now());
  g.header().frame_id("map");
  g.header().seq(goal_seq_++);
  g.goal_id(goal.id);
  g.source(ToMsg(goal.source));
  g.target().x(goal.target.x);
  g.target().y(goal.target.y);
  g.target().yaw(goal.target.theta);
  g.tolerance_m(static_cast<float>(goal.tolerance_m));
  g.cancel(goal.cancel);
  goal_pub_->Write(g);
}

void ExplorerNode::OnControl(const ralc_msgs::ControlCommand& m) {
  const auto kind = FromMsg(m.kind());
  if (!kind) return;
  // Each command id is acted on once. `ralc ctl` repeats a command until it sees it acknowledged (the
  // state is published again for it). A teleop session streams one id at 20 Hz: its first message takes
  // control (or is refused), the rest repeat it, and once another command took control back that
  // session's messages change nothing (the tool starts a new session on the operator's next key).
  const bool teleop = *kind == ControlRequest::Kind::kTeleop;
  if (!handled_.Add(m.command_id())) {
    if (!teleop) PublishState();
    return;
  }
  ControlRequest r;
  r.id = m.command_id();
  r.kind = *kind;
  r.target = Pose2{m.target().x(), m.target().y(), m.target().yaw()};
  r.use_yaw = m.use_yaw();
  r.source = m.source();
  const auto reply = explorer_.Control(r);
  ctx_.log().info("control {} from {}: {}", m.command_id(), m.source().empty() ? "?" : m.source(), reply.message);
  if (reply.goal) PublishGoal(*reply.goal);
  PublishState();
}

// The recovery's requests (Explorer::State): the return by hand and the restore, each once.
void ExplorerNode::CarryOutRecovery() {
  const State& s = explorer_.state();
  if (s.return_requests > returns_done_) {
    returns_done_ = s.return_requests;
    if (teleport_pub_) {
      ralc_msgs::SimTeleport t;
      t.header().stamp_ns(ctx_.Now());
      t.header().seq(teleport_seq_++);
      t.to_dock(true);
      teleport_pub_->Write(t);
      ctx_.log().warn("recovery: the robot is returned to the dock by the simulator's teleport");
    } else {
      ctx_.log().warn("recovery: please carry the robot back to the dock (restoring in {} cycles)",
                      options_.explorer.return_wait_cycles);
    }
  }
  if (s.restore_requests > restores_asked_ && recover_pub_) {
    restores_asked_ = s.restore_requests;
    ralc_msgs::CheckpointRecover r;
    r.header().stamp_ns(ctx_.Now());
    r.header().frame_id("map");
    r.header().seq(recover_seq_++);
    r.request_id(s.restore_requests);
    // Where the robot is: carried back, exactly at the dock (the simulator's teleport puts it where it
    // started); driven back, where the map had it when it arrived (within the dock tolerance).
    const auto here = pose_.T_map_base();
    const auto odom = pose_.T_odom_base();
    const auto& dock = explorer_.dock();
    if (odom && (s.returned_by_hand ? dock.has_value() : here.has_value())) {
      const Pose2 at = s.returned_by_hand ? *dock : *here;
      r.robot().known(true);
      r.robot().T_map_base().x(at.x);
      r.robot().T_map_base().y(at.y);
      r.robot().T_map_base().yaw(at.theta);
      r.robot().T_odom_base().x(odom->x);
      r.robot().T_odom_base().y(odom->y);
      r.robot().T_odom_base().yaw(odom->theta);
      r.robot().sigma_m(s.returned_by_hand ? 0.05 : 0.15);
      r.robot().sigma_rad(s.returned_by_hand ? 0.05 : 0.15);
    }
    recover_pub_->Write(r);
    ctx_.log().warn("recovery {}: asked the checkpointer for the latest checkpoint", s.restore_requests);
  }
}

void ExplorerNode::PublishState() {
  const State& s = explorer_.state();
  ralc_msgs::ExplorationState m;
  m.header().stamp_ns(ctx_.Now());
  m.header().frame_id("map");
  m.header().seq(state_seq_++);
  m.phase(ToMsg(s.phase));
  m.active_planner(ToMsg(s.active_planner));
  m.active_region_id(s.active_region);
  m.completed_regions(s.completed_regions);
  m.current_goal_id(s.goal_id);
  m.cycle(s.cycle);
  m.explored_area_m2(explored_m2_);
  m.distance_travelled_m(distance_m_);
  m.elapsed_s(s.elapsed_s);
  m.message(s.message);
  m.control(ToMsg(s.control));
  m.control_command_id(s.control_id);
  m.control_accepted(s.control_accepted);
  m.control_message(s.control_message);
  m.estop_command_id(s.estop_id);
  state_pub_->Write(m);
  constexpr double kTimelinePeriodS = 5.0;
  if (s.elapsed_s >= next_timeline_s_) {
    timeline_.push_back({s.elapsed_s, explored_m2_, distance_m_});
    next_timeline_s_ = s.elapsed_s + kTimelinePeriodS;
  }
}

}  // namespace ralc::explorer
