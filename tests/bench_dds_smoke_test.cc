// A short run of `ralc bench dds --json`: both modes measured, the closing JSON line well formed. The
// ratio target itself is checked by the benchmark command, not here (timing in a loaded CI is noise).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "tests/support/harness.h"

namespace ralc {
namespace {

TEST(BenchDds, PrintsBothModesAndAJsonLine) {
  const auto r = ralc::testing::Run(ralc::testing::Bin("ralc"),
                                    {"bench", "dds", "--json", "--samples", "60", "--large-samples", "20", "--rounds",
                                     "2", "--domain", std::to_string(ralc::testing::TestDomain())},
                                    150);
  ASSERT_EQ(r.status.code, 0) << r.output;
  const auto lines = ralc::testing::Lines(r.output);
  ASSERT_FALSE(lines.empty());
  const auto j = nlohmann::json::parse(lines.back());
  for (const char* key : {"ratio_small", "ratio_large"}) {
    const double v = j.at(key);
    EXPECT_TRUE(std::isfinite(v) && v > 0.1 && v < 10.0) << key << " = " << v;
  }
  for (const char* size : {"small", "large"}) {
    for (const char* mode : {"typed", "raw"}) {
      const auto& s = j.at(size).at(mode);
      EXPECT_GE(s.at("n").get<int>(), 20) << size << " " << mode;
      EXPECT_EQ(s.at("lost").get<int>(), 0) << size << " " << mode;
      EXPECT_GT(s.at("median_us").get<double>(), 0.0);
      EXPECT_GE(s.at("p99_us").get<double>(), s.at("median_us").get<double>());
    }
  }
  EXPECT_EQ(j.at("large").at("bytes").get<int>(), 1 << 20);
  EXPECT_NE(r.output.find("ratio (typed median / raw median)"), std::string::npos);
}

}  // namespace
}  // namespace ralc
