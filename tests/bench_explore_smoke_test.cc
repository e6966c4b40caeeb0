// `ralc bench explore` end to end, small (issue #9's CI smoke bench): one small plan, one seed, R-ALC and
// ALCv2 mode; the summary, CSV, report and figures are there and consistent with the runs' metrics, and
// --report-only / --skip-done summarise without running again.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/harness.h"

namespace ralc {
namespace {

using ralc::testing::Bin;
using ralc::testing::ReadFile;
using ralc::testing::TempDir;
using ralc::testing::TestDomain;
namespace fs = std::filesystem;

bool IsPng(const std::string& path) { return ReadFile(path).rfind("\x89PNG\r\n\x1a\n", 0) == 0; }

TEST(BenchExploreSmoke, TwoMethodsOnASmallPlan) {
  TempDir dir;
  const std::string out = dir.path() + "/bench";
  const auto shm_before = ralc::testing::ShmFiles();
  const auto r = ralc::testing::Run(Bin("ralc"),
                                    {"bench", "explore", "--plans", "two_rooms", "--methods", "ralc,alcv2", "--seeds",
                                     "1", "--out", out, "--domain", std::to_string(TestDomain())},
                                    400);
  std::printf("%s", r.output.c_str());
  ASSERT_EQ(r.status.code, 0) << r.output;

  const auto s = nlohmann::json::parse(ReadFile(out + "/summary.json"));
  EXPECT_EQ(s["runs"].get<int>(), 2);
  EXPECT_EQ(s["failed"].get<int>(), 0);
  const auto& p = s["plans"]["two_rooms"];
  for (const char* method : {"ralc", "alcv2"}) {
    const auto& m = p["methods"][method];
    // Each statistic is the run's own value (one seed).
    const auto metrics =
        nlohmann::json::parse(ReadFile(out + "/runs/two_rooms_" + std::string(method) + "_s1/metrics.json"));
    for (const char* key : {"duration_s", "submaps", "pgo_time_mean_ms", "miou", "mdte_m", "coverage"}) {
      ASSERT_TRUE(m[key]["mean"].is_number()) << method << " " << key;
      EXPECT_DOUBLE_EQ(m[key]["mean"].get<double>(), metrics[key].get<double>()) << method << " " << key;
      EXPECT_EQ(m[key]["n"].get<int>(), 1);
    }
    EXPECT_DOUBLE_EQ(m["keyframes"]["mean"].get<double>(), metrics["keyframes_final"].get<double>());
    EXPECT_GE(m["coverage"]["mean"].get<double>(), 0.95) << method;
  }
  // R-ALC against ALCv2 mode, and the targets with their verdicts.
  const double ralc_kf = p["methods"]["ralc"]["keyframes"]["mean"].get<double>();
  const double alcv2_kf = p["methods"]["alcv2"]["keyframes"]["mean"].get<double>();
  EXPECT_NEAR(p["ralc_vs_alcv2"]["keyframes"].get<double>(), (ralc_kf - alcv2_kf) / alcv2_kf, 1e-9);
  EXPECT_LT(ralc_kf, alcv2_kf) << "marginalization leaves fewer keyframes";
  for (const char* t : {"keyframes", "submaps", "pgo_time_mean_ms", "duration_s", "miou", "mdte_m"}) {
    EXPECT_TRUE(p["targets"][t]["met"].is_boolean()) << t;
  }

  const std::string csv = ReadFile(out + "/summary.csv");
  EXPECT_EQ(csv.rfind("plan,method,metric,mean,std,n\n", 0), 0u);
  EXPECT_NE(csv.find("two_rooms,ralc_vs_alcv2,keyframes,"), std::string::npos);
  const std::string report = ReadFile(out + "/report.md");
  EXPECT_NE(report.find("| keyframes (final) |"), std::string::npos) << report;
  EXPECT_NE(report.find("-85%"), std::string::npos);
  for (const char* f : {"bars.png", "coverage.png", "pgo_time.png", "overlay_two_rooms.png"}) {
    EXPECT_TRUE(IsPng(out + "/figures/" + f)) << f;
    EXPECT_NE(report.find(std::string("figures/") + f), std::string::npos) << f;
  }
  // The runs' reports carry what the figures need.
  const auto explorer = nlohmann::json::parse(ReadFile(out + "/runs/two_rooms_ralc_s1/explorer.json"));
  EXPECT_GT(explorer["timeline"].size(), 10u);
  const auto graph = nlohmann::json::parse(ReadFile(out + "/runs/two_rooms_ralc_s1/pose_graph.json"));
  EXPECT_GT(graph["optimization_log"].size(), 0u);

  // Again with --skip-done: nothing runs, the same summary.
  auto again = ralc::testing::Run(Bin("ralc"),
                                  {"bench", "explore", "--plans", "two_rooms", "--methods", "ralc,alcv2", "--seeds",
                                   "1", "--out", out, "--skip-done", "--domain", std::to_string(TestDomain())},
                                  60);
  EXPECT_EQ(again.status.code, 0) << again.output;
  EXPECT_NE(again.output.find("2 runs (1 plans x 2 methods x 1 seeds), 0 to run"), std::string::npos) << again.output;
  const auto s2 = nlohmann::json::parse(ReadFile(out + "/summary.json"));
  EXPECT_EQ(s2["plans"], s["plans"]);
  // --report-only with a seed never run: counted as failed with its reason, exit 1.
  again = ralc::testing::Run(Bin("ralc"),
                             {"bench", "explore", "--plans", "two_rooms", "--methods", "ralc,alcv2", "--seeds", "2",
                              "--out", out, "--report-only"},
                             60);
  EXPECT_EQ(again.status.code, 1) << again.output;
  const auto s3 = nlohmann::json::parse(ReadFile(out + "/summary.json"));
  EXPECT_EQ(s3["failed"].get<int>(), 2);
  EXPECT_EQ(s3["plans"]["two_rooms"]["methods"]["ralc"]["failed"]["n"].get<int>(), 1);
  EXPECT_NE(
      s3["plans"]["two_rooms"]["methods"]["ralc"]["failed"]["runs"][0]["reason"].get<std::string>().find("not run"),
      std::string::npos);
  EXPECT_EQ(s3["plans"]["two_rooms"]["methods"]["ralc"]["keyframes"]["n"].get<int>(), 1);

  // Bad input: nothing runs, exit 2, one line naming the flag.
  const auto bad = ralc::testing::Run(Bin("ralc"), {"bench", "explore", "--methods", "ralc,nope", "--out", out}, 30);
  EXPECT_EQ(bad.status.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--methods"), std::string::npos) << bad.output;
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain()), std::vector<std::string>{});
}

}  // namespace
}  // namespace ralc
