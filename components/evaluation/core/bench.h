#pragma once

// `ralc bench explore` (issue #9; docs/results.md): the runs of a benchmark summarised per plan and
// method, R-ALC against ALCv2 mode, the paper's targets checked, and the CSV and Markdown report written
// from the summary. Pure: the runs are given as their metrics.json contents.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ralc::evaluation::bench {

// One exploration of the benchmark.
struct RunRecord {
  std::string plan;    // the plan's name (the summary's key)
  std::string method;  // ralc, ralc-nomarg, alcv2, frontier
  std::int64_t seed = 0;
  std::string dir;         // its run directory
  bool failed = false;     // did not finish (or left no metrics): counted, never averaged
  std::string reason;      // why it failed
  nlohmann::json metrics;  // its metrics.json (may be empty or partial for a failed run)
};

// The metrics summarised, as metrics.json names them, plus "keyframes" (= keyframes_final).
const std::vector<std::string>& SummaryMetrics();

// The paper's claims as targets for R-ALC against ALCv2 mode (issue #9):
//   kRelativeAtMost:   (ralc - alcv2) / alcv2 <= bound   (e.g. keyframes <= -0.85)
//   kDifferenceAtLeast: ralc - alcv2 >= bound            (mIoU >= -0.02)
//   kDifferenceAtMost:  ralc - alcv2 <= bound            (mDTE <= +0.02 m)
struct Target {
  enum Kind { kRelativeAtMost, kDifferenceAtLeast, kDifferenceAtMost };
  std::string metric;
  Kind kind;
  double bound;
  std::string paper;  // the paper's number, as text
};
const std::vector<Target>& Targets();

// Mean, sample standard deviation (0 for one value) and count of `values`; mean and std null when empty.
nlohmann::json Stat(const std::vector<double>& values);

// The summary (summary.json):
//   {"plans": {PLAN: {"methods": {METHOD: {METRIC: {"mean", "std", "n"}, ...,
//                                          "runs": N, "failed": {"n": K, "runs": [{"seed", "reason", "dir"}]}}},
//                     "ralc_vs_alcv2": {METRIC: relative change},      (both methods present, alcv2 mean != 0)
//                     "ralc_minus_alcv2": {METRIC: difference},
//                     "targets": {METRIC: {"kind", "bound", "value", "met", "missed_by", "paper"}}}},
//    "plan_order": [PLAN, ...] (as the runs first name them), "methods": [...], "seeds": [...],
//    "runs": N, "failed": K}
// Failed runs count under "failed" and in "runs", never in the statistics. A metric a run does not have
// (or has as a non-number) is left out of that metric's statistics only.
nlohmann::json Summarize(const std::vector<RunRecord>& runs);

// summary.csv: plan,method,metric,mean,std,n, plans in "plan_order" (the methods' statistics, then per plan the rows
// "ralc_vs_alcv2" and "ralc_minus_alcv2" with the value in `mean`, and "failed" with its count).
std::string SummaryCsv(const nlohmann::json& summary);

// report.md: per plan ("plan_order") the table of every method next to the paper's numbers, the targets met or missed
// (by how much), the failed runs with their reasons, and the figures (paths relative to the report).
struct ReportInputs {
  std::string command;               // the command that made the benchmark
  std::string created;               // when, as text
  std::vector<std::string> figures;  // image paths relative to report.md, shown in order
};
std::string ReportMarkdown(const nlohmann::json& summary, const ReportInputs& inputs);

}  // namespace ralc::evaluation::bench
