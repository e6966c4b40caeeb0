#include "components/evaluation/core/bench.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

namespace ralc::evaluation::bench {

namespace {

using nlohmann::json;

// How a metric reads in the report: its label and printf format.
struct Presentation {
  const char* label;
  const char* format;
};
const std::map<std::string, Presentation>& Presentations() {
  static const std::map<std::string, Presentation> p = {
      {"keyframes", {"keyframes (final)", "%.0f"}},
      {"keyframes_created", {"keyframes created", "%.0f"}},
      {"keyframes_final", {"keyframes final", "%.0f"}},
      {"submaps", {"submaps", "%.0f"}},
      {"pgo_time_mean_ms", {"PGO time mean (ms)", "%.2f"}},
      {"pgo_cpu_time_mean_ms", {"PGO CPU time mean (ms)", "%.2f"}},
      {"pgo_runs", {"PGO runs", "%.0f"}},
      {"duration_s", {"duration (s, sim)", "%.0f"}},
      {"wall_s", {"wall time (s)", "%.0f"}},
      {"path_length_m", {"path length (m)", "%.1f"}},
      {"miou", {"mIoU", "%.3f"}},
      {"mdte_m", {"mDTE (m)", "%.3f"}},
      {"coverage", {"coverage", "%.3f"}},
      {"ate_m", {"ATE (m)", "%.3f"}},
      {"ate_odom_m", {"odometry ATE (m)", "%.3f"}},
      {"loop_closures", {"loop closures", "%.0f"}},
      // Two decimals: one false closure or collision in three runs is a mean of 0.33, not "0".
      {"false_closures", {"false closures", "%.2f"}},
      {"collisions", {"collisions", "%.2f"}},
      {"regions_completed", {"regions completed", "%.0f"}},
  };
  return p;
}

std::string Format(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string Percent(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.0f%%", 100 * v);
  return buf;
}

// The value of `metric` in a run's metrics.json ("keyframes" is keyframes_final), if it is a number.
bool Value(const json& metrics, const std::string& metric, double* v) {
  const std::string key = metric == "keyframes" ? "keyframes_final" : metric;
  if (!metrics.is_object() || !metrics.contains(key)) return false;
  const json& x = metrics[key];
  if (x.is_boolean()) {
    *v = x.get<bool>() ? 1 : 0;
    return true;
  }
  if (!x.is_number()) return false;
  *v = x.get<double>();
  return std::isfinite(*v);
}

bool Mean(const json& method, const std::string& metric, double* v) {
  if (!method.contains(metric) || !method[metric].contains("mean") || !method[metric]["mean"].is_number()) return false;
  *v = method[metric]["mean"].get<double>();
  return true;
}

const char* KindName(Target::Kind k) {
  switch (k) {
    case Target::kRelativeAtMost: return "relative_at_most";
    case Target::kDifferenceAtLeast: return "difference_at_least";
    case Target::kDifferenceAtMost: return "difference_at_most";
  }
  return "?";
}

// The methods in the order the report shows them: the known ones first.
std::vector<std::string> Ordered(const std::set<std::string>& methods) {
  std::vector<std::string> out;
  for (const char* m : {"ralc", "ralc-nomarg", "alcv2", "frontier"}) {
    if (methods.count(m) != 0) out.push_back(m);
  }
  for (const auto& m : methods) {
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  }
  return out;
}

// The plans of a summary in the command's order ("plan_order"; by name in a summary without it).
std::vector<std::string> PlanOrder(const json& summary) {
  std::vector<std::string> out;
  const json& plans = summary.at("plans");
  if (summary.contains("plan_order")) {
    for (const auto& p : summary["plan_order"]) {
      if (plans.contains(p.get<std::string>())) out.push_back(p.get<std::string>());
    }
  }
  for (const auto& [plan, p] : plans.items()) {
    (void)p;
    if (std::find(out.begin(), out.end(), plan) == out.end()) out.push_back(plan);
  }
  return out;
}

}  // namespace

const std::vector<std::string>& SummaryMetrics() {
  static const std::vector<std::string> m = {"keyframes",
                                             "keyframes_created",
                                             "keyframes_final",
                                             "submaps",
                                             "pgo_time_mean_ms",
                                             "pgo_cpu_time_mean_ms",
                                             "pgo_runs",
                                             "duration_s",
                                             "wall_s",
                                             "path_length_m",
                                             "miou",
                                             "mdte_m",
                                             "coverage",
                                             "ate_m",
                                             "ate_odom_m",
                                             "loop_closures",
                                             "false_closures",
                                             "collisions",
                                             "regions_completed"};
  return m;
}

const std::vector<Target>& Targets() {
  static const std::vector<Target> t = {
      {"keyframes", Target::kRelativeAtMost, -0.85, "-85%"},
      {"submaps", Target::kRelativeAtMost, -0.50, "-32...-50%"},
      {"pgo_time_mean_ms", Target::kRelativeAtMost, -0.80, "-78...-80%"},
      {"pgo_cpu_time_mean_ms", Target::kRelativeAtMost, -0.80, "-78...-80% (its wall time)"},
      {"duration_s", Target::kRelativeAtMost, -0.15, "-10...-15%"},
      {"miou", Target::kDifferenceAtLeast, -0.02, "about the baseline's"},
      {"mdte_m", Target::kDifferenceAtMost, 0.02, "within 2 cm"},
  };
  return t;
}

json Stat(const std::vector<double>& values) {
  const std::size_t n = values.size();
  if (n == 0) return json{{"mean", nullptr}, {"std", nullptr}, {"n", 0}};
  double sum = 0;
  for (const double v : values) sum += v;
  const double mean = sum / static_cast<double>(n);
  double ss = 0;
  for (const double v : values) ss += (v - mean) * (v - mean);
  const double sd = n > 1 ? std::sqrt(ss / static_cast<double>(n - 1)) : 0.0;
  return json{{"mean", mean}, {"std", sd}, {"n", n}};
}

json Summarize(const std::vector<RunRecord>& runs) {
  std::map<std::string, std::map<std::string, std::vector<const RunRecord*>>> by;
  std::set<std::string> methods;
  std::set<std::int64_t> seeds;
  std::vector<std::string> order;  // plans as the runs first name them (the command's order)
  int failed = 0;
  for (const auto& r : runs) {
    if (by.count(r.plan) == 0) order.push_back(r.plan);
    by[r.plan][r.method].push_back(&r);
    methods.insert(r.method);
    seeds.insert(r.seed);
    failed += r.failed ? 1 : 0;
  }
  json plans = json::object();
  for (const auto& [plan, per_method] : by) {
    json ms = json::object();
    for (const auto& [method, list] : per_method) {
      json m = json::object();
      for (const auto& metric : SummaryMetrics()) {
        std::vector<double> values;
        for (const RunRecord* r : list) {
          double v;
          if (!r->failed && Value(r->metrics, metric, &v)) values.push_back(v);
        }
        m[metric] = Stat(values);
      }
      json failures = json::array();
      for (const RunRecord* r : list) {
        if (r->failed) failures.push_back({{"seed", r->seed}, {"reason", r->reason}, {"dir", r->dir}});
      }
      m["runs"] = list.size();
      m["failed"] = json{{"n", failures.size()}, {"runs", failures}};
      ms[method] = m;
    }
    json p{{"methods", ms}};
    if (ms.contains("ralc") && ms.contains("alcv2")) {
      json rel = json::object(), diff = json::object(), targets = json::object();
      for (const auto& metric : SummaryMetrics()) {
        double a, b;
        if (!Mean(ms["ralc"], metric, &a) || !Mean(ms["alcv2"], metric, &b)) continue;
        diff[metric] = a - b;
        if (b != 0) rel[metric] = (a - b) / std::abs(b);
      }
      for (const Target& t : Targets()) {
        json e{{"kind", KindName(t.kind)}, {"bound", t.bound}, {"paper", t.paper}};
        const bool relative = t.kind == Target::kRelativeAtMost;
        const json& source = relative ? rel : diff;
        if (!source.contains(t.metric)) {
          e["value"] = nullptr;
          e["met"] = false;
          e["missed_by"] = nullptr;
        } else {
          const double v = source[t.metric].get<double>();
          const double miss = t.kind == Target::kDifferenceAtLeast ? t.bound - v : v - t.bound;
          e["value"] = v;
          e["met"] = miss <= 0;
          e["missed_by"] = std::max(0.0, miss);
        }
        targets[t.metric] = e;
      }
      p["ralc_vs_alcv2"] = rel;
      p["ralc_minus_alcv2"] = diff;
      p["targets"] = targets;
    }
    plans[plan] = p;
  }
  return json{{"plans", plans},
              {"plan_order", order},
              {"methods", Ordered(methods)},
              {"seeds", std::vector<std::int64_t>(seeds.begin(), seeds.end())},
              {"runs", runs.size()},
              {"failed", failed}};
}

std::string SummaryCsv(const json& summary) {
  std::ostringstream out;
  out << "plan,method,metric,mean,std,n\n";
  auto num = [](const json& v) { return v.is_number() ? Format("%.6g", v.get<double>()) : std::string(); };
  for (const std::string& plan : PlanOrder(summary)) {
    const json& p = summary["plans"][plan];
    // Plan names come from file names: quote them when they need it.
    std::string name = plan;
    if (name.find_first_of(",\"\n") != std::string::npos) {
      std::string q = "\"";
      for (const char c : name) q += c == '"' ? std::string("\"\"") : std::string(1, c);
      name = q + "\"";
    }
    for (const auto& [method, m] : p.at("methods").items()) {
      for (const auto& metric : SummaryMetrics()) {
        const json& s = m.at(metric);
        out << name << "," << method << "," << metric << "," << num(s["mean"]) << "," << num(s["std"]) << ","
            << s["n"].get<int>() << "\n";
      }
      out << name << "," << method << ",failed," << m["failed"]["n"].get<int>() << ",," << m["runs"].get<int>() << "\n";
    }
    for (const char* row : {"ralc_vs_alcv2", "ralc_minus_alcv2"}) {
      if (!p.contains(row)) continue;
      for (const auto& [metric, v] : p[row].items())
        out << name << "," << row << "," << metric << "," << num(v) << ",,\n";
    }
  }
  return out.str();
}

std::string ReportMarkdown(const json& summary, const ReportInputs& inputs) {
  std::ostringstream out;
  out << "# `ralc bench explore`: R-ALC against ALCv2 mode\n\n";
  if (!inputs.created.empty()) out << "Made " << inputs.created << " with\n\n";
  if (!inputs.command.empty()) out << "```\n" << inputs.command << "\n```\n\n";
  out << summary["runs"].get<int>() << " runs (" << summary["failed"].get<int>() << " failed); seeds "
      << summary["seeds"].dump() << ". Each cell: mean ± std over the runs that finished "
      << "(n). R-ALC vs ALCv2: the relative change of the means (mIoU, mDTE: the difference). Targets from "
      << "issue #9; the paper's numbers from its figure.\n\n";
  const std::vector<std::string> shown = {
      "keyframes", "submaps", "pgo_time_mean_ms", "pgo_cpu_time_mean_ms", "duration_s", "miou",  "mdte_m",
      "coverage",  "ate_m",   "loop_closures",    "false_closures",       "collisions", "wall_s"};
  std::vector<std::string> methods;
  for (const auto& m : summary["methods"]) methods.push_back(m.get<std::string>());
  std::map<std::string, const Target*> targets;
  for (const Target& t : Targets()) targets[t.metric] = &t;

  for (const std::string& plan : PlanOrder(summary)) {
    const json& p = summary["plans"][plan];
    out << "## " << plan << "\n\n| metric |";
    for (const auto& m : methods) out << " " << m << " |";
    const bool versus = p.contains("ralc_vs_alcv2");
    if (versus) out << " R-ALC vs ALCv2 | target | paper | met |";
    out << "\n|---|";
    for (std::size_t i = 0; i < methods.size(); ++i) out << "---|";
    if (versus) out << "---|---|---|---|";
    out << "\n";
    for (const auto& metric : shown) {
      const Presentation& pr = Presentations().at(metric);
      out << "| " << pr.label << " |";
      for (const auto& m : methods) {
        if (!p["methods"].contains(m)) {
          out << " — |";
          continue;
        }
        const json& s = p["methods"][m][metric];
        if (!s["mean"].is_number()) {
          out << " n/a |";
          continue;
        }
        out << " " << Format(pr.format, s["mean"].get<double>()) << " ± " << Format(pr.format, s["std"].get<double>())
            << " (" << s["n"].get<int>() << ") |";
      }
      if (versus) {
        const bool difference = metric == "miou" || metric == "mdte_m";
        const json& src = difference ? p["ralc_minus_alcv2"] : p["ralc_vs_alcv2"];
        if (!src.contains(metric)) {
          out << " n/a |";
        } else if (difference) {
          out << " " << Format(metric == "miou" ? "%+.3f" : "%+.3f m", src[metric].get<double>()) << " |";
        } else {
          out << " " << Percent(src[metric].get<double>()) << " |";
        }
        const auto t = targets.find(metric);
        if (t == targets.end()) {
          out << " | | |";
        } else {
          const json& e = p["targets"][metric];
          const std::string bound = t->second->kind == Target::kRelativeAtMost ? "≤ " + Percent(t->second->bound)
                                    : t->second->kind == Target::kDifferenceAtLeast
                                        ? "≥ " + Format("%+.2f", t->second->bound)
                                        : "≤ " + Format("%+.2f m", t->second->bound);
          std::string met = "n/a";
          if (e["met"].get<bool>()) {
            met = "yes";
          } else if (e["missed_by"].is_number()) {
            const double by = e["missed_by"].get<double>();
            met = "**no**, by " +
                  (t->second->kind == Target::kRelativeAtMost ? Format("%.0f points", 100 * by) : Format("%.3f", by));
          }
          out << " " << bound << " | " << t->second->paper << " | " << met << " |";
        }
      }
      out << "\n";
    }
    bool any_failed = false;
    for (const auto& m : methods) {
      if (!p["methods"].contains(m)) continue;
      for (const auto& f : p["methods"][m]["failed"]["runs"]) {
        if (!any_failed) out << "\nFailed runs (not in the statistics):\n\n";
        any_failed = true;
        out << "- " << m << " seed " << f["seed"].get<std::int64_t>() << ": " << f["reason"].get<std::string>() << " ("
            << f["dir"].get<std::string>() << ")\n";
      }
    }
    out << "\n";
  }
  if (!inputs.figures.empty()) {
    out << "## Figures\n\n";
    for (const auto& f : inputs.figures) out << "![" << f << "](" << f << ")\n\n";
  }
  return out.str();
}

}  // namespace ralc::evaluation::bench
