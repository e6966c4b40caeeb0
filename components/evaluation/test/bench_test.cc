#include "components/evaluation/core/bench.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ralc::evaluation::bench {
namespace {

using nlohmann::json;

RunRecord MakeRun(const std::string& plan, const std::string& method, int seed, double keyframes, double miou,
                  double duration) {
  RunRecord r;
  r.plan = plan;
  r.method = method;
  r.seed = seed;
  r.dir = "runs/" + plan + "_" + method + "_s" + std::to_string(seed);
  r.metrics = json{{"keyframes_final", keyframes},
                   {"keyframes_created", keyframes * 10},
                   {"submaps", keyframes / 2},
                   {"pgo_time_mean_ms", keyframes / 100},
                   {"duration_s", duration},
                   {"miou", miou},
                   {"mdte_m", 0.01},
                   {"finished", true}};
  return r;
}

TEST(BenchStat, MeanSampleStdAndCount) {
  const json s = Stat({1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(s["mean"].get<double>(), 2.5);
  EXPECT_NEAR(s["std"].get<double>(), std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_EQ(s["n"].get<int>(), 4);
  EXPECT_DOUBLE_EQ(Stat({7})["std"].get<double>(), 0.0);
  EXPECT_TRUE(Stat({})["mean"].is_null());
  EXPECT_EQ(Stat({})["n"].get<int>(), 0);
}

TEST(BenchSummary, StatisticsPerPlanAndMethodAndTheComparison) {
  std::vector<RunRecord> runs = {MakeRun("home", "ralc", 1, 50, 0.90, 800), MakeRun("home", "ralc", 2, 70, 0.88, 1000),
                                 MakeRun("home", "alcv2", 1, 1000, 0.89, 1000),
                                 MakeRun("home", "alcv2", 2, 1400, 0.91, 1200),
                                 MakeRun("office", "frontier", 1, 700, 0.85, 700)};
  const json s = Summarize(runs);
  EXPECT_EQ(s["runs"].get<int>(), 5);
  EXPECT_EQ(s["failed"].get<int>(), 0);
  EXPECT_EQ(s["methods"], json({"ralc", "alcv2", "frontier"}));
  EXPECT_EQ(s["seeds"], json({1, 2}));
  const json& home = s["plans"]["home"];
  // "keyframes" is keyframes_final.
  EXPECT_DOUBLE_EQ(home["methods"]["ralc"]["keyframes"]["mean"].get<double>(), 60);
  EXPECT_DOUBLE_EQ(home["methods"]["ralc"]["keyframes_final"]["mean"].get<double>(), 60);
  EXPECT_EQ(home["methods"]["alcv2"]["keyframes"]["n"].get<int>(), 2);
  // Relative change of the means: 60 against 1200 is -95%.
  EXPECT_NEAR(home["ralc_vs_alcv2"]["keyframes"].get<double>(), -0.95, 1e-12);
  EXPECT_NEAR(home["ralc_vs_alcv2"]["duration_s"].get<double>(), (900.0 - 1100.0) / 1100.0, 1e-12);
  EXPECT_NEAR(home["ralc_minus_alcv2"]["miou"].get<double>(), -0.01, 1e-12);
  // Targets: keyframes met; duration -18% met (<= -15%); mIoU -0.01 met (>= -0.02).
  EXPECT_TRUE(home["targets"]["keyframes"]["met"].get<bool>());
  EXPECT_TRUE(home["targets"]["duration_s"]["met"].get<bool>());
  EXPECT_TRUE(home["targets"]["miou"]["met"].get<bool>());
  EXPECT_DOUBLE_EQ(home["targets"]["keyframes"]["missed_by"].get<double>(), 0);
  // No ALCv2 on the office: no comparison there.
  EXPECT_FALSE(s["plans"]["office"].contains("ralc_vs_alcv2"));
  EXPECT_FALSE(s["plans"]["office"].contains("targets"));
}

TEST(BenchSummary, AMissedTargetSaysByHowMuch) {
  // Submaps 25 against 600: fine; duration 1300 against 1000: +30%, 45 points over -15%; mIoU 0.80
  // against 0.90: 0.08 below -0.02; mDTE 0.05 against 0.01: 0.02 over +0.02.
  RunRecord a = MakeRun("p", "ralc", 1, 50, 0.80, 1300), b = MakeRun("p", "alcv2", 1, 1200, 0.90, 1000);
  a.metrics["mdte_m"] = 0.05;
  const json t = Summarize({a, b})["plans"]["p"]["targets"];
  EXPECT_FALSE(t["duration_s"]["met"].get<bool>());
  EXPECT_NEAR(t["duration_s"]["value"].get<double>(), 0.30, 1e-12);
  EXPECT_NEAR(t["duration_s"]["missed_by"].get<double>(), 0.45, 1e-12);
  EXPECT_FALSE(t["miou"]["met"].get<bool>());
  EXPECT_NEAR(t["miou"]["missed_by"].get<double>(), 0.08, 1e-12);
  EXPECT_FALSE(t["mdte_m"]["met"].get<bool>());
  EXPECT_NEAR(t["mdte_m"]["missed_by"].get<double>(), 0.02, 1e-12);
  EXPECT_EQ(t["keyframes"]["paper"], "-85%");
}

TEST(BenchSummary, FailedRunsAreCountedWithTheirReasonsNeverAveraged) {
  RunRecord f = MakeRun("home", "ralc", 2, 5000, 0.1, 9999);
  f.failed = true;
  f.reason = "timeout: 3600 s of sim time";
  RunRecord g;  // no metrics at all
  g.plan = "home";
  g.method = "alcv2";
  g.seed = 1;
  g.failed = true;
  g.reason = "exit code 1, no metrics.json";
  const json s = Summarize({MakeRun("home", "ralc", 1, 50, 0.9, 800), f, g});
  EXPECT_EQ(s["failed"].get<int>(), 2);
  const json& ralc = s["plans"]["home"]["methods"]["ralc"];
  EXPECT_EQ(ralc["runs"].get<int>(), 2);
  EXPECT_EQ(ralc["failed"]["n"].get<int>(), 1);
  EXPECT_EQ(ralc["failed"]["runs"][0]["reason"], "timeout: 3600 s of sim time");
  EXPECT_EQ(ralc["failed"]["runs"][0]["seed"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(ralc["keyframes"]["mean"].get<double>(), 50);
  EXPECT_EQ(ralc["keyframes"]["n"].get<int>(), 1);
  // Every ALCv2 run failed: no statistics, no comparison values, the targets not met.
  const json& alcv2 = s["plans"]["home"]["methods"]["alcv2"];
  EXPECT_TRUE(alcv2["keyframes"]["mean"].is_null());
  EXPECT_FALSE(s["plans"]["home"]["ralc_vs_alcv2"].contains("keyframes"));
  EXPECT_FALSE(s["plans"]["home"]["targets"]["keyframes"]["met"].get<bool>());
  EXPECT_TRUE(s["plans"]["home"]["targets"]["keyframes"]["value"].is_null());
}

TEST(BenchSummary, NonNumbersAndMissingKeysAreLeftOutOfThatMetricOnly) {
  RunRecord a = MakeRun("p", "ralc", 1, 50, 0.9, 800), b = MakeRun("p", "ralc", 2, 70, 0.9, 900);
  a.metrics["miou"] = "n/a";
  b.metrics.erase("submaps");
  const json m = Summarize({a, b})["plans"]["p"]["methods"]["ralc"];
  EXPECT_EQ(m["miou"]["n"].get<int>(), 1);
  EXPECT_EQ(m["submaps"]["n"].get<int>(), 1);
  EXPECT_EQ(m["keyframes"]["n"].get<int>(), 2);
  EXPECT_EQ(m["coverage"]["n"].get<int>(), 0);
}

TEST(BenchSummary, CsvHasEveryStatisticAndTheComparison) {
  const json s = Summarize({MakeRun("home", "ralc", 1, 50, 0.9, 800), MakeRun("home", "alcv2", 1, 1000, 0.9, 1000)});
  const std::string csv = SummaryCsv(s);
  EXPECT_EQ(csv.rfind("plan,method,metric,mean,std,n\n", 0), 0u);
  EXPECT_NE(csv.find("home,ralc,keyframes,50,0,1\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("home,alcv2,duration_s,1000,0,1\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("home,ralc_vs_alcv2,keyframes,-0.95,,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("home,ralc,failed,0,,1\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("home,ralc,coverage,,,0\n"), std::string::npos) << csv;
  // A plan name that needs quoting.
  EXPECT_NE(SummaryCsv(Summarize({MakeRun("a,b", "ralc", 1, 1, 1, 1)})).find("\"a,b\",ralc,"), std::string::npos);
}

TEST(BenchReport, TablesNextToThePaperWithMissesAndFailures) {
  RunRecord f = MakeRun("home", "alcv2", 2, 1, 1, 1);
  f.failed = true;
  f.reason = "collided";
  const json s =
      Summarize({MakeRun("home", "ralc", 1, 50, 0.85, 1300), MakeRun("home", "alcv2", 1, 1000, 0.9, 1000), f});
  const std::string md = ReportMarkdown(s, {"ralc bench explore --plans home", "2026-12-18", {"figures/bars.png"}});
  EXPECT_NE(md.find("ralc bench explore --plans home"), std::string::npos);
  EXPECT_NE(md.find("## home"), std::string::npos);
  EXPECT_NE(md.find("| keyframes (final) | 50 ± 0 (1) | 1000 ± 0 (1) | -95% | ≤ -85% | -85% | yes |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| duration (s, sim) | 1300 ± 0 (1) | 1000 ± 0 (1) | +30% | ≤ -15% | -10...-15% | **no**, by 45 "
                    "points |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| mIoU | 0.850 ± 0.000 (1) | 0.900 ± 0.000 (1) | -0.050 | ≥ -0.02 |"), std::string::npos) << md;
  EXPECT_NE(md.find("- alcv2 seed 2: collided"), std::string::npos) << md;
  EXPECT_NE(md.find("![figures/bars.png](figures/bars.png)"), std::string::npos);
}

TEST(BenchReport, OneFalseClosureInThreeRunsShows) {
  std::vector<RunRecord> runs;
  for (int seed = 1; seed <= 3; ++seed) {
    runs.push_back(MakeRun("p", "ralc", seed, 50, 0.9, 800));
    runs.back().metrics["false_closures"] = seed == 3 ? 1 : 0;
    runs.back().metrics["collisions"] = 0;
  }
  const std::string md = ReportMarkdown(Summarize(runs), {"ralc bench explore --plans p", "2026-12-25", {}});
  EXPECT_NE(md.find("| false closures | 0.33 ± 0.58 (3) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| collisions | 0.00 ± 0.00 (3) |"), std::string::npos) << md;
}

TEST(BenchReport, PlansFollowTheCommandsOrderNotTheirNames) {
  const json s = Summarize({MakeRun("zeta", "ralc", 1, 50, 0.9, 800), MakeRun("alpha", "ralc", 1, 60, 0.9, 900),
                            MakeRun("zeta", "alcv2", 1, 900, 0.9, 900)});
  EXPECT_EQ(s["plan_order"], json({"zeta", "alpha"}));
  const std::string md = ReportMarkdown(s, {});
  ASSERT_NE(md.find("## zeta"), std::string::npos);
  ASSERT_NE(md.find("## alpha"), std::string::npos);
  EXPECT_LT(md.find("## zeta"), md.find("## alpha"));
  const std::string csv = SummaryCsv(s);
  EXPECT_LT(csv.find("zeta,"), csv.find("alpha,"));
  // A summary without the order (an older summary.json): by name, nothing lost.
  json old = s;
  old.erase("plan_order");
  const std::string by_name = ReportMarkdown(old, {});
  EXPECT_LT(by_name.find("## alpha"), by_name.find("## zeta"));
}

// The PGO CPU time is compared like the wall time.
TEST(BenchSummary, PgoCpuTimeHasItsTarget) {
  RunRecord a = MakeRun("home", "ralc", 1, 50, 0.9, 800), b = MakeRun("home", "alcv2", 1, 1000, 0.9, 1000);
  a.metrics["pgo_cpu_time_mean_ms"] = 1.0;
  b.metrics["pgo_cpu_time_mean_ms"] = 4.0;
  const json t = Summarize({a, b})["plans"]["home"]["targets"]["pgo_cpu_time_mean_ms"];
  EXPECT_NEAR(t["value"].get<double>(), -0.75, 1e-12);
  EXPECT_FALSE(t["met"].get<bool>());
  EXPECT_NEAR(t["missed_by"].get<double>(), 0.05, 1e-12);
}

}  // namespace
}  // namespace ralc::evaluation::bench
