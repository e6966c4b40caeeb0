#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "components/common/core/errors.h"
#include "components/common/core/files.h"
#include "components/common/core/logging.h"
#include "components/common/core/payload.h"
#include "components/common/core/stats.h"
#include "components/common/core/status.h"

namespace ralc::common {
namespace {

TEST(Files, ReplaceFileSwapsTheWholeContentAndLeavesNoTemporary) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("ralc_files_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "out.csv").string();
  auto read = [&] {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  ReplaceFile(path, "a long first version\n");
  EXPECT_EQ(read(), "a long first version\n");
  ReplaceFile(path, "short\n");
  EXPECT_EQ(read(), "short\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  EXPECT_THROW(ReplaceFile((dir / "missing" / "x.csv").string(), "x"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(Stats, QuantilesInterpolateLikeNumpy) {
  const std::vector<double> v{1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 4.0);
  EXPECT_NEAR(Quantile(v, 0.99), 3.97, 1e-12);
}

TEST(Stats, SummarySortsItsInput) {
  const auto s = Summarize({5, 1, 3});
  EXPECT_EQ(s.count, 3u);
  EXPECT_DOUBLE_EQ(s.median, 3);
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 5);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_EQ(Summarize({}).count, 0u);
}

TEST(Payload, DetectsAnyChangedByte) {
  auto p = MakeTestPayload(42, 1000);
  EXPECT_TRUE(CheckTestPayload(42, p));
  EXPECT_FALSE(CheckTestPayload(43, p));
  p[500] ^= 1;
  EXPECT_FALSE(CheckTestPayload(42, p));
  EXPECT_NE(MakeTestPayload(1, 64), MakeTestPayload(2, 64));
  const std::uint8_t abc[] = {'a', 'b', 'c'};
  EXPECT_EQ(Fnv1a32(abc, 3), 0x1A47E90Bu);  // FNV-1a 32 reference value of "abc"
}

TEST(Errors, InputErrorFormatsFileLineKey) {
  EXPECT_STREQ(InputError("a.yaml", "k", "bad", 3).what(), "a.yaml:3: key 'k': bad");
  EXPECT_STREQ(InputError("", "--domain", "bad").what(), "command line: key '--domain': bad");
  EXPECT_STREQ(InputError("f.xml", "", "missing").what(), "f.xml: missing");
}

TEST(Logging, ParsesLevelsAndRejectsOthers) {
  EXPECT_EQ(ParseLogLevel("debug"), spdlog::level::debug);
  EXPECT_EQ(ParseLogLevel("off"), spdlog::level::off);
  EXPECT_THROW(ParseLogLevel("verbose"), InputError);
}

TEST(Status, HealthReportKeepsLatest) {
  HealthReport h;
  EXPECT_EQ(h.Get().severity, Severity::kOk);
  h.Set(Severity::kWarn, "slow");
  EXPECT_EQ(h.Get().severity, Severity::kWarn);
  EXPECT_EQ(h.Get().message, "slow");
  EXPECT_STREQ(ToString(ComponentState::kActive), "active");
  EXPECT_STREQ(ToString(Severity::kFatal), "fatal");
}

}  // namespace
}  // namespace ralc::common
