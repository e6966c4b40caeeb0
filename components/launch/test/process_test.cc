#include "components/launch/core/process.h"

#include <gtest/gtest.h>
#include <signal.h>

namespace ralc::launch {
namespace {

TEST(Process, CollectsOutputAndExitCode) {
  const auto r = RunToCompletion({"sh", {"-c", "echo out; echo err >&2; exit 3"}, {}}, 10);
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.status.code, 3);
  EXPECT_FALSE(r.status.success());
  EXPECT_NE(r.output.find("out"), std::string::npos);
  EXPECT_NE(r.output.find("err"), std::string::npos);
  EXPECT_EQ(r.stdout_text, "out\n");
}

TEST(Process, PassesEnvironment) {
  const auto r = RunToCompletion({"sh", {"-c", "echo value=$RALC_TEST_VAR"}, {{"RALC_TEST_VAR", "42"}}}, 10);
  EXPECT_NE(r.output.find("value=42"), std::string::npos);
}

TEST(Process, ExecFailureIsReportedToTheParent) {
  EXPECT_THROW(ChildProcess({"/nonexistent/program", {}, {}}), std::runtime_error);
}

TEST(Process, TimeoutKills) {
  const auto r = RunToCompletion({"sleep", {"30"}, {}}, 0.3);
  EXPECT_TRUE(r.timed_out);
  EXPECT_TRUE(r.status.signaled);
}

TEST(Process, SignalReachesTheWholeGroup) {
  ChildProcess child({"sh", {"-c", "sleep 30 & sleep 30; wait"}, {}});
  EXPECT_FALSE(child.Poll().has_value());
  child.Signal(SIGTERM);
  const auto status = child.Wait(5.0);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(status->signaled);
  EXPECT_EQ(status->code, SIGTERM);
  EXPECT_NE(status->ToString().find("signal 15"), std::string::npos);
}

TEST(LineBuffer, SplitsAcrossChunksAndFlushesTheRest) {
  LineBuffer b;
  EXPECT_TRUE(b.Feed("ab", 2).empty());
  EXPECT_EQ(b.Feed("c\nde\nf", 6), (std::vector<std::string>{"abc", "de"}));
  EXPECT_EQ(b.Flush(), std::optional<std::string>("f"));
  EXPECT_FALSE(b.Flush().has_value());
}

}  // namespace
}  // namespace ralc::launch
