// `cmake --install` into a fresh prefix: executables, configs, profiles, stacks, plans and the systemd
// unit templates (the prefix written into them), and an exploration run from the installed tree alone
// (its configs and profile from PREFIX/share/ralc, not the sources). On this test's own domain.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/harness.h"

namespace ralc {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(Install, IntoAPrefixAndRunFromIt) {
  ralc::testing::TempDir tmp;
  const fs::path prefix = fs::path(tmp.path()) / "opt/ralc";
  const std::string build_dir = fs::path(ralc::testing::BinDir()).parent_path().string();
  const auto install = ralc::testing::Run("cmake", {"--install", build_dir, "--prefix", prefix.string()}, 120);
  ASSERT_EQ(install.status.code, 0) << install.output;

  for (const char* f :
       {"bin/ralc", "bin/ralc_vio", "bin/ralc_sim_bridge", "bin/ralc_ros2_bridge", "share/ralc/config/vio.yaml",
        "share/ralc/profiles/localhost.xml", "share/ralc/stacks/ralc_robot_laptop.yaml",
        "share/ralc/plans/two_rooms.yaml", "share/ralc/systemd/ralc@.service", "share/ralc/systemd/ralc-stack@.service",
        "share/ralc/systemd/README"}) {
    EXPECT_TRUE(fs::exists(prefix / f)) << f;
  }
  EXPECT_FALSE(fs::exists(prefix / "bin/tests")) << "test binaries are not installed";
  const std::string unit = ReadAll(prefix / "share/ralc/systemd/ralc@.service");
  EXPECT_NE(unit.find("ExecStart=" + prefix.string() + "/bin/ralc_%i --config " + prefix.string() +
                      "/share/ralc/config/%i.yaml"),
            std::string::npos)
      << unit;
  EXPECT_NE(unit.find("Type=notify"), std::string::npos);
  EXPECT_NE(unit.find("WatchdogSec="), std::string::npos);
  EXPECT_NE(unit.find("Restart=on-failure"), std::string::npos);
  EXPECT_EQ(unit.find("@PREFIX@"), std::string::npos) << unit;
  const std::string stack_unit = ReadAll(prefix / "share/ralc/systemd/ralc-stack@.service");
  EXPECT_NE(stack_unit.find(prefix.string() + "/bin/ralc launch " + prefix.string() + "/share/ralc/stacks/%i.yaml"),
            std::string::npos)
      << stack_unit;

  // The installed ralc explores with the installed configs and profile.
  const fs::path out = fs::path(tmp.path()) / "run";
  const auto run = ralc::testing::Run((prefix / "bin/ralc").string(),
                                      {"explore", "--plan", "two_rooms", "--method", "frontier", "--lockstep",
                                       "--domain", std::to_string(ralc::testing::TestDomain(0)), "--out", out.string()},
                                      240, {{"RALC_CONFIG_DIR", ""}, {"RALC_DDS_PROFILE", ""}});
  EXPECT_EQ(run.status.code, 0) << run.output;
  const std::string stack = ReadAll(out / "stack.yaml");
  EXPECT_NE(stack.find(prefix.string() + "/share/ralc/config/vio.yaml"), std::string::npos) << stack;
  const std::string log = ReadAll(out / "explore.log");
  EXPECT_NE(log.find("profile " + prefix.string() + "/share/ralc/profiles/localhost.xml"), std::string::npos)
      << log.substr(0, 3000);
  EXPECT_TRUE(fs::exists(out / "metrics.json"));
}

}  // namespace
}  // namespace ralc
