// `ralc bench explore` (issue #9; docs/results.md): every combination of plans, methods and seeds
// explored with `ralc explore` (lockstep, each run its own DDS domain, at most --jobs at a time), each
// run's files kept under DIR/runs/, then summary.json, summary.csv, report.md and the figures in
// DIR/figures/ (bars per metric, map overlays against the reference, coverage over time, PGO time over
// explored area).
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "components/cli/commands.h"
#include "components/cli/json_file.h"
#include "components/cli/shell_quote.h"
#include "components/common/core/errors.h"
#include "components/common/core/process_info.h"
#include "components/common/core/signals.h"
#include "components/common/dds/participant.h"
#include "components/evaluation/core/bench.h"
#include "components/evaluation/core/plot.h"
#include "components/evaluation/core/run.h"
#include "components/launch/core/process.h"
#include "sim_bridge/core/floor_plan.h"

namespace ralc::cli {
namespace {

namespace fs = std::filesystem;
namespace bench = evaluation::bench;
namespace plot = evaluation::plot;
using nlohmann::json;

struct BenchExploreFlags {
  std::string plans = "home";
  std::string methods = "ralc,ralc-nomarg,alcv2,frontier";
  int seeds = 3;
  int first_seed = 1;
  int jobs = 1;
  std::string out = "bench_out";
  double timeout_s = 0;
  int domain = -1;
  std::vector<std::string> sets;
  bool skip_done = false;
  bool report_only = false;
};

// One exploration of the benchmark.
struct Item {
  std::string plan_arg;  // as `ralc explore --plan` takes it (a file by absolute path)
  std::string plan;      // the plan's name
  double free_m2 = 0;
  std::string method;
  int seed = 0;
  std::string id;   // PLAN_METHOD_sSEED
  std::string dir;  // DIR/runs/ID
};

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string part;
  while (std::getline(in, part, ',')) {
    part.erase(0, part.find_first_not_of(" \t"));
    part.erase(part.find_last_not_of(" \t") + 1);
    if (!part.empty()) out.push_back(part);
  }
  return out;
}

// A plan's name on a chart: a HouseExpo plan is named by its 32-character hash, which would shrink a
// chart's labels to nothing; its first 8 characters tell plans apart.
std::string ChartName(const std::string& plan) { return plan.size() > 20 ? plan.substr(0, 8) + ".." : plan; }

// A name usable in file names (plan names come from files).
std::string Slug(const std::string& s) {
  std::string out;
  for (const char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return out;
}

// The record of a run from its directory (after it ended with `status`, or from an earlier bench).
bench::RunRecord Record(const Item& item, const std::string& status) {
  bench::RunRecord r;
  r.plan = item.plan;
  r.method = item.method;
  r.seed = item.seed;
  r.dir = item.dir;
  r.metrics = ReadJsonOr(item.dir + "/metrics.json");
  if (!r.metrics.is_object() || r.metrics.empty()) {
    r.failed = true;
    r.reason = status + ", no metrics.json (see " + item.dir + ".log)";
  } else if (!r.metrics.value("finished", false)) {
    r.failed = true;
    r.reason = r.metrics.value("reason", std::string("not finished"));
  } else if (!status.empty() && status != "exit code 0") {
    r.failed = true;
    r.reason = status + " (" + r.metrics.value("reason", std::string()) + ")";
  }
  return r;
}

// A run directory holds this item's finished run (for --skip-done and --report-only).
bool Done(const Item& item) {
  const json m = ReadJsonOr(item.dir + "/metrics.json");
  return m.is_object() && m.value("method", "") == item.method && m.value("seed", -1) == item.seed &&
         m.value("plan", "") == item.plan;
}

std::string Describe(const bench::RunRecord& r) {
  auto num = [&](const char* k) {
    return r.metrics.is_object() && r.metrics.contains(k) && r.metrics[k].is_number() ? r.metrics[k].get<double>()
                                                                                      : NAN;
  };
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "%s: %.0f s sim in %.0f s wall; coverage %.3f, mIoU %.3f, mDTE %.3f m; %.0f of %.0f keyframes, %.0f "
                "submaps, PGO %.2f ms",
                r.failed ? ("FAILED (" + r.reason + ")").c_str() : "finished", num("duration_s"), num("wall_s"),
                num("coverage"), num("miou"), num("mdte_m"), num("keyframes_final"), num("keyframes_created"),
                num("submaps"), num("pgo_time_mean_ms"));
  return buf;
}

// ---- figures ----

// Value of a piecewise-linear series at t (held at its ends).
double At(const std::vector<std::pair<double, double>>& s, double t) {
  if (s.empty()) return NAN;
  if (t <= s.front().first) return s.front().second;
  if (t >= s.back().first) return s.back().second;
  const auto it = std::lower_bound(s.begin(), s.end(), t, [](const auto& p, double v) { return p.first < v; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  return b.first > a.first ? a.second + (b.second - a.second) * (t - a.first) / (b.first - a.first) : b.second;
}

// explored area over time from explorer.json's timeline.
std::vector<std::pair<double, double>> Explored(const std::string& dir) {
  std::vector<std::pair<double, double>> out;
  const json e = ReadJsonOr(dir + "/explorer.json");
  if (!e.is_object() || !e.contains("timeline")) return out;
  for (const auto& row : e["timeline"]) {
    if (row.is_array() && row.size() >= 2) out.emplace_back(row[0].get<double>(), row[1].get<double>());
  }
  return out;
}

std::vector<const bench::RunRecord*> Finished(const std::vector<bench::RunRecord>& runs, const std::string& plan,
                                              const std::string& method) {
  std::vector<const bench::RunRecord*> out;
  for (const auto& r : runs) {
    if (r.plan == plan && r.method == method && !r.failed) out.push_back(&r);
  }
  std::sort(out.begin(), out.end(), [](const auto* a, const auto* b) { return a->seed < b->seed; });
  return out;
}

// Coverage over time, the mean over a method's runs: each run's explored area scaled so that its end is
// the run's coverage (metrics.json), held at its final value after it ended.
sim::RgbImage CoverageChart(const std::string& plan, const std::vector<std::string>& methods,
                            const std::vector<bench::RunRecord>& runs) {
  plot::LineChart chart;
  chart.title = ChartName(plan) + ": coverage over time (mean over runs)";
  chart.x_label = "sim time (s)";
  chart.y_label = "coverage";
  for (const auto& method : methods) {
    std::vector<std::vector<std::pair<double, double>>> curves;
    double end = 0;
    for (const auto* r : Finished(runs, plan, method)) {
      auto e = Explored(r->dir);
      if (e.empty() || !(e.back().second > 0)) continue;
      const double scale = r->metrics.value("coverage", 0.0) / e.back().second;
      for (auto& p : e) p.second *= scale;
      end = std::max(end, e.back().first);
      curves.push_back(std::move(e));
    }
    plot::LineSeries s;
    s.label = method + " (" + std::to_string(curves.size()) + ")";
    for (double t = 0; !curves.empty() && t <= end; t += std::max(1.0, end / 300)) {
      double sum = 0;
      for (const auto& c : curves) sum += At(c, t);
      s.points.emplace_back(t, sum / static_cast<double>(curves.size()));
    }
    chart.series.push_back(std::move(s));
  }
  return plot::RenderLines(chart, 640, 400);
}

// PGO time over explored area, the lowest seed's run of each method: each optimization's time against the
// area explored when it ran, a running mean over 25 optimizations.
sim::RgbImage PgoChart(const std::string& plan, const std::vector<std::string>& methods,
                       const std::vector<bench::RunRecord>& runs) {
  plot::LineChart chart;
  chart.title = ChartName(plan) + ": PGO time over explored area";
  chart.x_label = "explored area (m^2)";
  chart.y_label = "optimization (ms, mean of 25)";
  for (const auto& method : methods) {
    plot::LineSeries s;
    s.label = method;
    const auto finished = Finished(runs, plan, method);
    if (!finished.empty()) {
      const auto* r = finished.front();
      s.label += ", seed " + std::to_string(r->seed);
      const auto explored = Explored(r->dir);
      const json g = ReadJsonOr(r->dir + "/pose_graph.json");
      std::vector<std::pair<double, double>> raw;
      if (g.is_object() && g.contains("optimization_log") && !explored.empty()) {
        for (const auto& row : g["optimization_log"]) {
          if (row.is_array() && row.size() >= 3)
            raw.emplace_back(At(explored, row[0].get<double>()), row[2].get<double>());
        }
      }
      constexpr std::size_t kWindow = 25;
      double sum = 0;
      for (std::size_t i = 0; i < raw.size(); ++i) {
        sum += raw[i].second;
        if (i >= kWindow) sum -= raw[i - kWindow].second;
        s.points.emplace_back(raw[i].first, sum / static_cast<double>(std::min(i + 1, kWindow)));
      }
    }
    chart.series.push_back(std::move(s));
  }
  return plot::RenderLines(chart, 640, 400);
}

// The lowest seed's map of each method over its reference, side by side, each with a caption.
std::optional<sim::RgbImage> Overlays(const std::string& plan, const std::vector<std::string>& methods,
                                      const std::vector<bench::RunRecord>& runs) {
  std::vector<sim::RgbImage> panels;
  for (const auto& method : methods) {
    const auto finished = Finished(runs, plan, method);
    if (finished.empty()) continue;
    const auto* r = finished.front();
    try {
      const auto map = evaluation::ReadMapServerGrid(r->dir + "/map.yaml");
      const auto ref = evaluation::ReadMapServerGrid(r->dir + "/reference/map.yaml");
      const auto T = evaluation::MapFromReference(r->dir, map, r->dir + "/reference", ref);
      if (!T) continue;
      const sim::RgbImage o = evaluation::RenderOverlay(map, ref, *T, 2);
      sim::RgbImage panel = plot::Blank(o.width, o.height + 40);
      for (int y = 0; y < o.height; ++y) {
        std::copy_n(o.rgb.begin() + static_cast<std::ptrdiff_t>(3 * y * o.width), 3 * o.width,
                    panel.rgb.begin() + static_cast<std::ptrdiff_t>(3 * (y + 40) * o.width));
      }
      char caption[160];
      std::snprintf(caption, sizeof caption, "%s seed %lld: mIoU %.3f", method.c_str(), static_cast<long long>(r->seed),
                    r->metrics.value("miou", NAN));
      plot::DrawText(panel, 6, 6, caption, {0, 0, 0}, 2);
      plot::DrawText(panel, 6, 26, "black both, blue reference only, red map only", {90, 90, 90}, 1);
      panels.push_back(std::move(panel));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "[bench] no overlay for %s: %s\n", r->dir.c_str(), e.what());
    }
  }
  if (panels.empty()) return std::nullopt;
  return plot::Tile(panels, static_cast<int>(std::min<std::size_t>(panels.size(), 2)));
}

// Bars per metric: groups the plans, bars the methods, error bars the std.
sim::RgbImage Bars(const json& summary, const std::vector<std::string>& plans,
                   const std::vector<std::string>& methods) {
  const std::vector<std::pair<std::string, std::string>> metrics = {{"keyframes", "keyframes (final)"},
                                                                    {"submaps", "submaps"},
                                                                    {"pgo_time_mean_ms", "mean PGO time (ms)"},
                                                                    {"pgo_cpu_time_mean_ms", "mean PGO CPU time (ms)"},
                                                                    {"duration_s", "duration (s)"},
                                                                    {"miou", "mIoU"},
                                                                    {"mdte_m", "mDTE (m)"}};
  std::vector<sim::RgbImage> panels;
  for (const auto& [metric, title] : metrics) {
    plot::BarChart chart;
    chart.title = title;
    for (const auto& plan : plans) chart.groups.push_back(ChartName(plan));
    for (const auto& method : methods) {
      plot::BarSeries s;
      s.label = method;
      for (const auto& plan : plans) {
        const json& ms = summary["plans"][plan]["methods"];
        const json st = ms.contains(method) ? ms[method][metric] : json();
        const bool has = st.is_object() && st["mean"].is_number();
        s.values.push_back(has ? st["mean"].get<double>() : NAN);
        s.errors.push_back(has ? st["std"].get<double>() : 0.0);
      }
      chart.series.push_back(std::move(s));
    }
    panels.push_back(plot::RenderBars(chart, 560, 360));
  }
  return plot::Tile(panels, 2);
}

std::vector<std::string> WriteFigures(const std::string& dir, const json& summary,
                                      const std::vector<bench::RunRecord>& runs, const std::vector<std::string>& plans,
                                      const std::vector<std::string>& methods) {
  std::vector<std::string> written;
  fs::create_directories(dir + "/figures");
  auto save = [&](const sim::RgbImage& img, const std::string& name) {
    try {
      sim::WritePng(img, dir + "/figures/" + name);
      written.push_back("figures/" + name);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "[bench] %s not written: %s\n", name.c_str(), e.what());
    }
  };
  save(Bars(summary, plans, methods), "bars.png");
  std::vector<sim::RgbImage> coverage, pgo;
  for (const auto& plan : plans) {
    coverage.push_back(CoverageChart(plan, methods, runs));
    pgo.push_back(PgoChart(plan, methods, runs));
  }
  const int columns = plans.size() > 1 ? 2 : 1;
  save(plot::Tile(coverage, columns), "coverage.png");
  save(plot::Tile(pgo, columns), "pgo_time.png");
  for (const auto& plan : plans) {
    if (const auto o = Overlays(plan, methods, runs)) save(*o, "overlay_" + Slug(plan) + ".png");
  }
  return written;
}

std::string Now() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return buf;
}

int RunBenchExplore(const BenchExploreFlags& flags, const std::string& command_line) {
  // Everything checked before anything runs.
  std::vector<Item> items;
  std::vector<std::string> plan_names, methods;
  int base_domain = 0;
  std::string out;
  int jobs = flags.jobs;
  try {
    methods = SplitList(flags.methods);
    if (methods.empty()) throw common::InputError("", "--methods", "empty");
    for (const auto& m : methods) {
      if (m != "ralc" && m != "ralc-nomarg" && m != "alcv2" && m != "frontier") {
        throw common::InputError("", "--methods", "'" + m + "': expected ralc, ralc-nomarg, alcv2 or frontier");
      }
    }
    if (flags.seeds < 1) throw common::InputError("", "--seeds", "must be >= 1");
    if (jobs < 1) throw common::InputError("", "--jobs", "must be >= 1");
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (jobs > cores) {
      std::printf("[bench] --jobs %d is more than the %d cores: %d at a time\n", jobs, cores, cores);
      jobs = cores;
    }
    const auto plans = SplitList(flags.plans);
    if (plans.empty()) throw common::InputError("", "--plans", "empty");
    fs::create_directories(flags.out + "/runs");
    out = fs::canonical(flags.out).string();
    for (const auto& p : plans) {
      const sim::FloorPlan plan = sim::LoadPlan(p, sim::DefaultPlansDir());
      if (std::find(plan_names.begin(), plan_names.end(), plan.name) != plan_names.end()) {
        throw common::InputError("", "--plans", "plan '" + plan.name + "' given twice");
      }
      plan_names.push_back(plan.name);
      const std::string arg = fs::exists(p) ? fs::absolute(p).string() : p;
      for (int s = flags.first_seed; s < flags.first_seed + flags.seeds; ++s) {
        for (const auto& m : methods) {
          Item it{arg, plan.name, plan.FreeArea_m2(), m, s, Slug(plan.name) + "_" + m + "_s" + std::to_string(s), ""};
          it.dir = out + "/runs/" + it.id;
          items.push_back(it);
        }
      }
    }
    base_domain = flags.domain >= 0 ? flags.domain : dds::DefaultDomainId();
    for (int j = 0; j < jobs; ++j) dds::ValidateDomainId(base_domain + j);
  } catch (const common::InputError& e) {
    std::cerr << "ralc bench explore: error: " << e.what() << std::endl;
    return common::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "ralc bench explore: error: " << e.what() << std::endl;
    return common::kExitBadInput;
  }

  std::vector<bench::RunRecord> records(items.size());
  std::vector<bool> have(items.size(), false);
  if (flags.report_only || flags.skip_done) {
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (Done(items[i])) {
        records[i] = Record(items[i], "");
        have[i] = true;
      } else if (flags.report_only) {
        records[i] = Record(items[i], "not run");
        have[i] = true;
      }
    }
  }
  const std::size_t todo = static_cast<std::size_t>(std::count(have.begin(), have.end(), false));
  std::printf(
      "[bench] %zu runs (%zu plans x %zu methods x %d seeds), %zu to run, %d at a time on domains %d..%d; "
      "into %s\n",
      items.size(), plan_names.size(), methods.size(), flags.seeds, todo, jobs, base_domain, base_domain + jobs - 1,
      out.c_str());
  std::fflush(stdout);

  std::atomic<bool> stop{false};
  common::SignalWatcher signals([&](const char*) { stop = true; });
  const std::string self = common::ExecutableDir() + "/ralc";
  struct Slot {
    std::unique_ptr<launch::ChildProcess> child;
    std::size_t item = 0;
    std::chrono::steady_clock::time_point started;
  };
  std::vector<Slot> slots(static_cast<std::size_t>(jobs));
  std::size_t next = 0, done = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto finish = [&](Slot& slot, const std::string& status) {
    const Item& it = items[slot.item];
    records[slot.item] = Record(it, status);
    have[slot.item] = true;
    ++done;
    std::printf("[bench] %zu/%zu %s %s seed %d: %s\n", done, todo, it.plan.c_str(), it.method.c_str(), it.seed,
                Describe(records[slot.item]).c_str());
    std::fflush(stdout);
    slot.child.reset();
  };
  while (true) {
    bool running = false;
    for (std::size_t j = 0; j < slots.size(); ++j) {
      Slot& slot = slots[j];
      if (slot.child) {
        if (const auto st = slot.child->Poll()) {
          finish(slot, st->signaled ? "killed by signal " + std::to_string(st->code)
                                    : "exit code " + std::to_string(st->code));
        } else {
          running = true;
          if (stop) slot.child->Signal(SIGTERM);
          continue;
        }
      }
      while (!stop && next < items.size() && have[next]) ++next;
      if (stop || next >= items.size()) continue;
      const Item& it = items[next];
      fs::remove_all(it.dir);
      std::string cmd = "exec " + ShellQuote(self) + " explore --plan " + ShellQuote(it.plan_arg) + " --method " +
                        it.method + " --seed " + std::to_string(it.seed) + " --out " + ShellQuote(it.dir) +
                        " --domain " + std::to_string(base_domain + static_cast<int>(j));
      if (flags.timeout_s > 0) cmd += " --timeout " + std::to_string(flags.timeout_s);
      for (const auto& s : flags.sets) cmd += " --set " + ShellQuote(s);
      cmd += " > " + ShellQuote(it.dir + ".log") + " 2>&1";
      slot.child = std::make_unique<launch::ChildProcess>(launch::SpawnSpec{"/bin/sh", {"-c", cmd}, {}});
      slot.item = next++;
      slot.started = std::chrono::steady_clock::now();
      running = true;
      std::printf("[bench] start %s %s seed %d (domain %d)\n", it.plan.c_str(), it.method.c_str(), it.seed,
                  base_domain + static_cast<int>(j));
      std::fflush(stdout);
    }
    if (!running && (stop || next >= items.size())) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!have[i]) records[i] = Record(items[i], "not run (interrupted)");
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  json summary = bench::Summarize(records);
  summary["command"] = command_line;
  summary["created"] = Now();
  summary["wall_s"] = wall;
  {
    std::ofstream s(out + "/summary.json");
    s << summary.dump(2) << "\n";
    std::ofstream c(out + "/summary.csv");
    c << bench::SummaryCsv(summary);
  }
  const auto figures = WriteFigures(out, summary, records, plan_names, methods);
  {
    std::ofstream r(out + "/report.md");
    r << bench::ReportMarkdown(summary, {command_line, Now(), figures});
  }
  // The comparison on the terminal.
  for (const auto& plan : plan_names) {
    const json& p = summary["plans"][plan];
    if (!p.contains("targets")) continue;
    std::printf("[bench] %s, R-ALC vs ALCv2:", plan.c_str());
    for (const auto& [metric, t] : p["targets"].items()) {
      if (!t["value"].is_number()) {
        std::printf(" %s n/a;", metric.c_str());
        continue;
      }
      const bool relative = t["kind"] == "relative_at_most";
      std::printf(relative ? " %s %+.0f%%%s;" : " %s %+.3f%s;", metric.c_str(),
                  (relative ? 100 : 1) * t["value"].get<double>(), t["met"].get<bool>() ? "" : " (missed)");
    }
    std::printf("\n");
  }
  const int failed = summary["failed"].get<int>();
  std::printf("[bench] %d runs, %d failed, %.0f s wall -> %s/{summary.json, summary.csv, report.md, figures/}\n",
              summary["runs"].get<int>(), failed, wall, out.c_str());
  if (stop) return common::kExitFailure;
  return failed > 0 ? common::kExitFailure : common::kExitOk;
}

}  // namespace

void AddBenchExploreCommand(CLI::App& bench, int& exit_code) {
  auto flags = std::make_shared<BenchExploreFlags>();
  auto* cmd = bench.add_subcommand(
      "explore", "The paper's figure: explorations of plans x methods x seeds, summarised (summary.json, report.md)");
  cmd->add_option("--plans", flags->plans,
                  "Comma-separated plans: built-in names or map_server .yaml / HouseExpo .json files")
      ->capture_default_str();
  cmd->add_option("--methods", flags->methods, "Comma-separated methods: ralc, ralc-nomarg, alcv2, frontier")
      ->capture_default_str();
  cmd->add_option("--seeds", flags->seeds, "Seeds per plan and method (first-seed, first-seed + 1, ...)")
      ->capture_default_str();
  cmd->add_option("--first-seed", flags->first_seed, "The first seed")->capture_default_str();
  cmd->add_option("--jobs", flags->jobs, "Explorations at a time (at most the number of cores)")->capture_default_str();
  cmd->add_option("--out", flags->out, "Output directory (runs/, summary.json, summary.csv, report.md, figures/)")
      ->capture_default_str();
  cmd->add_option("--timeout", flags->timeout_s, "Sim-time limit of each run (0: ralc explore's, from the plan)")
      ->capture_default_str();
  cmd->add_option("--domain", flags->domain,
                  "First DDS domain id; job j uses this + j (default: $RALC_DOMAIN_ID, else 0)");
  cmd->add_option("--set", flags->sets, "PROCESS.KEY=VALUE for every run (as ralc explore --set)");
  cmd->add_flag("--skip-done", flags->skip_done,
                "Keep the runs whose metrics.json is already in DIR/runs (a bench stopped part way goes on)");
  cmd->add_flag("--report-only", flags->report_only,
                "Run nothing: summarise the runs already in DIR/runs (missing ones count as failed)");
  cmd->callback([flags, cmd, &exit_code] {
    std::string line = "ralc bench explore";
    for (const auto& [name, value] :
         std::vector<std::pair<std::string, std::string>>{{"--plans", flags->plans},
                                                          {"--methods", flags->methods},
                                                          {"--seeds", std::to_string(flags->seeds)},
                                                          {"--jobs", std::to_string(flags->jobs)},
                                                          {"--out", flags->out}}) {
      line += " " + name + " " + value;
    }
    if (flags->first_seed != 1) line += " --first-seed " + std::to_string(flags->first_seed);
    if (flags->timeout_s > 0) line += " --timeout " + std::to_string(static_cast<int>(flags->timeout_s));
    for (const auto& s : flags->sets) line += " --set " + s;
    (void)cmd;
    exit_code = RunBenchExplore(*flags, line);
  });
}

}  // namespace ralc::cli
