// A short `ralc bench planners --json` on a small half-explored map: the three variants ran, the planner
// found the frontier, and a costmap and wavefront rebuilt in kept storage equal new ones. The speed itself
// is the benchmark command's to report (docs/benchmarks.md), not checked here.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/harness.h"

namespace ralc {
namespace {

// 80 x 60 cells at 5 cm: a walled room, its east third unknown (map_server trinary: 0 occupied, 254
// free, 205 unknown).
std::string HalfExploredPgm() {
  const int w = 80, h = 60;
  std::string pgm = "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const bool wall = r == 0 || c == 0 || r == h - 1 || c == w - 1;
      pgm.push_back(static_cast<char>(c > 2 * w / 3 ? 205 : wall ? 0 : 254));
    }
  }
  return pgm;
}

TEST(BenchPlanners, TimesEveryVariantAndFindsTheFrontier) {
  ralc::testing::TempDir dir;
  dir.Write("map.pgm", HalfExploredPgm());
  const std::string yaml =
      dir.Write("map.yaml",
                "image: map.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
                "free_thresh: 0.196\n");
  const auto r = ralc::testing::Run(ralc::testing::Bin("ralc"),
                                    {"bench", "planners", yaml, "--at", "1.0", "1.5", "--cycles", "3", "--json"}, 120);
  ASSERT_EQ(r.status.code, 0) << r.output;
  EXPECT_NE(r.output.find("the planner's outcome: target"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(ralc::testing::Lines(r.output).back());
  ASSERT_EQ(j.size(), 1u);
  const auto& m = j.at(0);
  EXPECT_EQ(m.at("cells").get<int>(), 80 * 60);
  EXPECT_TRUE(m.at("same").get<bool>());
  for (const char* key :
       {"plan_kept_ms", "plan_new_ms", "plan_new_trimmed_ms", "costmap_kept_ms", "dijkstra_kept_ms"}) {
    EXPECT_GT(m.at(key).get<double>(), 0.0) << key;
  }
}

TEST(BenchPlanners, AMissingMapIsABadInput) {
  const auto r = ralc::testing::Run(ralc::testing::Bin("ralc"), {"bench", "planners", "/nonexistent/map.yaml"}, 60);
  EXPECT_EQ(r.status.code, 2) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/map.yaml"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace ralc
