// sim_bridge, sim_probe, vio and sensing as processes in lockstep: the odometry follows the ground truth,
// keyframes and submaps come out, and two runs with the same seed give the same odometry byte for byte (the inputs are
// put back into time order whatever order DDS delivers them in).
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "tests/support/harness.h"

namespace ralc {
namespace {

using ralc::testing::Bin;
using ralc::testing::SourcePath;
using ralc::testing::TempDir;
using ralc::testing::TestDomain;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::vector<double>> Csv(const std::string& text) {
  std::vector<std::vector<double>> rows;
  const auto lines = ralc::testing::Lines(text);
  for (std::size_t k = 1; k < lines.size(); ++k) {
    std::vector<double> row;
    std::stringstream ss(lines[k]);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

std::string Stack(const TempDir& dir, int run, const std::string& odom_csv, const std::string& gt_csv) {
  return dir.Write(
      "stack_" + std::to_string(run) + ".yaml",
      "processes:\n"
      "  - name: sim_probe\n    component: sim_probe\n    config: " +
          SourcePath("deploy/config/sim_probe.yaml") +
          "\n    args: [\"--lockstep\", \"--set\", \"duration_s=20\", \"--set\", \"trajectory_csv=" + gt_csv +
          "\"]\n    shutdown_on_exit: true\n"
          "  - name: vio\n    component: vio\n    config: " +
          SourcePath("deploy/config/vio.yaml") + "\n    args: [\"--lockstep\", \"--set\", \"odometry_csv=" + odom_csv +
          "\"]\n"
          "  - name: sensing\n    component: sensing\n    config: " +
          SourcePath("deploy/config/sensing.yaml") +
          "\n    args: [\"--lockstep\"]\n"
          "  - name: sim_bridge\n    component: sim_bridge\n    config: " +
          SourcePath("deploy/config/sim_bridge.lockstep.yaml") +
          "\n    args: [\"--set\", \"sim.seed=11\", \"--set\", \"lockstep.components=[sim_probe, vio, sensing]\"]\n");
}

TEST(SlamFrontEnd, OdometryFollowsTheGroundTruthIsReproducibleAndSubmapsComeOut) {
  TempDir dir;
  const auto shm_before = ralc::testing::ShmFiles();
  std::vector<std::string> odometry;
  std::string gt_text, output;
  for (int run = 0; run < 2; ++run) {
    const std::string odom_csv = dir.path() + "/odom_" + std::to_string(run) + ".csv";
    const std::string gt_csv = dir.path() + "/gt_" + std::to_string(run) + ".csv";
    const auto r = ralc::testing::Run(Bin("ralc"),
                                      {"launch", Stack(dir, run, odom_csv, gt_csv), "--domain",
                                       std::to_string(TestDomain(run)), "--max-runtime", "90"},
                                      120);
    ASSERT_EQ(r.status.code, 0) << r.output;
    odometry.push_back(Slurp(odom_csv));
    if (run == 0) {
      gt_text = Slurp(gt_csv);
      output = r.output;
    }
  }
  // The run is [0, 20 s]: what the processes do while they wind down (the simulator may run a tick more
  // before its stop) is not part of it; 19.5 s leaves the inputs the sequencer still holds at the end.
  auto within = [](const std::string& text) {
    std::string out;
    for (const auto& line : ralc::testing::Lines(text)) {
      if (!line.empty() && std::isdigit(static_cast<unsigned char>(line[0])) && std::stoll(line) > 19'500'000'000LL) {
        continue;
      }
      out += line + "\n";
    }
    return out;
  };
  EXPECT_TRUE(within(odometry[0]) == within(odometry[1])) << "two lockstep runs with seed 11 give different odometry";
  const auto odom = Csv(within(odometry[0]));
  const auto gt = Csv(gt_text);
  // 19.5 s of odometry and 20 s of ground truth at 50 Hz.
  ASSERT_GE(odom.size(), 970u);  // to 19.5 s
  ASSERT_GE(gt.size(), 990u);
  // Odometry starts at the origin of the odom frame, where the ground truth starts: compare the motion.
  const double x0 = gt[0][1], y0 = gt[0][2], a0 = gt[0][3];
  double distance = 0;
  for (std::size_t k = 1; k < gt.size(); ++k) distance += std::hypot(gt[k][1] - gt[k - 1][1], gt[k][2] - gt[k - 1][2]);
  const auto& last = odom.back();
  const double ex = x0 + std::cos(a0) * last[1] - std::sin(a0) * last[2];
  const double ey = y0 + std::sin(a0) * last[1] + std::cos(a0) * last[2];
  // The ground truth sample at the odometry's last stamp.
  const auto at = std::min_element(gt.begin(), gt.end(), [&](const auto& a, const auto& b) {
    return std::abs(a[0] - last[0]) < std::abs(b[0] - last[0]);
  });
  const double error = std::hypot(ex - (*at)[1], ey - (*at)[2]);
  std::printf("travelled %.2f m, odometry error at the end %.3f m (%.2f%%)\n", distance, error, 100 * error / distance);
  EXPECT_GT(distance, 4.0);
  EXPECT_LT(error, 0.05 * distance);
  // Keyframes were published: the vio log names how many.
  EXPECT_NE(output.find(" keyframes"), std::string::npos) << output;
  EXPECT_EQ(output.find(" 0 keyframes"), std::string::npos) << output;
  // And submaps: "N submaps from M scans" with N >= 2.
  const auto at_submaps = output.find(" submaps from ");
  ASSERT_NE(at_submaps, std::string::npos) << output;
  const auto start = output.rfind(' ', at_submaps - 1);
  EXPECT_GE(std::stoi(output.substr(start + 1, at_submaps - start - 1)), 2) << output.substr(start, 80);
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(0)), std::vector<std::string>{});
}

}  // namespace
}  // namespace ralc
