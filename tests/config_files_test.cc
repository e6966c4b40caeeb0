// Every shipped configuration file loads: stacks (with their components' configs), component configs
// (deploy/config/<component>[.<variant>].yaml) and XML profiles. And the topic table is documented.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "components/common/core/topics.h"
#include "components/launch/core/launcher.h"
#include "tests/support/harness.h"

namespace ralc {
namespace {

namespace fs = std::filesystem;
using ralc::testing::Bin;
using ralc::testing::SourcePath;

std::vector<std::string> Files(const std::string& dir, const std::string& ext) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(SourcePath(dir))) {
    if (e.path().extension() == ext) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

class NoHeartbeats : public launch::HeartbeatSource {
 public:
  std::optional<launch::Heartbeat> Latest(const std::string&, int) const override { return std::nullopt; }
  std::optional<launch::Heartbeat> LatestNamed(const std::string&) const override { return std::nullopt; }
};

TEST(ConfigFiles, EveryStackLoadsAndItsComponentsAcceptTheirConfigs) {
  const auto stacks = Files("deploy/stacks", ".yaml");
  ASSERT_FALSE(stacks.empty());
  NoHeartbeats hb;
  for (const auto& f : stacks) {
    SCOPED_TRACE(f);
    launch::StackSpec stack;
    ASSERT_NO_THROW(stack = launch::LoadStack(f));
    launch::LaunchOptions options;
    options.bin_dir = ralc::testing::BinDir();
    options.domain = ralc::testing::TestDomain();
    launch::Launcher launcher(stack, options, hb);
    EXPECT_NO_THROW(launcher.ValidateConfigs());
  }
}

TEST(ConfigFiles, EveryComponentConfigIsValidForItsComponent) {
  const auto configs = Files("deploy/config", ".yaml");
  ASSERT_FALSE(configs.empty());
  for (const auto& f : configs) {
    SCOPED_TRACE(f);
    const std::string stem = fs::path(f).stem().string();
    const std::string component = stem.substr(0, stem.find('.'));
    const std::string bin = Bin("ralc_" + component);
    ASSERT_TRUE(fs::exists(bin)) << "config " << f << " names no component (expected " << bin << ")";
    const auto r = ralc::testing::Run(bin, {"--config", f, "--check-config"}, 30);
    EXPECT_EQ(r.status.code, 0) << r.output;
  }
}

TEST(ConfigFiles, EveryXmlProfileDefinesTheParticipantAndAllQosProfiles) {
  const auto profiles = Files("deploy/profiles", ".xml");
  ASSERT_FALSE(profiles.empty());
  bool has_localhost = false;
  for (const auto& f : profiles) {
    SCOPED_TRACE(f);
    has_localhost = has_localhost || fs::path(f).filename() == "localhost.xml";
    const auto r = ralc::testing::Run(Bin("ralc"), {"profile", "check", f}, 30);
    EXPECT_EQ(r.status.code, 0) << r.output;
  }
  EXPECT_TRUE(has_localhost);
}

TEST(ConfigFiles, DefaultProfileIsLocalhostOnly) {
  std::ifstream in(SourcePath("deploy/profiles/localhost.xml"));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string xml = ss.str();
  EXPECT_NE(xml.find("<useBuiltinTransports>false</useBuiltinTransports>"), std::string::npos);
  EXPECT_NE(xml.find("<interfaceWhiteList>"), std::string::npos);
  // Every address the profile names is on the loopback.
  for (std::size_t pos = 0; (pos = xml.find("<address>", pos)) != std::string::npos; ++pos) {
    const auto end = xml.find("</address>", pos);
    EXPECT_EQ(xml.substr(pos + 9, end - pos - 9), "127.0.0.1");
  }
  EXPECT_NE(xml.find("<segment_size>4194304</segment_size>"), std::string::npos);
}

TEST(Topics, NamesAreUniqueAndEveryTopicIsDocumented) {
  std::ifstream in(SourcePath("docs/topics.md"));
  ASSERT_TRUE(in) << "docs/topics.md missing";
  std::map<std::string, std::string> rows;  // topic name -> its table row
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## ", 0) == 0) break;  // only the first table lists topics
    if (line.rfind("| `", 0) != 0) continue;
    const auto end = line.find('`', 3);
    rows[line.substr(3, end - 3)] = line;
  }
  std::set<std::string_view> names;
  for (const auto& t : common::topics::kAllTopics) {
    EXPECT_TRUE(names.insert(t.name).second) << "duplicate topic " << t.name;
    const auto it = rows.find(std::string(t.name));
    ASSERT_NE(it, rows.end()) << "topic " << t.name << " is not in docs/topics.md";
    EXPECT_NE(it->second.find(std::string(t.type)), std::string::npos) << it->second;
    EXPECT_NE(it->second.find(std::string(t.qos_profile)), std::string::npos) << it->second;
  }
  for (const auto& [name, row] : rows)
    EXPECT_EQ(names.count(name), 1u) << "docs/topics.md lists unknown topic " << name;
}

}  // namespace
}  // namespace ralc
