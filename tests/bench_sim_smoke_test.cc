// A short `ralc bench sim --json`: every sensor produced at its rate and the JSON line is complete. The
// real-time-factor target is checked by the benchmark command, not here.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/harness.h"

namespace ralc {
namespace {

TEST(BenchSim, ReportsRateAndSensorCounts) {
  const auto r = ralc::testing::Run(ralc::testing::Bin("ralc"),
                                    {"bench", "sim", "--plan", "office", "--seconds", "20", "--json"}, 120);
  ASSERT_EQ(r.status.code, 0) << r.output;
  const auto j = nlohmann::json::parse(ralc::testing::Lines(r.output).back());
  EXPECT_GT(j.at("rtf").get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j.at("sim_seconds").get<double>(), 20.0);
  EXPECT_EQ(j.at("imu").get<int>(), 2000);
  EXPECT_EQ(j.at("wheels").get<int>(), 1000);
  EXPECT_EQ(j.at("depth").get<int>(), 200);
  EXPECT_EQ(j.at("features").get<int>(), 200);
  EXPECT_GT(j.at("observations").get<int>(), 200) << "the camera should see landmarks while wandering";
  EXPECT_EQ(j.at("plan").get<std::string>(), "office");
}

}  // namespace
}  // namespace ralc
