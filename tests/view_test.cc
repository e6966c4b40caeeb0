// `ralc view` against a real exploration: the page, opened in headless Chromium, shows the map, the
// regions, the pose graph and the robot (checked on the screenshot's pixels); /state holds what the page
// draws. Skipped with a message where Chromium is not installed (scripts/install_deps.sh installs it).

#include <gtest/gtest.h>
#include <png.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "components/launch/core/process.h"
#include "tests/support/harness.h"

namespace ralc {
namespace {

using namespace std::chrono_literals;
using ralc::testing::Bin;
using ralc::testing::OutputWatcher;

struct Rgba {
  int w = 0, h = 0;
  std::vector<unsigned char> px;
};

Rgba ReadPng(const std::string& path) {
  Rgba out;
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&img, path.c_str()) == 0) return out;
  img.format = PNG_FORMAT_RGBA;
  out.w = static_cast<int>(img.width);
  out.h = static_cast<int>(img.height);
  out.px.resize(PNG_IMAGE_SIZE(img));
  if (png_image_finish_read(&img, nullptr, out.px.data(), 0, nullptr) == 0) out.px.clear();
  return out;
}

// Pixels within `tol` of a colour.
int Count(const Rgba& im, int r, int g, int b, int tol) {
  int n = 0;
  for (std::size_t i = 0; i + 3 < im.px.size(); i += 4) {
    if (std::abs(im.px[i] - r) <= tol && std::abs(im.px[i + 1] - g) <= tol && std::abs(im.px[i + 2] - b) <= tol) ++n;
  }
  return n;
}

std::string Chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (std::filesystem::exists(p)) return p;
  }
  return "";
}

TEST(View, TheBrowserShowsTheMapRegionsPoseGraphAndRobotOfAnExploration) {
  const std::string chromium = Chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (scripts/install_deps.sh installs it)";
  const int domain = ralc::testing::TestDomain(0);
  const std::string d = std::to_string(domain);
  const std::string port = std::to_string(20000 + domain);
  const auto shm_before = ralc::testing::ShmFiles();
  ralc::testing::TempDir dir;
  {
    launch::ChildProcess view({Bin("ralc"), {"view", "--domain", d, "--port", port}, {}});
    OutputWatcher view_out(view);
    ASSERT_FALSE(view_out.WaitFor("ralc view: http://127.0.0.1:" + port, 20s).empty()) << view_out.Text();
    std::vector<std::string> args = {"explore",  "--plan", "two_rooms", "--method",         "ralc",
                                     "--domain", d,        "--out",     dir.path() + "/run"};
    for (const auto& a : ralc::testing::SmallRegionArgs()) args.push_back(a);
    const auto run = ralc::testing::Run(Bin("ralc"), args, 240);
    ASSERT_EQ(run.status.code, 0) << run.output;

    // What the page draws, as JSON.
    const auto state = ralc::testing::Run(
        "/usr/bin/env",
        {"python3", "-c",
         "import urllib.request,sys;sys.stdout.write(urllib.request.urlopen('http://127.0.0.1:" + port +
             "/state',timeout=10).read().decode())"},
        30);
    ASSERT_EQ(state.status.code, 0) << state.output;
    const auto s = nlohmann::json::parse(state.stdout_text, nullptr, false);
    ASSERT_TRUE(s.is_object()) << state.output.substr(0, 500);
    EXPECT_GT(s["topics"]["mapping/global_map"]["width"].get<int>(), 50);
    EXPECT_GE(s["topics"]["exploration/regions"]["regions"].size(), 2u);
    EXPECT_EQ(s["topics"]["exploration/state"]["phase"], "EXPLORATION_FINISHED");
    EXPECT_GT(s["topics"]["slam/pose_graph"]["nodes"].size(), 5u);
    EXPECT_TRUE(s["robot"].is_object());
    EXPECT_GT(s["path"].size(), 50u);

    // The page itself, in headless Chromium: a screenshot with the drawing in it.
    const std::string shot = dir.path() + "/view.png";
    const auto browser = ralc::testing::Run(
        chromium,
        {"--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--user-data-dir=" + dir.path() + "/chromium", "--window-size=1300,800", "--virtual-time-budget=3000",
         "--screenshot=" + shot, "http://127.0.0.1:" + port + "/?once"},
        90);
    ASSERT_TRUE(std::filesystem::exists(shot)) << browser.output;
    const Rgba im = ReadPng(shot);
    ASSERT_EQ(im.w, 1300) << browser.output;
    // Walls: black, or black under a completed region's green tint (0x00c853 at alpha 0x30).
    const int occupied = Count(im, 0, 0, 0, 10) + Count(im, 0, 38, 16, 10);
    const int free_cells = Count(im, 250, 250, 250, 6) + Count(im, 202, 240, 218, 10);  // free, plain or tinted
    const int region_edges = Count(im, 0x00, 0xc8, 0x53, 20);
    const int path = Count(im, 0x00, 0xe5, 0xff, 25);
    const int anchors = Count(im, 0xff, 0xd6, 0x00, 20);
    const int robot = Count(im, 0xff, 0x3d, 0x00, 25);
    const int frontier_cells = Count(im, 0xc6, 0xff, 0x00, 30);
    std::printf("screenshot: %d wall, %d free, %d region-edge, %d path, %d anchor, %d robot, %d frontier-cell pixels\n",
                occupied, free_cells, region_edges, path, anchors, robot, frontier_cells);
    EXPECT_GT(occupied, 2000);
    EXPECT_GT(free_cells, 50000);
    EXPECT_GT(region_edges, 500);
    EXPECT_GT(path, 300);
    EXPECT_GT(anchors, 40);
    EXPECT_GT(robot, 30);
    EXPECT_GT(frontier_cells, 20);  // even a finished map keeps some (121: free cells at the sensor's range)
    view.Signal(SIGTERM);
    EXPECT_TRUE(view.Wait(15.0).has_value());
    view_out.Drain(2s);
  }
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{});
}

}  // namespace
}  // namespace ralc
