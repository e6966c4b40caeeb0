// `ralc bench planners MAP.yaml...`: what one planning cycle costs on a map, the frontier planner's whole
// cycle and the grid work under it (the costmap, the Dijkstra wavefront the frontier and ALC planners run
// from the robot, the frontier detection), each timed over many cycles. Three variants side by side, each
// in a process of its own (RunVariant below): storage kept across cycles (as the nodes keep it), new each
// cycle, and new each cycle with the freed memory returned to the kernel. No DDS.
#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "components/evaluation/core/run.h"
#include "components/frontier_planner/core/frontier_planner.h"
#include "components/grid/core/costmap.h"

namespace ralc::cli {
namespace {

namespace fs = std::filesystem;

struct BenchPlannersFlags {
  std::vector<std::string> maps;
  std::vector<double> at;  // x y (map frame)
  int cycles = 30;
  bool json = false;
};

struct Timing {
  std::vector<double> ms;
  double Mean() const {
    double s = 0;
    for (const double x : ms) s += x;
    return ms.empty() ? 0 : s / ms.size();
  }
  double Max() const { return ms.empty() ? 0 : *std::max_element(ms.begin(), ms.end()); }
  void Time(const std::function<void()>& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
};

// Where the robot is: --at, else the newest keyframe of a run's keyframes.csv beside the map, else the
// known free cell nearest the free cells' centroid.
pose_graph::Pose2 RobotPose(const fs::path& yaml, const grid::OccupancyGrid& map, const std::vector<double>& at,
                            std::string* source) {
  if (at.size() == 2) {
    *source = "--at";
    return {at[0], at[1], 0.0};
  }
  const fs::path keyframes = yaml.parent_path() / "keyframes.csv";
  if (fs::exists(keyframes)) {
    const auto k = evaluation::ReadTrajectoryCsv(keyframes.string());
    if (!k.empty()) {
      const auto newest =
          std::max_element(k.begin(), k.end(), [](const auto& a, const auto& b) { return a.stamp_ns < b.stamp_ns; });
      *source = "the newest keyframe of " + keyframes.string();
      return newest->pose;
    }
  }
  double sx = 0, sy = 0;
  std::size_t n = 0;
  for (int r = 0; r < map.height; ++r) {
    for (int c = 0; c < map.width; ++c) {
      if (map.at(c, r) == 0) sx += map.CellX(c), sy += map.CellY(r), ++n;
    }
  }
  if (n == 0) throw common::InputError(yaml.string(), "", "the map has no free cell");
  sx /= n, sy /= n;
  double best = 1e300;
  pose_graph::Pose2 pose;
  for (int r = 0; r < map.height; ++r) {
    for (int c = 0; c < map.width; ++c) {
      const double d = std::hypot(map.CellX(c) - sx, map.CellY(r) - sy);
      if (map.at(c, r) == 0 && d < best) best = d, pose = {map.CellX(c), map.CellY(r), 0.0};
    }
  }
  *source = "the free cell nearest the free space's centroid";
  return pose;
}

// One variant's timings, in a process of its own (fork): what a process allocates and frees shapes what
// the allocator does with the next allocation (whether freed megabytes went back to the kernel and fault
// in again), so the variants must not share a heap. Kept: one planner, costmap and wavefront across
// cycles, as the nodes keep them; new: constructed afresh every cycle (in this tight loop glibc mostly
// hands back the chunks just freed); new, trimmed: the same with the freed memory returned to the kernel
// after each cycle (malloc_trim), so every buffer faults in afresh: what perf found the frontier node
// paying in a 1,000 m² exploration, where other work runs between the cycles.
struct Variant {
  Timing plan, costmap, pockets, detect, wavefront;
  std::string outcome;
  std::size_t clusters = 0, frontiers = 0, reached = 0;
};

enum class Mode { kKept, kNew, kNewTrimmed };

Variant RunVariant(const grid::OccupancyGrid& map, const pose_graph::Pose2& robot, int cycles, Mode mode) {
  const bool keep = mode == Mode::kKept;
  const frontier::FrontierOptions options;  // the defaults, which deploy/config/frontier_planner.yaml repeats
  Variant v;
  std::optional<frontier::FrontierPlanner> planner;
  std::optional<grid::Costmap> costmap;
  std::optional<grid::Wavefront> wavefront;
  for (int k = 0; k < cycles; ++k) {
    frontier::Proposal proposal;
    v.plan.Time([&] {
      if (!keep || !planner) planner.emplace(options);
      proposal = planner->Plan(map, robot);
    });
    v.outcome = frontier::ToString(proposal.outcome);
    v.clusters = proposal.frontiers.size();
    v.costmap.Time([&] {
      if (!keep || !costmap) costmap.emplace();
      costmap->Assign(map, options.costmap);
    });
    const int start = costmap->NearestTraversable(costmap->CellAt(robot.x, robot.y), 0.5);
    std::vector<bool> ignored;
    v.pockets.Time([&] { ignored = frontier::SmallUnknownPockets(*costmap, options.max_pocket_m2); });
    v.detect.Time([&] { v.frontiers = frontier::DetectFrontiers(*costmap, start, ignored).size(); });
    v.wavefront.Time([&] {
      if (!keep || !wavefront) wavefront.emplace();
      grid::Dijkstra(*costmap, start, &*wavefront);
    });
    v.reached = static_cast<std::size_t>(std::count_if(wavefront->cost.begin(), wavefront->cost.end(), [](float c) {
      return c < std::numeric_limits<float>::infinity();
    }));
    if (mode == Mode::kNewTrimmed) {
      planner.reset(), costmap.reset(), wavefront.reset();
      malloc_trim(0);  // what was freed goes back to the kernel: the next cycle's buffers fault in afresh
    }
  }
  return v;
}

nlohmann::json ToJson(const Timing& t) { return t.ms; }
void FromJson(const nlohmann::json& j, Timing* t) { t->ms = j.get<std::vector<double>>(); }

// RunVariant in a child process; nullopt when the child failed.
std::optional<Variant> RunVariantApart(const grid::OccupancyGrid& map, const pose_graph::Pose2& robot, int cycles,
                                       Mode mode) {
  int fds[2];
  if (pipe(fds) != 0) return std::nullopt;
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) return std::nullopt;
  if (pid == 0) {
    close(fds[0]);
    const Variant v = RunVariant(map, robot, cycles, mode);
    const std::string text =
        nlohmann::json{{"plan", ToJson(v.plan)},     {"costmap", ToJson(v.costmap)},     {"pockets", ToJson(v.pockets)},
                       {"detect", ToJson(v.detect)}, {"wavefront", ToJson(v.wavefront)}, {"outcome", v.outcome},
                       {"clusters", v.clusters},     {"frontiers", v.frontiers},         {"reached", v.reached}}
            .dump();
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = write(fds[1], text.data() + done, text.size() - done);
      if (n <= 0) _exit(1);
      done += static_cast<std::size_t>(n);
    }
    _exit(0);
  }
  close(fds[1]);
  std::string text;
  char buf[65536];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return std::nullopt;
  try {
    const auto j = nlohmann::json::parse(text);
    Variant v;
    FromJson(j.at("plan"), &v.plan);
    FromJson(j.at("costmap"), &v.costmap);
    FromJson(j.at("pockets"), &v.pockets);
    FromJson(j.at("detect"), &v.detect);
    FromJson(j.at("wavefront"), &v.wavefront);
    v.outcome = j.at("outcome").get<std::string>();
    v.clusters = j.at("clusters").get<std::size_t>();
    v.frontiers = j.at("frontiers").get<std::size_t>();
    v.reached = j.at("reached").get<std::size_t>();
    return v;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

// Whether a costmap and wavefront rebuilt in kept storage (after a search on another map's worth of data)
// equal new ones.
bool KeptEqualsNew(const grid::OccupancyGrid& map, const pose_graph::Pose2& robot) {
  const frontier::FrontierOptions options;
  grid::OccupancyGrid other = map;
  for (auto& v : other.data) v = v < 0 ? 0 : v;  // unknown made free: a different costmap and wavefront first
  grid::Costmap kept(other, options.costmap);
  grid::Wavefront kept_wf;
  grid::Dijkstra(kept, kept.NearestTraversable(kept.CellAt(robot.x, robot.y), 0.5), &kept_wf);
  kept.Assign(map, options.costmap);
  const grid::Costmap fresh(map, options.costmap);
  const int start = fresh.NearestTraversable(fresh.CellAt(robot.x, robot.y), 0.5);
  grid::Dijkstra(kept, start, &kept_wf);
  const grid::Wavefront fresh_wf = grid::Dijkstra(fresh, start);
  for (int c = 0; c < fresh.size(); ++c) {
    if (fresh.Traversable(c) != kept.Traversable(c) || fresh.Free(c) != kept.Free(c) ||
        fresh.Obstacle(c) != kept.Obstacle(c) || fresh.Clearance(c) != kept.Clearance(c) ||
        fresh.StepCost(c) != kept.StepCost(c)) {
      return false;
    }
  }
  return fresh_wf.cost == kept_wf.cost && fresh_wf.length == kept_wf.length && fresh_wf.parent == kept_wf.parent;
}

int RunBenchPlanners(const BenchPlannersFlags& flags) {
  nlohmann::json out = nlohmann::json::array();
  int status = common::kExitOk;
  for (const auto& file : flags.maps) {
    grid::OccupancyGrid map;
    pose_graph::Pose2 robot;
    std::string source;
    try {
      map = evaluation::ReadMapServerGrid(file);
      robot = RobotPose(file, map, flags.at, &source);
    } catch (const common::InputError& e) {
      std::cerr << "ralc bench planners: error: " << e.what() << std::endl;
      return common::kExitBadInput;
    }
    std::size_t known = 0;
    for (const auto v : map.data) known += v >= 0 ? 1 : 0;
    std::printf("%s: %d x %d cells at %.3f m (%.0f m^2 known), robot at (%.2f, %.2f) from %s\n", file.c_str(),
                map.width, map.height, map.resolution_m, known * map.resolution_m * map.resolution_m, robot.x, robot.y,
                source.c_str());
    const auto kept = RunVariantApart(map, robot, flags.cycles, Mode::kKept);
    const auto fresh = RunVariantApart(map, robot, flags.cycles, Mode::kNew);
    const auto trimmed = RunVariantApart(map, robot, flags.cycles, Mode::kNewTrimmed);
    if (!kept || !fresh || !trimmed) {
      std::cerr << "ralc bench planners: error: a variant's process failed" << std::endl;
      return common::kExitFailure;
    }
    const bool same = KeptEqualsNew(map, robot);
    std::printf("  %d cycles each; the planner's outcome: %s (%zu clusters; %zu frontiers; %zu cells reachable)\n",
                flags.cycles, kept->outcome.c_str(), kept->clusters, kept->frontiers, kept->reached);
    std::printf("  %-36s %17s %17s %17s %9s\n", "mean (max) ms", "kept", "new", "new, trimmed", "kept/trim");
    const auto row = [](const char* what, const Timing& a, const Timing& b, const Timing& c) {
      std::printf("  %-36s %7.2f (%7.2f) %7.2f (%7.2f) %7.2f (%7.2f) %9.2f\n", what, a.Mean(), a.Max(), b.Mean(),
                  b.Max(), c.Mean(), c.Max(), a.Mean() / std::max(c.Mean(), 1e-9));
    };
    row("frontier planner cycle", kept->plan, fresh->plan, trimmed->plan);
    row("  costmap (inflation, clearance)", kept->costmap, fresh->costmap, trimmed->costmap);
    row("  small unknown pockets", kept->pockets, fresh->pockets, trimmed->pockets);
    row("  frontier detection (WFD)", kept->detect, fresh->detect, trimmed->detect);
    row("  Dijkstra wavefront from the robot", kept->wavefront, fresh->wavefront, trimmed->wavefront);
    std::printf("  a costmap and wavefront rebuilt in kept storage equal new ones: %s\n", same ? "yes" : "NO");
    out.push_back({{"map", file},
                   {"cells", map.width * map.height},
                   {"cycles", flags.cycles},
                   {"plan_kept_ms", kept->plan.Mean()},
                   {"plan_new_ms", fresh->plan.Mean()},
                   {"plan_new_trimmed_ms", trimmed->plan.Mean()},
                   {"costmap_kept_ms", kept->costmap.Mean()},
                   {"costmap_new_ms", fresh->costmap.Mean()},
                   {"costmap_new_trimmed_ms", trimmed->costmap.Mean()},
                   {"pockets_ms", kept->pockets.Mean()},
                   {"detect_ms", kept->detect.Mean()},
                   {"dijkstra_kept_ms", kept->wavefront.Mean()},
                   {"dijkstra_new_ms", fresh->wavefront.Mean()},
                   {"dijkstra_new_trimmed_ms", trimmed->wavefront.Mean()},
                   {"same", same}});
    if (!same) status = common::kExitFailure;
  }
  if (flags.json) std::printf("%s\n", out.dump().c_str());
  return status;
}

}  // namespace

void AddBenchPlannersCommand(CLI::App& bench, int& exit_code) {
  auto flags = std::make_shared<BenchPlannersFlags>();
  auto* cmd = bench.add_subcommand(
      "planners", "One planning cycle on a map: the frontier planner, its costmap, wavefront and frontier detection");
  cmd->add_option("maps", flags->maps, "map_server YAML files (a run's map.yaml: the robot at its newest keyframe)")
      ->required();
  cmd->add_option("--at", flags->at, "The robot's position X Y in the map's frame")->expected(2);
  cmd->add_option("--cycles", flags->cycles, "Cycles timed per map")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_flag("--json", flags->json, "End with one JSON line (mean times per map)");
  cmd->callback([flags, &exit_code] { exit_code = RunBenchPlanners(*flags); });
}

}  // namespace ralc::cli
