// `ralc explore`: the whole stack as separate processes on a plan — sim_bridge, vio, sensing,
// pose_graph, mapper, frontier_planner, navigator, explorer, and a second mapper placing the same
// submaps at ground-truth poses (the reference map) — started through the launcher, with live progress
// from exploration/state; at the end `--out DIR` holds the run files (docs/evaluation.md), map.pgm/yaml
// for Nav2, map.png with the trajectory and metrics.json.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "components/checkpointer/core/checkpoint_file.h"
#include "components/cli/commands.h"
#include "components/cli/json_file.h"
#include "components/common/core/errors.h"
#include "components/common/core/process_info.h"
#include "components/common/core/signals.h"
#include "components/common/core/topics.h"
#include "components/common/dds/participant.h"
#include "components/common/dds/pubsub.h"
#include "components/evaluation/core/run.h"
#include "components/launch/core/launcher.h"
#include "components/launch/node/dds_heartbeats.h"
#include "components/security/core/security.h"
#include "sim_bridge/core/floor_plan.h"

namespace ralc::cli {
namespace {

namespace fs = std::filesystem;
namespace topics = common::topics;

// The method that mapped every plan measured well (docs/results.md, 2026-12-18: mIoU 0.869-0.921 on the
// home, a HouseExpo and six Explore-Bench plans, optimized ATE 3-10% of the odometry's, no false closure),
// where plain frontier exploration misses mIoU 0.8 on a third of its runs and R-ALC on Explore-Bench's open
// room (0.714). `--method ralc` keeps a tenth of the keyframes and checkpoints each region; `--method
// frontier` is the fastest (the home in about 75 s of wall time, against about 240 s).
constexpr const char* kDefaultMethod = "alcv2";

struct ExploreFlags {
  std::string plan = "home";
  std::string method;  // empty: kDefaultMethod (or, with --resume, the checkpoint's)
  std::int64_t seed = 1;
  bool lockstep = false;
  double rtf = 0;  // > 0: free running at this real-time factor instead of lockstep
  std::string out = "explore_out";
  double timeout_s = 0;  // sim time; 0: AutoTimeout of the plan
  int domain = -1;
  std::string profile;
  std::string security_dir;  // DDS Security for the run's stack (docs/security.md)
  bool verbose = false;
  bool composed = false;          // every node in one process (ralc_container) instead of one process each
  std::vector<std::string> sets;  // PROCESS.KEY=VALUE: a config override for one process of the stack
  std::string resume;             // a run directory to resume from its latest checkpoint
  bool view = false;              // also run `ralc view` (the live page) for the run
  bool ros2 = false;              // also run ralc_ros2_bridge (ROS 2 topics for RViz2 / Nav2)
  int view_port = 8765;
  // The stack's restart policy for every process but the simulator: a crash or a kill, not an exit of the
  // process's own (the explorer ends a failed exploration with exit code 1).
  std::string restart = "on-abnormal";
  std::vector<std::string> kills;  // NAME@SECONDS: SIGKILL that process at that sim time (docs/faults.md)
};

// A --kill: the process, and the sim time (exploration/state's elapsed_s) at which it is killed.
struct Fault {
  std::string name;
  double at_s = 0;
  // Filled in when it happened.
  bool done = false;
  int pid = 0;
  double killed_at_s = -1;
  std::uint32_t regions_completed_before = 0;
};

Fault ParseFault(const std::string& s) {
  const auto at = s.rfind('@');
  Fault f;
  if (at == std::string::npos || at == 0) throw common::InputError("", "--kill", "'" + s + "': expected NAME@SECONDS");
  f.name = s.substr(0, at);
  char* end = nullptr;
  f.at_s = std::strtod(s.c_str() + at + 1, &end);
  if (end == s.c_str() + at + 1 || *end != '\0' || !(f.at_s >= 0) || f.at_s > 1e7) {
    throw common::InputError("", "--kill", "'" + s + "': SECONDS must be a sim time >= 0");
  }
  return f;
}

// Where the component configs are: $RALC_CONFIG_DIR, the installed share/ralc/config, or the sources.
std::string ConfigDir() {
  if (const char* d = std::getenv("RALC_CONFIG_DIR"); d != nullptr && *d != '\0') return d;
  const std::string installed = common::ExecutableDir() + "/../share/ralc/config";
  if (fs::is_directory(installed)) return fs::weakly_canonical(installed).string();
  return RALC_SOURCE_CONFIG_DIR;
}

// Where a resumed run's clock starts: the next whole second after the latest of the earlier run's
// ground truth, its simulator's report (`sim`, sim_bridge.json) and the checkpoint (any of them may be
// missing after a crash).
double ResumeStartTime(const std::string& dir, const nlohmann::json& sim, common::TimeNs checkpoint_stamp_ns) {
  double end_s = std::max(common::NsToSeconds(checkpoint_stamp_ns), sim.value("sim_time_s", 0.0));
  if (fs::exists(dir + "/ground_truth.csv")) {
    try {
      const auto truth = evaluation::ReadTrajectoryCsv(dir + "/ground_truth.csv");
      if (!truth.empty()) end_s = std::max(end_s, common::NsToSeconds(truth.back().stamp_ns));
    } catch (const std::exception& e) {
      std::printf("[explore] %s: %s (the clock goes on from the checkpoint and the simulator's report)\n",
                  (dir + "/ground_truth.csv").c_str(), e.what());
    }
  }
  return std::floor(end_s) + 1.0;
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// The stack file of the run (kept in DIR, so `ralc launch DIR/stack.yaml` repeats it). `unmatched`: the
// --set overrides whose process is not in the stack.
std::string StackYaml(const ExploreFlags& f, const std::string& plan_arg, const std::string& dir,
                      std::vector<std::string>* unmatched = nullptr) {
  std::vector<bool> matched(f.sets.size(), false);
  const std::string cfg = ConfigDir();
  const bool lockstep = f.rtf <= 0;
  std::ostringstream y;
  // `in_lockstep`: false for a process that only reacts (the checkpointer): it follows sim time
  // (--sim-time) without holding the simulator back.
  auto process = [&](const std::string& name, const std::string& component, const std::string& config,
                     std::vector<std::string> sets, bool shutdown_on_exit = false, bool in_lockstep = true) {
    for (std::size_t i = 0; i < f.sets.size(); ++i) {
      if (f.sets[i].rfind(name + ".", 0) != 0) continue;
      sets.push_back(f.sets[i].substr(name.size() + 1));
      matched[i] = true;
    }
    y << "  - name: " << name << "\n    component: " << component << "\n    config: " << Quote(cfg + "/" + config)
      << "\n    args: [";
    bool first = true;
    if (lockstep && component != "sim_bridge") {
      y << (in_lockstep ? "\"--lockstep\"" : "\"--sim-time\"");
      first = false;
    }
    for (const auto& s : sets) {
      y << (first ? "" : ", ") << "\"--set\", " << Quote(s);
      first = false;
    }
    y << "]\n";
    if (shutdown_on_exit) y << "    shutdown_on_exit: true\n";
    // A component that dies is started again and joins the running stack (docs/faults.md); the simulator
    // is the run's world and clock: a run without it is over.
    if (component != "sim_bridge" && f.restart != "never") {
      y << "    restart: {policy: " << f.restart << ", delay_s: 0.5, max_retries: 5}\n";
    }
  };
  y << "# Written by `ralc explore`; run again with `ralc launch " << dir << "/stack.yaml`.\n";
  y << "name: explore\ndescription: " << f.method << " exploration of " << plan_arg << ", seed " << f.seed << "\n";
  y << "processes:\n";
  process("vio", "vio", "vio.yaml", {"odometry_csv=" + dir + "/odometry.csv", "state_file=" + dir + "/vio_state.json"});
  process("sensing", "sensing", "sensing.yaml", {"report_json=" + dir + "/sensing.json"});
  process("pose_graph", "pose_graph", "pose_graph.yaml",
          {"keyframes_csv=" + dir + "/keyframes.csv", "report_json=" + dir + "/pose_graph.json",
           "state_file=" + dir + "/pose_graph_state.pb"});
  process("mapper", "mapper", "mapper.yaml", {"export_stem=" + dir + "/map", "state_file=" + dir + "/mapper_state.pb"});
  process("reference_mapper", "mapper", "mapper.yaml",
          {"pose_source=ground_truth", "export_stem=" + dir + "/reference/map",
           "keyframes_csv=" + dir + "/reference/keyframes.csv"});
  process("frontier_planner", "frontier_planner", "frontier_planner.yaml", {});
  // The R-ALC pieces by method (docs/exploration.md): regions for ralc and ralc-nomarg, ALC and PGS for
  // every method but plain frontier.
  const bool regions = f.method == "ralc" || f.method == "ralc-nomarg";
  const bool alc = f.method != "frontier";
  std::string planners = "frontier_planner";
  if (regions) {
    process("region_manager", "region_manager", "region_manager.yaml",
            {"regions.marginalize=" + std::string(f.method == "ralc" ? "true" : "false"),
             "report_json=" + dir + "/regions.json", "state_file=" + dir + "/region_manager_state.json"});
    planners += ", region_manager";
    // A checkpoint after each completed region (docs/checkpoints.md), in DIR/checkpoints.
    process("checkpointer", "checkpointer", "checkpointer.yaml", {"dir=" + dir + "/checkpoints", "plan=" + plan_arg},
            false, false);
  }
  if (alc) {
    process("alc_planner", "alc_planner", "alc_planner.yaml",
            {"restrict_to_region=" + std::string(regions ? "true" : "false")});
    process("pgs_planner", "pgs_planner", "pgs_planner.yaml", {});
    planners += ", alc_planner, pgs_planner";
  }
  process("navigator", "navigator", "navigator.yaml", {});
  process("explorer", "explorer", "explorer.yaml",
          {"explorer.method=" + f.method, "report_json=" + dir + "/explorer.json"}, true);
  std::vector<std::string> sim = {
      "plan=" + plan_arg, "sim.seed=" + std::to_string(f.seed), "max_sim_time_s=" + std::to_string(f.timeout_s),
      "ground_truth_csv=" + dir + "/ground_truth.csv", "report_json=" + dir + "/sim_bridge.json"};
  if (lockstep) {
    sim.push_back("lockstep.components=[vio, sensing, pose_graph, mapper, reference_mapper, " + planners +
                  ", navigator, explorer]");
  } else {
    sim.push_back("lockstep.enabled=false");
    sim.push_back("real_time_factor=" + std::to_string(f.rtf));
  }
  process("sim_bridge", "sim_bridge", lockstep ? "sim_bridge.lockstep.yaml" : "sim_bridge.yaml", sim, true);
  if (unmatched != nullptr) {
    for (std::size_t i = 0; i < f.sets.size(); ++i) {
      if (!matched[i]) unmatched->push_back(f.sets[i]);
    }
  }
  return y.str();
}

const char* PhaseName(ralc_msgs::ExplorationPhase p) {
  switch (p) {
    case ralc_msgs::EXPLORATION_IDLE: return "waiting";
    case ralc_msgs::EXPLORATION_REGION_DISCOVERY: return "exploring";
    case ralc_msgs::EXPLORATION_REGION_REFINEMENT: return "refining";
    case ralc_msgs::EXPLORATION_GLOBAL_STABILIZATION: return "stabilizing";
    case ralc_msgs::EXPLORATION_RECOVERY: return "recovering";
    case ralc_msgs::EXPLORATION_RETURNING: return "returning";
    case ralc_msgs::EXPLORATION_FINISHED: return "finished";
    case ralc_msgs::EXPLORATION_FAILED: return "failed";
  }
  return "?";
}

// Live progress from exploration/state: a line every few seconds of wall time and on every phase change.
class Progress {
 public:
  Progress(dds::Participant& p, double plan_free_m2) : free_m2_(plan_free_m2) {
    sub_ = std::make_unique<dds::Subscriber<ralc_msgs::ExplorationState>>(
        p, topics::kExplorationState, [this](const ralc_msgs::ExplorationState& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          const bool phase_changed = !last_ || last_->phase() != m.phase();
          last_ = m;
          if (phase_changed) Print(m);
        });
    thread_ = std::thread([this] {
      std::unique_lock<std::mutex> lock(mutex_);
      while (!cv_.wait_for(lock, std::chrono::seconds(5), [this] { return stop_; })) {
        if (last_) Print(*last_);
      }
    });
  }
  std::optional<ralc_msgs::ExplorationState> Last() {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_;
  }
  ~Progress() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
    sub_.reset();
  }

 private:
  void Print(const ralc_msgs::ExplorationState& m) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double sim_s = m.elapsed_s();
    std::printf(
        "[explore] sim %7.1f s  %-10s explored %6.1f m^2 (%3.0f%% of the plan's free space)  %5.1f m  rtf %5.1fx",
        sim_s, PhaseName(m.phase()), m.explored_area_m2(),
        free_m2_ > 0 ? std::min(100.0, 100.0 * m.explored_area_m2() / free_m2_) : 0.0, m.distance_travelled_m(),
        wall > 0 ? sim_s / wall : 0.0);
    if (!m.message().empty()) std::printf("  %s", m.message().c_str());
    std::printf("\n");
    std::fflush(stdout);
  }

  double free_m2_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::optional<ralc_msgs::ExplorationState> last_;
  std::thread thread_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ExplorationState>> sub_;
};

// The default sim-time bound: 1800 s, or 15 s per m² of the plan's free space when that is more (the
// frontier explorations measured took 2-7 s per m²; docs/exploration.md), so a 450 m² building is not
// cut short; three times that for the methods with PGS tours (the home: frontier 776 s, alcv2 1512 s,
// ralc 2753 s).
double AutoTimeout(const sim::FloorPlan& plan, const std::string& method) {
  constexpr double kMinimum = 1800, kPerM2 = 15, kToursFactor = 3;
  return std::max(kMinimum, kPerM2 * plan.FreeArea_m2()) * (method == "frontier" ? 1 : kToursFactor);
}

int RunExplore(ExploreFlags flags) {
  const auto wall0 = std::chrono::steady_clock::now();
  launch::StackSpec stack;
  launch::LaunchOptions options;
  std::string dir, plan_arg;
  sim::FloorPlan plan;
  std::vector<Fault> faults;
  launch::LaunchReport launch_report;
  int earlier_collisions = 0;  // of the run resumed (its simulator's report is replaced by this one's)
  try {
    if (!flags.resume.empty()) {
      // The run goes on in its directory, from its newest checkpoint that verifies: its method, its plan.
      std::vector<checkpointer::CheckpointError> skipped;
      const auto latest = checkpointer::CheckpointDir(flags.resume + "/checkpoints").LoadLatest(&skipped);
      for (const auto& e : skipped) std::printf("[explore] skipping a bad checkpoint: %s\n", e.what());
      if (!latest) {
        throw common::InputError(flags.resume, "--resume",
                                 "no checkpoint that verifies in " + flags.resume + "/checkpoints");
      }
      const std::string method = latest->body.explorer().method();
      if (!flags.method.empty() && flags.method != method) {
        throw common::InputError(flags.resume, "--method",
                                 "'" + flags.method + "' against the checkpoint's '" + method + "'");
      }
      flags.method = method;
      if (flags.plan == "home" && !latest->header.plan().empty()) flags.plan = latest->header.plan();
      flags.out = flags.resume;
      flags.sets.push_back("explorer.explorer.resume=true");
      // New processes number their keyframes and submaps from 0: past the checkpoint's, so that nothing
      // new takes the id of something restored.
      std::uint64_t keyframe = 0, submap = 0;
      const auto& g = latest->body.pose_graph();
      for (const auto& n : g.nodes()) keyframe = std::max<std::uint64_t>(keyframe, n.id() + 1);
      for (const auto& a : g.marginalized()) keyframe = std::max<std::uint64_t>(keyframe, a.id() + 1);
      for (const auto& k : g.keyframes()) keyframe = std::max<std::uint64_t>(keyframe, k.id() + 1);
      for (const auto& m : latest->body.map().submaps()) submap = std::max<std::uint64_t>(submap, m.submap_id() + 1);
      flags.sets.push_back("vio.estimator.first_keyframe_id=" + std::to_string(keyframe));
      flags.sets.push_back("sensing.submaps.first_submap_id=" + std::to_string(submap));
      // The clock goes on from the earlier run's end, and its ground truth and odometry are kept: every
      // stamp, restored or new, then names one moment of the run (the closures to restored keyframes
      // were judged against the new run's truth at the old stamps: 11 "false" of 89 on two_rooms).
      const auto earlier_sim = ReadJsonOr(flags.resume + "/sim_bridge.json");
      const double start_s = ResumeStartTime(flags.resume, earlier_sim, latest->header.stamp_ns());
      earlier_collisions = std::max(0, earlier_sim.value("collisions", 0));
      flags.sets.push_back("sim_bridge.sim.start_time_s=" + std::to_string(start_s));
      flags.sets.push_back("sim_bridge.ground_truth_append=true");
      flags.sets.push_back("vio.odometry_append=true");
      std::printf(
          "[explore] resuming %s from %s (after region %u, sim time %.1f s), method %s, plan %s; the clock goes on "
          "from %.0f s\n",
          flags.resume.c_str(), latest->path.c_str(), latest->header.region_id(),
          static_cast<double>(latest->header.stamp_ns()) * 1e-9, method.c_str(), flags.plan.c_str(), start_s);
    }
    if (flags.method.empty()) flags.method = kDefaultMethod;
    if (flags.method != "frontier" && flags.method != "ralc" && flags.method != "ralc-nomarg" &&
        flags.method != "alcv2") {
      throw common::InputError("", "--method",
                               "'" + flags.method + "': expected one of ralc, ralc-nomarg, alcv2, frontier");
    }
    if (!(flags.timeout_s >= 0)) throw common::InputError("", "--timeout", "must be >= 0 (0: from the plan's size)");
    for (const auto& s : flags.sets) {
      const auto dot = s.find('.'), eq = s.find('=');
      if (dot == std::string::npos || eq == std::string::npos || dot > eq || dot == 0) {
        throw common::InputError(
            "", "--set", "'" + s + "': expected PROCESS.KEY=VALUE (e.g. explorer.explorer.no_frontier_cycles=5)");
      }
    }
    // Each override must name a process of this method's stack (the stack itself tells).
    std::vector<std::string> unmatched;
    StackYaml(flags, flags.plan, "", &unmatched);
    if (!unmatched.empty()) {
      const std::string& s = unmatched.front();
      throw common::InputError(
          "", "--set", "'" + s + "': no process '" + s.substr(0, s.find('.')) + "' in a " + flags.method + " run");
    }
    plan = sim::LoadPlan(flags.plan, sim::DefaultPlansDir());
    if (flags.timeout_s == 0) flags.timeout_s = AutoTimeout(plan, flags.method);
    // A file plan by absolute path (the processes run elsewhere); a built-in one by name.
    plan_arg = fs::exists(flags.plan) ? fs::absolute(flags.plan).string() : flags.plan;
    fs::create_directories(flags.out + "/reference");
    dir = fs::canonical(flags.out).string();
    for (const char* stale :
         {"metrics.json", "map.pgm", "map.yaml", "map.png", "keyframes.csv", "pose_graph.json", "explorer.json",
          "sim_bridge.json", "sensing.json", "regions.json", "ground_truth.csv", "odometry.csv"}) {
      // A resumed run goes on with its ground truth and odometry (ResumeStartTime).
      const std::string name = stale;
      if (!flags.resume.empty() && (name == "ground_truth.csv" || name == "odometry.csv")) continue;
      fs::remove(fs::path(dir) / stale);
    }
    // A new run's checkpoints start afresh (a recovery must never restore another run's); a resumed run
    // goes on with its own.
    if (flags.resume.empty() && fs::exists(fs::path(dir) / "checkpoints")) {
      const auto n = checkpointer::CheckpointDir(dir + "/checkpoints").List().size();
      fs::remove_all(fs::path(dir) / "checkpoints");
      if (n > 0) std::printf("[explore] removed %zu checkpoints of an earlier run in %s/checkpoints\n", n, dir.c_str());
    }
    {
      std::ofstream s(dir + "/stack.yaml");
      s << StackYaml(flags, plan_arg, dir);
      if (!s) throw common::InputError(dir + "/stack.yaml", "", "cannot write");
    }
    if (flags.composed) {
      // The same stack, its processes as nodes of one ralc_container process.
      std::ofstream s(dir + "/composed.yaml");
      s << "# Written by `ralc explore --composed`: the processes of stack.yaml as nodes of one process.\n"
        << "name: explore_composed\nprocesses:\n  - name: explore\n    component: container\n    config: "
        << Quote(dir + "/stack.yaml") << "\n    shutdown_on_exit: true\n";
      if (!s) throw common::InputError(dir + "/composed.yaml", "", "cannot write");
    }
    stack = launch::LoadStack(dir + (flags.composed ? "/composed.yaml" : "/stack.yaml"));
    for (const auto& k : flags.kills) {
      const Fault f = ParseFault(k);
      if (flags.composed) throw common::InputError("", "--kill", "not with --composed (one process runs every node)");
      if (f.name == "sim_bridge") throw common::InputError("", "--kill", "not the simulator: it is the run's world");
      bool known = false;
      for (const auto& p : stack.processes) known = known || p.name == f.name;
      if (!known) {
        throw common::InputError("", "--kill",
                                 "'" + k + "': no process '" + f.name + "' in a " + flags.method + " run");
      }
      faults.push_back(f);
    }
    if (flags.ros2) {
      // The ROS 2 bridge (docs/ros2.md) as one more, optional, process: an observer outside the lockstep,
      // so the run is the same with or without it.
      launch::ProcessSpec bridge;
      bridge.name = "ros2_bridge";
      bridge.component = "ros2_bridge";
      bridge.config = ConfigDir() + "/ros2_bridge.yaml";
      if (!flags.profile.empty()) bridge.args = {"--profile", flags.profile};
      bridge.required = false;
      stack.processes.push_back(bridge);
      std::printf("[explore] ROS 2: rt/map, rt/tf, rt/scan, rt/robot_pose, rt/trajectory (ROS_DOMAIN_ID=%d)\n",
                  flags.domain >= 0 ? flags.domain : dds::DefaultDomainId());
    }
    if (flags.view) {
      // The live page (`ralc view`) as one more, optional, process of the run: it sends no heartbeat.
      launch::ProcessSpec viewer;
      viewer.name = "viewer";
      viewer.executable = common::ExecutablePath();
      viewer.args = {"view", "--port", std::to_string(flags.view_port)};
      if (!flags.profile.empty()) viewer.args.insert(viewer.args.end(), {"--profile", flags.profile});
      viewer.required = false;
      viewer.ready = "started";
      viewer.heartbeat_timeout_s = 0;
      stack.processes.insert(stack.processes.begin(), viewer);
      std::printf("[explore] live view: http://127.0.0.1:%d/\n", flags.view_port);
    }
    options.domain = flags.domain >= 0 ? flags.domain : dds::DefaultDomainId();
    dds::ValidateDomainId(options.domain);
    options.profile = dds::ResolveProfileFile(flags.profile);
    dds::LoadProfiles(options.profile);
    options.security_dir = dds::ResolveSecurityDir(flags.security_dir);
    if (!options.security_dir.empty()) {
      security::ParticipantProperties(options.security_dir, "launch");  // InputError now, not in every process
    }
    const char* bin = std::getenv("RALC_BIN_DIR");
    options.bin_dir = bin != nullptr && *bin != '\0' ? bin : common::ExecutableDir();
    // Wall-clock bound: generous against the sim-time timeout (lockstep runs ~10-30x real time).
    options.max_runtime_s = flags.rtf > 0 ? flags.timeout_s / flags.rtf + 120 : flags.timeout_s + 120;
  } catch (const common::InputError& e) {
    std::cerr << "ralc explore: error: " << e.what() << std::endl;
    return common::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "ralc explore: error: " << e.what() << std::endl;
    return common::kExitBadInput;
  }
  std::printf(
      "[explore] %s on %s (%.1f m^2 free), seed %lld, %s, at most %.0f s of sim time; processes' output in "
      "%s/explore.log\n",
      flags.method.c_str(), plan.name.c_str(), plan.FreeArea_m2(), static_cast<long long>(flags.seed),
      flags.rtf > 0 ? ("free running at " + std::to_string(flags.rtf).substr(0, 5) + "x").c_str() : "lockstep",
      flags.timeout_s, dir.c_str());
  std::fflush(stdout);

  std::atomic<bool> stop{false};
  common::SignalWatcher signals([&](const char*) { stop = true; });
  int rc = 0;
  {
    std::FILE* log = std::fopen((dir + "/explore.log").c_str(), "w");
    if (log == nullptr) {
      std::cerr << "ralc explore: cannot write " << dir << "/explore.log" << std::endl;
      return common::kExitFailure;
    }
    try {
      dds::ParticipantOptions po{"explore", options.domain, options.profile};
      po.security_dir = options.security_dir;
      po.identity = "launch";
      auto participant_owner = std::make_unique<dds::Participant>(po);
      dds::Participant& participant = *participant_owner;
      auto heartbeats_owner = std::make_unique<launch::DdsHeartbeatSource>(participant);
      launch::DdsHeartbeatSource& heartbeats = *heartbeats_owner;
      // A second stack on the same domain would feed this one its sensors and goals. Best effort: no
      // other participant discovered within 2 s, go; else wait up to 5 s for their heartbeats (a
      // monitoring tool sends none). Under a loaded machine 1 s found nobody now and then.
      const auto listen_start = std::chrono::steady_clock::now();
      for (;;) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - listen_start).count();
        std::vector<eprosima::fastrtps::rtps::InstanceHandle_t> handles;
        participant.raw()->get_discovered_participants(handles);
        if (!heartbeats.Seen().empty() || (handles.empty() && waited >= 2.0) || waited >= 5.0) break;
      }
      if (const auto others = heartbeats.Seen(); !others.empty()) {
        std::string names;
        for (const auto& [name, pid] : others) {
          names += (names.empty() ? "" : ", ") + name + " (pid " + std::to_string(pid) + ")";
        }
        throw common::InputError("", "--domain",
                                 "DDS domain " + std::to_string(options.domain) + " is in use by " + names +
                                     ": their messages would mix with this exploration's; stop them or pass a "
                                     "free id");
      }
      auto progress_owner = std::make_unique<Progress>(participant, plan.FreeArea_m2());
      Progress& progress = *progress_owner;
      launch::Launcher launcher(stack, options, heartbeats, flags.verbose ? stdout : log);
      for (const auto& p : stack.processes) launcher.CommandFor(p);
      launcher.ValidateConfigs();
      // The --kill faults: each process SIGKILLed (by its pid, as the kernel's OOM killer or a crash would
      // end it) once the exploration's sim time passes its time.
      std::atomic<bool> run_over{false};
      std::thread killer;
      if (!faults.empty()) {
        killer = std::thread([&] {
          while (!run_over) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            const auto state = progress.Last();
            if (!state) continue;
            for (auto& f : faults) {
              if (f.done || state->elapsed_s() < f.at_s) continue;
              int pid = 0;
              for (const auto& [name, p] : heartbeats.Seen()) {
                if (name == f.name && ::kill(p, 0) == 0) pid = p;
              }
              if (pid == 0) continue;  // not running now (being restarted): when it is
              ::kill(pid, SIGKILL);
              f.done = true;
              f.pid = pid;
              f.killed_at_s = state->elapsed_s();
              f.regions_completed_before = state->completed_regions();
              std::printf("[explore] fault: killed %s (pid %d) at sim %.1f s, %u regions completed\n", f.name.c_str(),
                          pid, f.killed_at_s, f.regions_completed_before);
              std::fflush(stdout);
            }
          }
        });
      }
      // The shutdown begins (the explorer ended, a signal, a failure): this process leaves DDS before its
      // children do, so that it never sees a dozen peers leave at once (Launcher::Run, docs/faults.md).
      auto leave_dds = [&] {
        run_over = true;
        if (killer.joinable()) killer.join();
        progress_owner.reset();
        heartbeats.Close();
        participant_owner.reset();
      };
      try {
        rc = launcher.Run(stop, leave_dds);
      } catch (...) {
        run_over = true;
        if (killer.joinable()) killer.join();
        throw;
      }
      run_over = true;
      if (killer.joinable()) killer.join();
      launch_report = launcher.report();
      // The killed processes' shared-memory files go once this process's participant, which maps their
      // ports too, is gone (as in `ralc launch`); gone already unless every process ended by itself.
      progress_owner.reset();
      heartbeats_owner.reset();
      participant_owner.reset();
      launcher.FinalCleanup();
    } catch (const common::InputError& e) {
      std::cerr << "ralc explore: error: " << e.what() << std::endl;
      rc = common::kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "ralc explore: " << e.what() << std::endl;
      rc = common::kExitFailure;
    }
    std::fclose(log);
  }
  if (rc == common::kExitBadInput) return rc;  // nothing ran
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  // Score the run.
  nlohmann::json metrics = nlohmann::json::object();
  try {
    if (fs::exists(dir + "/ground_truth.csv")) {
      fs::copy_file(dir + "/ground_truth.csv", dir + "/reference/ground_truth.csv",
                    fs::copy_options::overwrite_existing);
    }
    evaluation::EvaluateOptions eo;
    eo.plan = plan_arg;
    eo.plans_dir = sim::DefaultPlansDir();
    if (fs::exists(dir + "/reference/map.yaml")) eo.reference_dir = dir + "/reference";
    if (!fs::exists(dir + "/map.yaml")) eo.plan.clear();
    evaluation::Metrics m;
    try {
      m = evaluation::EvaluateRun(dir, eo);
    } catch (const common::InputError& e) {
      // A run too short to place the maps (fewer than 3 keyframes): score what there is.
      std::cerr << "ralc explore: " << e.what() << "; scoring without the map comparison" << std::endl;
      eo.reference_dir.clear();
      eo.plan.clear();
      m = evaluation::EvaluateRun(dir, eo);
    }
    for (const auto& [k, v] : m) metrics[k] = v;
    if (fs::exists(dir + "/map.yaml")) {
      const auto map = evaluation::ReadMapServerGrid(dir + "/map.yaml");
      std::vector<evaluation::Pose2> trajectory;
      if (fs::exists(dir + "/keyframes.csv")) {
        for (const auto& k : evaluation::ReadTrajectoryCsv(dir + "/keyframes.csv")) trajectory.push_back(k.pose);
      }
      sim::WritePng(evaluation::RenderMap(map, trajectory), dir + "/map.png");
    }
  } catch (const std::exception& e) {
    std::cerr << "ralc explore: scoring the run failed: " << e.what() << std::endl;
    if (rc == 0) rc = common::kExitFailure;
  }
  const auto explorer = ReadJsonOr(dir + "/explorer.json");
  const auto simr = ReadJsonOr(dir + "/sim_bridge.json");
  metrics["wall_s"] = wall_s;
  // A resumed run's count includes the earlier part's (its ground truth is kept too).
  metrics["collisions"] = simr.contains("collisions") ? simr["collisions"].get<int>() + earlier_collisions : -1;
  metrics["regions_completed"] = explorer.value("regions_completed", 0);
  metrics["alc_goals"] = explorer.value("alc_goals", 0);
  metrics["pgs_goals"] = explorer.value("pgs_goals", 0);
  metrics["region_tour_goals"] = explorer.value("region_tour_goals", nlohmann::json::array());
  metrics["finished"] = explorer.value("finished", false);
  metrics["returned_to_dock"] = explorer.value("returned_to_dock", false);
  std::string reason = explorer.value("reason", std::string("the explorer left no report"));
  // Sim time from this run's start (a resumed run's clock starts where the earlier one ended).
  const double sim_elapsed_s = simr.value("sim_time_s", 0.0) - simr.value("start_time_s", 0.0);
  if (!explorer.value("finished", false) && sim_elapsed_s >= flags.timeout_s - 0.1) {
    reason = "timeout: " + std::to_string(static_cast<int>(flags.timeout_s)) + " s of sim time (" + reason + ")";
  }
  metrics["reason"] = reason;
  // Restarts (docs/faults.md): per process, and the --kill faults as they happened.
  int restarts = 0;
  nlohmann::json per_process = nlohmann::json::object();
  for (const auto& p : launch_report.processes) {
    restarts += p.restarts;
    if (p.restarts > 0) per_process[p.name] = p.restarts;
  }
  metrics["restarts"] = restarts;
  metrics["restarts_by_process"] = per_process;
  if (!faults.empty()) {
    nlohmann::json fj = nlohmann::json::array();
    for (const auto& f : faults) {
      fj.push_back({{"process", f.name},
                    {"at_s", f.at_s},
                    {"killed", f.done},
                    {"killed_at_s", f.killed_at_s},
                    {"pid", f.pid},
                    {"regions_completed_before", f.regions_completed_before}});
    }
    metrics["faults"] = fj;
  }
  metrics["method"] = flags.method;
  metrics["composed"] = flags.composed;
  metrics["plan"] = plan.name;
  metrics["seed"] = flags.seed;
  if (simr.contains("sim_time_s") && wall_s > 0) metrics["real_time_factor"] = sim_elapsed_s / wall_s;
  {
    std::ofstream out(dir + "/metrics.json");
    out << metrics.dump(2) << "\n";
  }
  auto num = [&](const char* k) {
    return metrics.contains(k) && metrics[k].is_number() ? metrics[k].get<double>() : -1;
  };
  std::printf(
      "[explore] %s: %s\n[explore] %.0f s sim in %.0f s wall; coverage %.1f%%, mIoU %.3f, mDTE %.3f m, ATE %.3f m "
      "(odometry %.3f m), %.0f loop closures (%.0f false), %.0f collisions, %.0f of %.0f keyframes left, %.0f submaps, "
      "%.0f regions\n"
      "[explore] -> %s/{metrics.json, map.png, map.pgm, map.yaml}\n",
      metrics["finished"].get<bool>() ? "finished" : "not finished", reason.c_str(), num("duration_s"), wall_s,
      100 * num("coverage"), num("miou"), num("mdte_m"), num("ate_m"), num("ate_odom_m"), num("loop_closures"),
      num("false_closures"), num("collisions"), num("keyframes_final"), num("keyframes_created"), num("submaps"),
      num("regions_completed"), dir.c_str());
  if (rc == 0 && !metrics["finished"].get<bool>()) rc = common::kExitFailure;
  return rc;
}

}  // namespace

void AddExploreCommand(CLI::App& parent, int& exit_code) {
  auto flags = std::make_shared<ExploreFlags>();
  auto* cmd = parent.add_subcommand(
      "explore", "Explore a plan with the whole stack as separate processes; map, metrics and a picture in --out");
  cmd->add_option("--plan", flags->plan,
                  "Built-in plan (home, office, two_rooms) or a map_server .yaml / HouseExpo .json")
      ->capture_default_str();
  cmd->add_option(
      "--method", flags->method,
      std::string("Exploration method: ralc (regions, ALC, PGS, marginalization, checkpoints), ralc-nomarg "
                  "(without marginalization), alcv2 (ALC + frontier over the whole map, global PGS), frontier "
                  "(plain, the fastest). Default: ") +
          kDefaultMethod + "; with --resume, the checkpoint's");
  cmd->add_option("--seed", flags->seed, "Simulator seed (sensor noise, landmarks)")->capture_default_str();
  auto* lockstep = cmd->add_flag("--lockstep", flags->lockstep,
                                 "Lockstep with the simulator: reproducible, as fast as the slowest process (default)");
  cmd->add_option("--rtf", flags->rtf, "Free running at this real-time factor instead of lockstep")
      ->check(CLI::PositiveNumber)
      ->excludes(lockstep);
  cmd->add_option("--out", flags->out, "Output directory")->capture_default_str();
  cmd->add_option("--timeout", flags->timeout_s,
                  "Give up after this much sim time (seconds; 0: 1800 s or 15 s per m^2 of the plan's free space, "
                  "whichever is more; three times that for the methods with PGS tours)")
      ->capture_default_str();
  cmd->add_option("--domain", flags->domain, "DDS domain id (default: $RALC_DOMAIN_ID, else 0)");
  cmd->add_option("--profile", flags->profile, "Fast DDS XML profile (default: localhost-only)");
  cmd->add_option("--security", flags->security_dir,
                  "DDS Security: a directory made by `ralc security init` (default $RALC_SECURITY_DIR; "
                  "docs/security.md)");
  cmd->add_flag("-v,--verbose", flags->verbose, "The processes' output on the terminal instead of explore.log");
  cmd->add_option("--set", flags->sets,
                  "PROCESS.KEY=VALUE: override one key of a process's config (repeatable; e.g. "
                  "region_manager.regions.size.w_max=6); the process's own --set rules apply");
  cmd->add_option("--resume", flags->resume,
                  "A run directory (--out of an earlier ralc or ralc-nomarg run): go on from its newest checkpoint "
                  "that verifies, with its method and plan (pass the same --set overrides again); the outputs "
                  "go into it");
  cmd->add_flag("--ros2", flags->ros2,
                "Also publish the map, pose, scan and trajectory as ROS 2 messages (ralc_ros2_bridge; docs/ros2.md)");
  cmd->add_flag("--view", flags->view,
                "Also serve the live page of the run (ralc view) on 127.0.0.1:--view-port while it runs");
  cmd->add_option("--view-port", flags->view_port, "Port of --view")
      ->capture_default_str()
      ->check(CLI::Range(1, 65535));
  cmd->add_option("--restart", flags->restart,
                  "Restart policy of every process but the simulator (on-abnormal: when a signal or the health check "
                  "ended it); a restarted component joins the running stack (docs/faults.md)")
      ->check(CLI::IsMember({"never", "on-failure", "on-abnormal", "always"}))
      ->capture_default_str();
  cmd->add_option("--kill", flags->kills,
                  "NAME@SECONDS: SIGKILL the process NAME once the exploration reaches SECONDS of sim time "
                  "(repeatable; fault injection, docs/faults.md)");
  cmd->add_flag("--composed", flags->composed,
                "Every component a node of one process (ralc_container) instead of a process of its own");
  cmd->callback([flags, &exit_code] { exit_code = RunExplore(*flags); });
}

}  // namespace ralc::cli
