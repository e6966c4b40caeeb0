// `ralc topic list|info|hz|bw` and `ralc node list` against real processes: a talker publishing 1 MB
// payloads at 20 Hz and a listener, each its own process, on this test's own domain.

#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "components/launch/core/process.h"
#include "components/monitor/core/mcap.h"
#include "tests/support/harness.h"

namespace ralc {
namespace {

using namespace std::chrono_literals;
using ralc::testing::Bin;
using ralc::testing::OutputWatcher;

constexpr int kPayload = 1'000'000;

// The last line of `text` that parses as a JSON object.
nlohmann::json LastJson(const std::string& text) {
  nlohmann::json last;
  for (const auto& line : ralc::testing::Lines(text)) {
    if (line.empty() || line[0] != '{') continue;
    last = nlohmann::json::parse(line, nullptr, false);
  }
  return last;
}

TEST(MonitorCli, TopicsRatesAndNodesOfRunningProcesses) {
  const int domain = ralc::testing::TestDomain(0);
  const std::string d = std::to_string(domain);
  const auto shm_before = ralc::testing::ShmFiles();
  // 1 MB at 20 Hz; slower in a sanitizer build, whose talker cannot keep 20 Hz (about 10 under TSan), so
  // that hz and bw are checked against what was sent.
  const double scale = ralc::testing::TimeScale();
  const double rate_hz = 20.0 / scale;
  const std::string runtime_s = std::to_string(static_cast<int>(90 * scale));
  {
    launch::ChildProcess talker({Bin("ralc_demo_talker"),
                                 {"--domain", d, "--name", "talker_1mb", "--set", "rate_hz=" + std::to_string(rate_hz),
                                  "--set", "samples=0", "--set", "payload_bytes=" + std::to_string(kPayload), "--set",
                                  "wait_for_listeners=0", "--max-runtime", runtime_s},
                                 {}});
    launch::ChildProcess listener(
        {Bin("ralc_demo_listener"), {"--domain", d, "--set", "expect=0", "--max-runtime", runtime_s}, {}});
    OutputWatcher talker_out(talker), listener_out(listener);
    ASSERT_FALSE(talker_out.WaitFor("active \\(domain", 20s).empty()) << talker_out.Text();
    ASSERT_FALSE(listener_out.WaitFor("active \\(domain", 20s).empty()) << listener_out.Text();

    // Discovery's time stretches with the build (2 s, the default, missed the 1 MB talker twice under ASan).
    const std::string discovery_s = std::to_string(2.0 * scale);
    const auto list =
        ralc::testing::Run(Bin("ralc"), {"topic", "list", "-v", "--wait", discovery_s, "--domain", d}, 30);
    EXPECT_EQ(list.status.code, 0) << list.output;
    EXPECT_NE(list.output.find("demo/chatter [ralc_msgs::BenchPayload] 1 publisher(s), 1 subscriber(s)"),
              std::string::npos)
        << list.output << "talker:\n"
        << talker_out.Text() << "listener:\n"
        << listener_out.Text();
    EXPECT_NE(list.output.find("system/status [ralc_msgs::ComponentStatus] 2 publisher(s)"), std::string::npos)
        << list.output;

    const auto info =
        ralc::testing::Run(Bin("ralc"), {"topic", "info", "demo/chatter", "--wait", discovery_s, "--domain", d}, 30);
    EXPECT_EQ(info.status.code, 0) << info.output;
    EXPECT_NE(info.output.find("Type: ralc_msgs::BenchPayload"), std::string::npos) << info.output;
    EXPECT_NE(info.output.find("QoS profile: ralc.stream"), std::string::npos) << info.output;
    EXPECT_NE(info.output.find("  talker_1mb: reliable, volatile"), std::string::npos) << info.output;
    EXPECT_NE(info.output.find("Subscription count: 1"), std::string::npos) << info.output;

    // hz and bw of the 1 MB topic: within 10% of the true figures.
    const auto hz = ralc::testing::Run(
        Bin("ralc"), {"topic", "hz", "demo/chatter", "-n", "60", "--window", "50", "--json", "--domain", d}, 60);
    EXPECT_EQ(hz.status.code, 0) << hz.output;
    const auto h = LastJson(hz.output);
    ASSERT_TRUE(h.is_object()) << hz.output;
    EXPECT_NEAR(h["rate_hz"].get<double>(), rate_hz, 0.1 * rate_hz) << hz.output;
    EXPECT_GE(h["mean_bytes"].get<double>(), kPayload);
    EXPECT_EQ(h["window"].get<int>(), 50);

    const auto bw =
        ralc::testing::Run(Bin("ralc"), {"topic", "bw", "demo/chatter", "-n", "40", "--json", "--domain", d}, 60);
    EXPECT_EQ(bw.status.code, 0) << bw.output;
    const auto b = LastJson(bw.output);
    ASSERT_TRUE(b.is_object()) << bw.output;
    EXPECT_NEAR(b["bytes_per_s"].get<double>(), rate_hz * kPayload, 0.1 * rate_hz * kPayload) << bw.output;

    const auto nodes = ralc::testing::Run(Bin("ralc"), {"node", "list", "--json", "--wait", "3", "--domain", d}, 30);
    EXPECT_EQ(nodes.status.code, 0) << nodes.output;
    const auto n = nlohmann::json::parse(nodes.stdout_text, nullptr, false);
    ASSERT_TRUE(n.is_array()) << nodes.output;
    std::map<std::string, nlohmann::json> by_name;
    for (const auto& row : n) by_name[row["name"].get<std::string>()] = row;
    ASSERT_EQ(by_name.count("talker_1mb"), 1u) << nodes.output;
    ASSERT_EQ(by_name.count("demo_listener"), 1u) << nodes.output;
    EXPECT_EQ(by_name["talker_1mb"]["pid"].get<int>(), talker.pid());
    EXPECT_EQ(by_name["demo_listener"]["pid"].get<int>(), listener.pid());
    EXPECT_EQ(by_name["talker_1mb"]["state"], "active");
    EXPECT_EQ(by_name["talker_1mb"]["restarts"], 0);

    // doctor: the localhost profile, both components on this build's IDL, every type as declared.
    const auto doctor = ralc::testing::Run(Bin("ralc"), {"doctor", "--json", "--domain", d}, 30);
    EXPECT_EQ(doctor.status.code, 0) << doctor.output;
    const auto dj = nlohmann::json::parse(doctor.stdout_text, nullptr, false);
    ASSERT_TRUE(dj.is_object()) << doctor.output;
    EXPECT_TRUE(dj["ok"].get<bool>()) << doctor.output;
    std::string findings;
    for (const auto& x : dj["findings"])
      findings += x["level"].get<std::string>() + " " + x["what"].get<std::string>() + "\n";
    EXPECT_NE(findings.find("ok localhost-only"), std::string::npos) << findings;
    EXPECT_NE(findings.find("ok 2 of 2 component(s) built from this IDL"), std::string::npos) << findings;
    EXPECT_NE(findings.find("ok every ralc topic carries the type this build declares"), std::string::npos) << findings;

    // echo decodes with the project's IDL read at run time: YAML by default, JSON and one field on request.
    const auto yaml = ralc::testing::Run(Bin("ralc"), {"topic", "echo", "demo/chatter", "--once", "--domain", d}, 30);
    EXPECT_EQ(yaml.status.code, 0) << yaml.output;
    EXPECT_NE(yaml.output.find("data: \"<sequence<octet>: " + std::to_string(kPayload) + " elements>\""),
              std::string::npos)
        << yaml.output.substr(0, 2000);
    EXPECT_NE(yaml.output.find("checksum: "), std::string::npos) << yaml.output.substr(0, 2000);
    const auto seqs = ralc::testing::Run(
        Bin("ralc"), {"topic", "echo", "demo/chatter", "-n", "3", "--json", "--field", "seq", "--domain", d}, 30);
    EXPECT_EQ(seqs.status.code, 0) << seqs.output;
    std::vector<long> seq;
    for (const auto& line : ralc::testing::Lines(seqs.output)) {
      if (!line.empty() && std::isdigit(static_cast<unsigned char>(line[0]))) seq.push_back(std::stol(line));
    }
    ASSERT_EQ(seq.size(), 3u) << seqs.output;
    EXPECT_EQ(seq[1], seq[0] + 1);
    EXPECT_EQ(seq[2], seq[1] + 1);
    const auto latched = ralc::testing::Run(
        Bin("ralc"),
        {"topic", "echo", "system/status", "--once", "--json", "--field", "state", "--wait", "10", "--domain", d}, 30);
    EXPECT_EQ(latched.status.code, 0) << latched.output;
    EXPECT_NE(latched.output.find("\"COMPONENT_ACTIVE\""), std::string::npos) << latched.output;
    const auto bad_field = ralc::testing::Run(
        Bin("ralc"), {"topic", "echo", "demo/chatter", "--once", "--field", "nope", "--domain", d}, 30);
    EXPECT_EQ(bad_field.status.code, 1) << bad_field.output;
    EXPECT_NE(bad_field.output.find("no field 'nope'"), std::string::npos) << bad_field.output;

    // A topic nobody publishes: a clear error, exit 1.
    const auto none =
        ralc::testing::Run(Bin("ralc"), {"topic", "hz", "no/such/topic", "--wait", "1", "--domain", d}, 30);
    EXPECT_EQ(none.status.code, 1) << none.output;
    EXPECT_NE(none.output.find("no publisher of 'no/such/topic' on domain " + d), std::string::npos) << none.output;

    talker.Signal(SIGTERM);
    listener.Signal(SIGTERM);
    EXPECT_TRUE(talker.Wait(15.0).has_value());
    EXPECT_TRUE(listener.Wait(15.0).has_value());
    talker_out.Drain(2s);
    listener_out.Drain(2s);
  }
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{});
}

// ralc record -> ralc play -> ralc record: the replayed payloads are byte-identical and keep their timing;
// `ralc record info` validates both files.
TEST(MonitorCli, RecordPlayRoundTripIsByteIdenticalWithItsTiming) {
  const std::string live = std::to_string(ralc::testing::TestDomain(1));
  const std::string replay = std::to_string(ralc::testing::TestDomain(2));
  const auto shm_before = ralc::testing::ShmFiles();
  ralc::testing::TempDir dir;
  const std::string a = dir.path() + "/live.mcap", b = dir.path() + "/replayed.mcap";
  constexpr int kMessages = 120;
  {
    // The talker waits for one listener (the recorder) before its first message, then sends 120 at 40 Hz.
    launch::ChildProcess recorder(
        {Bin("ralc"), {"record", "-o", a, "demo/chatter", "-n", std::to_string(kMessages), "--domain", live}, {}});
    OutputWatcher rec_out(recorder);
    ASSERT_FALSE(rec_out.WaitFor("ralc record: demo/chatter|on domain", 20s).empty()) << rec_out.Text();
    const auto talker =
        ralc::testing::Run(Bin("ralc_demo_talker"),
                           {"--domain", live, "--set", "rate_hz=40", "--set", "samples=" + std::to_string(kMessages),
                            "--set", "payload_bytes=20000", "--set", "wait_for_listeners=1", "--max-runtime", "60"},
                           90);
    EXPECT_EQ(talker.status.code, 0) << talker.output;
    const auto st = recorder.Wait(30.0);
    rec_out.Drain(2s);
    ASSERT_TRUE(st.has_value()) << rec_out.Text();
    EXPECT_TRUE(st->success()) << rec_out.Text();
  }
  const auto info = ralc::testing::Run(Bin("ralc"), {"record", "info", a}, 30);
  EXPECT_EQ(info.status.code, 0) << info.output;
  EXPECT_NE(info.output.find("structure:   ok"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("ralc_msgs::BenchPayload (omgidl)"), std::string::npos) << info.output;
  {
    launch::ChildProcess recorder(
        {Bin("ralc"),
         {"record", "-o", b, "-n", std::to_string(kMessages), "--duration", "40", "--domain", replay},
         {}});
    OutputWatcher rec_out(recorder);
    ASSERT_FALSE(rec_out.WaitFor("on domain", 20s).empty()) << rec_out.Text();
    const auto play = ralc::testing::Run(Bin("ralc"), {"play", a, "--wait", "2", "--domain", replay}, 60);
    EXPECT_EQ(play.status.code, 0) << play.output;
    EXPECT_NE(play.output.find("played " + std::to_string(kMessages) + " messages (0 failed)"), std::string::npos)
        << play.output;
    const auto st = recorder.Wait(45.0);
    rec_out.Drain(2s);
    ASSERT_TRUE(st.has_value()) << rec_out.Text();
  }
  const monitor::McapReader live_file(a), replayed_file(b);
  const auto& x = live_file.messages();
  const auto& y = replayed_file.messages();
  ASSERT_EQ(x.size(), static_cast<std::size_t>(kMessages));
  ASSERT_EQ(y.size(), x.size());
  double worst = 0, sum = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(y[i].data, x[i].data) << "message " << i;
    if (i == 0) continue;
    const double dx = 1e-9 * static_cast<double>(x[i].log_time_ns - x[i - 1].log_time_ns);
    const double dy = 1e-9 * static_cast<double>(y[i].log_time_ns - y[i - 1].log_time_ns);
    worst = std::max(worst, std::abs(dy - dx));
    sum += std::abs(dy - dx);
  }
  const double span_x = 1e-9 * static_cast<double>(x.back().log_time_ns - x.front().log_time_ns);
  const double span_y = 1e-9 * static_cast<double>(y.back().log_time_ns - y.front().log_time_ns);
  std::printf("live %.3f s, replayed %.3f s; gaps differ by %.2f ms on average, %.2f ms at most\n", span_x, span_y,
              1e3 * sum / (x.size() - 1), 1e3 * worst);
  EXPECT_NEAR(span_y, span_x, 0.05 * span_x + 0.02);
  EXPECT_LT(sum / (x.size() - 1), 0.005);
  EXPECT_EQ(replayed_file.summary().channels.at(0).topic, "demo/chatter");
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, ralc::testing::TestDomain(1)), std::vector<std::string>{});
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, ralc::testing::TestDomain(2)), std::vector<std::string>{});
}

}  // namespace
}  // namespace ralc
