#include "sim_bridge/node/sim_node.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "components/common/core/errors.h"
#include "components/common/core/topics.h"
#include "components/common/runtime/lockstep_client.h"
#include "sim_bridge/node/conversions.h"

namespace ralc::sim {

namespace topics = common::topics;
using Clock = std::chrono::steady_clock;

SimBridgeNode::SimBridgeNode(runtime::NodeContext& ctx, const BridgeOptions& options, const FloorPlan& plan)
    : ctx_(ctx), options_(options), sim_(plan, options.sim) {
  if (!options_.ground_truth_csv.empty()) {
    gt_csv_ = std::fopen(options_.ground_truth_csv.c_str(), options_.ground_truth_append ? "a" : "w");
    if (gt_csv_ == nullptr)
      throw common::InputError("", "ground_truth_csv", "cannot write " + options_.ground_truth_csv);
    std::fseek(gt_csv_, 0, SEEK_END);  // where "a" starts is the implementation's choice
    if (std::ftell(gt_csv_) == 0) std::fprintf(gt_csv_, "stamp_ns,x,y,yaw\n");
  }
  depth_pub_ = ctx_.Advertise<ralc_msgs::DepthScan>(topics::kDepth);
  imu_pub_ = ctx_.Advertise<ralc_msgs::Imu>(topics::kImu);
  wheel_pub_ = ctx_.Advertise<ralc_msgs::WheelTicks>(topics::kWheel);
  features_pub_ = ctx_.Advertise<ralc_msgs::FeatureFrame>(topics::kFeatures);
  gt_pub_ = ctx_.Advertise<ralc_msgs::PoseStamped2D>(topics::kGroundTruth);
  clock_pub_ = ctx_.Advertise<ralc_msgs::SimClock>(topics::kSimClock);
  auto note = [this](const char* topic, std::uint64_t seq) {
    auto& last = inputs_received_[topic];
    last = std::max(last, seq);
  };
  cmd_sub_ =
      ctx_.Subscribe<ralc_msgs::TwistStamped2D>(topics::kCmdVel, [this, note](const ralc_msgs::TwistStamped2D& m) {
        std::lock_guard<std::mutex> lock(mutex_);
        command_ = std::make_pair(m.twist().vx(), m.twist().wz());
        note(topics::kCmdVel.name.data(), m.header().seq());
        cv_.notify_all();
      });
  teleport_sub_ =
      ctx_.Subscribe<ralc_msgs::SimTeleport>(topics::kTeleport, [this, note](const ralc_msgs::SimTeleport& m) {
        std::lock_guard<std::mutex> lock(mutex_);
        teleports_.push_back(m.to_dock() ? sim_.dock() : FromMsg(m.pose()));
        note(topics::kTeleport.name.data(), m.header().seq());
        cv_.notify_all();
      });
  obstacle_sub_ =
      ctx_.Subscribe<ralc_msgs::SimObstacle>(topics::kObstacles, [this, note](const ralc_msgs::SimObstacle& m) {
        std::lock_guard<std::mutex> lock(mutex_);
        obstacle_requests_.push_back({m.action(), m.id(), FromMsg(m.pose()), m.half_width_m(), m.half_height_m()});
        note(topics::kObstacles.name.data(), m.header().seq());
        cv_.notify_all();
      });
  if (options_.lockstep.enabled) {
    ack_sub_ = ctx_.Subscribe<ralc_msgs::LockstepAck>(topics::kLockstepAck, [this](const ralc_msgs::LockstepAck& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      Ack& a = acks_[m.component_name()];
      a.tick = std::max(a.tick, m.tick());
      for (const auto& w : m.published()) {
        if (w.none()) {
          a.advertised.insert(w.topic());
        } else {
          a.advertised.erase(w.topic());
          a.published[w.topic()] = w.last_seq();
        }
      }
      // Watermarks are one seq per topic: two publishers on a topic would make a receiver deliver one's
      // messages early (docs/lockstep.md). Said once per topic.
      for (const auto& [other, b] : acks_) {
        if (other == m.component_name()) continue;
        for (const auto& w : m.published()) {
          const bool both = b.published.count(w.topic()) != 0 || b.advertised.count(w.topic()) != 0;
          if (both && shared_topics_warned_.insert(w.topic()).second) {
            ctx_.log().warn("lockstep: {} and {} both publish {}: its messages may reach receivers a tick early", other,
                            m.component_name(), w.topic());
          }
        }
      }
      cv_.notify_all();
    });
  }
  const Pose2 dock = sim_.dock();
  ctx_.log().info("plan {} ({:.1f} m^2 free, {} landmarks), dock ({:.2f}, {:.2f}, {:.2f}), {}", plan.name,
                  plan.FreeArea_m2(), sim_.landmarks().size(), dock.x, dock.y, dock.yaw,
                  options_.lockstep.enabled ? "lockstep" : "free running");
  thread_ = std::thread([this] { Loop(); });
}

SimBridgeNode::~SimBridgeNode() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
  const double wall_s = std::chrono::duration<double>(loop_wall_).count();
  if (gt_csv_ != nullptr) std::fclose(gt_csv_);
  if (!options_.report_json.empty()) {
    const Pose2 dock = sim_.dock();
    const nlohmann::json report = {{"plan", options_.plan},
                                   {"seed", options_.sim.seed},
                                   {"sim_time_s", common::NsToSeconds(sim_.now_ns())},
                                   {"start_time_s", common::NsToSeconds(sim_.start_ns())},
                                   {"wall_s", wall_s},
                                   {"ticks", ticks_run_},
                                   {"collisions", sim_.world().collisions()},
                                   {"dock", {dock.x, dock.y, dock.yaw}}};
    std::ofstream out(options_.report_json);
    out << report.dump(1) << "\n";
    if (!out) ctx_.log().warn("cannot write {}", options_.report_json);
  }
  if (ticks_run_ > 0) {
    ctx_.log().info(
        "ran {} ticks ({:.1f} s sim) in {:.2f} s wall: {:.0f} us per tick, of which {:.0f} us waiting for "
        "lockstep acks",
        ticks_run_, common::NsToSeconds(sim_.now_ns() - sim_.start_ns()), wall_s, 1e6 * wall_s / ticks_run_,
        1e6 * std::chrono::duration<double>(ack_wait_).count() / ticks_run_);
  }
}

void SimBridgeNode::ApplyInputs() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (command_) sim_.Command(command_->first, command_->second);
  command_.reset();
  for (const Pose2& p : teleports_) {
    if (!sim_.world().Teleport(p)) ctx_.log().warn("teleport to ({:.2f}, {:.2f}) refused: blocked", p.x, p.y);
  }
  teleports_.clear();
  auto& ids = obstacle_ids_;  // requester ids -> the world's obstacle ids
  for (const auto& r : obstacle_requests_) {
    if (r.action == ralc_msgs::OBSTACLE_ADD) {
      if (ids.count(r.id) != 0) sim_.world().RemoveObstacle(ids[r.id]);
      try {
        ids[r.id] = sim_.world().AddObstacle(r.pose.x, r.pose.y, r.half_w, r.half_h, r.pose.yaw);
      } catch (const std::invalid_argument& e) {
        ids.erase(r.id);
        ctx_.Rejected(topics::kObstacles.name, e.what());
      }
    } else if (r.action == ralc_msgs::OBSTACLE_REMOVE) {
      if (ids.count(r.id) != 0) sim_.world().RemoveObstacle(ids[r.id]);
      ids.erase(r.id);
    } else {
      for (const auto& [req, id] : ids) sim_.world().RemoveObstacle(id);
      ids.clear();
    }
  }
  obstacle_requests_.clear();
}

void SimBridgeNode::Publish(const TickOutput& out) {
  auto seq = [this](const char* topic) { return seq_[topic]++; };
  for (const auto& d : out.imu) imu_pub_->Write(ToMsg(d, seq(topics::kImu.name.data())));
  for (const auto& d : out.wheels) wheel_pub_->Write(ToMsg(d, seq(topics::kWheel.name.data())));
  for (const auto& d : out.depth) depth_pub_->Write(ToMsg(d, seq(topics::kDepth.name.data())));
  for (const auto& d : out.features) features_pub_->Write(ToMsg(d, seq(topics::kFeatures.name.data())));
  for (const auto& d : out.ground_truth) gt_pub_->Write(ToMsg(d, seq(topics::kGroundTruth.name.data())));
  if (gt_csv_ != nullptr) {
    for (const auto& d : out.ground_truth) {
      std::fprintf(gt_csv_, "%lld,%.17g,%.17g,%.17g\n", static_cast<long long>(d.stamp_ns), d.pose.x, d.pose.y,
                   d.pose.yaw);
    }
  }
}

void SimBridgeNode::PublishClock(std::uint64_t tick, common::TimeNs t) {
  ralc_msgs::SimClock c;
  c.sim_time_ns(t);
  c.tick(tick);
  c.lockstep(options_.lockstep.enabled);
  c.real_time_factor(options_.real_time_factor);
  // What the simulator published up to this tick, and what the components published up to their last
  // acks (each lockstep component processes all of it, in one order, before its timers of this tick).
  // Topics advertised with nothing sent yet are named too (`none`): what arrives on them is held.
  std::map<std::string, std::uint64_t> marks;
  std::set<std::string> advertised;
  for (const auto& [topic, next] : seq_) marks[topic] = next - 1;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [name, a] : acks_) {
      for (const auto& [topic, seq] : a.published) marks[topic] = std::max(marks[topic], seq);
      advertised.insert(a.advertised.begin(), a.advertised.end());
    }
  }
  c.watermarks(runtime::Watermarks(marks, advertised));
  clock_pub_->Write(c);
}

bool SimBridgeNode::AllAcked(std::uint64_t tick) const { return MissingAcks(tick).empty(); }

std::vector<std::string> SimBridgeNode::MissingAcks(std::uint64_t tick) const {
  std::vector<std::string> missing;
  for (const auto& name : options_.lockstep.components) {
    auto it = acks_.find(name);
    bool ok = it != acks_.end() && it->second.tick >= tick;
    // What the component published before acknowledging must have arrived too (commands for next tick).
    if (ok) {
      for (const auto& [topic, seq] : it->second.published) {
        auto in = inputs_received_.find(topic);
        const bool read_here =
            topic == topics::kCmdVel.name || topic == topics::kTeleport.name || topic == topics::kObstacles.name;
        if (read_here && (in == inputs_received_.end() || in->second < seq)) ok = false;
      }
    }
    if (!ok) missing.push_back(name);
  }
  return missing;
}

void SimBridgeNode::WaitForAcks(std::uint64_t tick, common::TimeNs t) {
  const auto started = Clock::now();
  auto last_warn = started;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_ && !AllAcked(tick)) {
    // Re-announce the tick now and then: a component that joins late (or missed it) still gets it.
    if (cv_.wait_for(lock, std::chrono::milliseconds(200), [&] { return stop_ || AllAcked(tick); })) break;
    lock.unlock();
    PublishClock(tick, t);
    lock.lock();
    if (Clock::now() - last_warn > std::chrono::duration<double>(options_.lockstep.warn_after_s)) {
      std::string names;
      for (const auto& n : MissingAcks(tick)) names += (names.empty() ? "" : ", ") + n;
      ctx_.log().warn("lockstep: tick {} waiting {:.1f} s for {}", tick,
                      std::chrono::duration<double>(Clock::now() - started).count(), names);
      ctx_.SetHealth(common::Severity::kWarn, "lockstep waiting for " + names);
      last_warn = Clock::now();
    }
  }
  if (last_warn != started) ctx_.SetHealth(common::Severity::kOk, "");
}

void SimBridgeNode::Loop() {
  const bool lockstep = options_.lockstep.enabled;
  // Tick 0 (the start time, 0 but for a resumed run) starts the run: under lockstep every component
  // acknowledges it first.
  PublishClock(0, sim_.start_ns());
  if (lockstep) WaitForAcks(0, sim_.start_ns());
  const auto wall0 = Clock::now();
  auto report = wall0;
  while (true) {
    loop_wall_ = Clock::now() - wall0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
    }
    ApplyInputs();
    const TickOutput out = sim_.Tick();
    if (sim_.world().collisions() > collisions_logged_) {
      collisions_logged_ = sim_.world().collisions();
      const Pose2 p = sim_.world().RobotPose();
      const auto [cx, cy] = sim_.world().LastContactPoint();
      const double c = std::cos(p.yaw), s = std::sin(p.yaw);
      ctx_.log().warn(
          "collision {} at sim t = {:.2f} s: robot at ({:.2f}, {:.2f}, yaw {:.2f}), v {:.2f} m/s, w {:.2f} rad/s; "
          "contact at ({:.3f}, {:.3f}), ({:.3f}, {:.3f}) in the robot's frame",
          collisions_logged_, common::NsToSeconds(out.sim_time_ns), p.x, p.y, p.yaw, sim_.world().LinearSpeed(),
          sim_.world().AngularSpeed(), cx, cy, c * (cx - p.x) + s * (cy - p.y), -s * (cx - p.x) + c * (cy - p.y));
    }
    Publish(out);
    PublishClock(out.tick, out.sim_time_ns);
    const double sim_s = common::NsToSeconds(out.sim_time_ns - sim_.start_ns());  // since the start
    ++ticks_run_;
    if (lockstep) {
      const auto before = Clock::now();
      WaitForAcks(out.tick, out.sim_time_ns);
      ack_wait_ += Clock::now() - before;
    } else if (options_.real_time_factor > 0) {
      const auto target = wall0 + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(sim_s / options_.real_time_factor));
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_until(lock, target, [&] { return stop_; });
    }
    if (Clock::now() - report > std::chrono::seconds(10)) {
      const double wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
      ctx_.log().info("sim t = {:.1f} s, real-time factor {:.1f}, {} collisions", common::NsToSeconds(out.sim_time_ns),
                      sim_s / wall_s, sim_.world().collisions());
      report = Clock::now();
    }
    if (options_.max_sim_time_s > 0 && sim_s >= options_.max_sim_time_s) {
      const double wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
      ctx_.log().info("max sim time reached: {:.1f} s simulated in {:.2f} s wall ({:.1f}x), {} collisions", sim_s,
                      wall_s, sim_s / std::max(wall_s, 1e-9), sim_.world().collisions());
      ctx_.RequestStop(common::kExitOk, "max sim time reached");
      return;
    }
  }
}

}  // namespace ralc::sim
