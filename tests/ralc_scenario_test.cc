// R-ALC end to end (issue #7): on a multi-room plan, the ralc method completes at least three regions,
// runs a PGS tour in each, ends with at most 30% of the keyframes it created left in the pose graph, and
// maps as well as ALCv2 mode on the same seed (mIoU at most 0.02 below). Every component its own process, in
// lockstep. The plan is the built-in two_rooms (8.4 x 4.4 m) with regions of 1.5 x 1.5 m up to 2.5 x 2.5 m,
// so that the small plan holds several regions and the test stays short. And (issue #8) a checkpoint per
// completed region in DIR/checkpoints, each verifying and holding the regions completed by then.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "components/checkpointer/core/checkpoint_file.h"
#include "tests/support/harness.h"

namespace ralc {
namespace {

using ralc::testing::Bin;
using ralc::testing::TempDir;
using ralc::testing::TestDomain;

nlohmann::json Explore(const std::string& method, const std::string& out, int domain) {
  std::vector<std::string> args = {"explore", "--plan",   "two_rooms",           "--method", method,
                                   "--seed",  "1",        "--timeout",           "900",      "--out",
                                   out,       "--domain", std::to_string(domain)};
  if (method == "ralc" || method == "ralc-nomarg") {
    const auto sets = ralc::testing::SmallRegionArgs();
    args.insert(args.end(), sets.begin(), sets.end());
  }
  const auto r = ralc::testing::Run(Bin("ralc"), args, 400);
  std::printf("%s", r.output.substr(r.output.size() > 1500 ? r.output.size() - 1500 : 0).c_str());
  EXPECT_EQ(r.status.code, 0) << method << ":\n" << r.output;
  if (!std::filesystem::exists(out + "/metrics.json")) return nlohmann::json::object();
  return nlohmann::json::parse(ralc::testing::ReadFile(out + "/metrics.json"));
}

TEST(RalcScenario, RegionsMarginalizationAndTheMapOfAlcv2) {
  TempDir dir;
  const auto shm_before = ralc::testing::ShmFiles();
  const auto ralc = Explore("ralc", dir.path() + "/ralc", TestDomain(0));
  const auto alcv2 = Explore("alcv2", dir.path() + "/alcv2", TestDomain(1));
  ASSERT_TRUE(ralc.contains("miou") && alcv2.contains("miou")) << ralc.dump(1) << alcv2.dump(1);
  for (const auto* m : {&ralc, &alcv2}) {
    EXPECT_TRUE((*m)["finished"].get<bool>()) << (*m)["reason"];
    EXPECT_GE((*m)["coverage"].get<double>(), 0.95) << (*m)["method"];
    EXPECT_EQ((*m)["false_closures"].get<double>(), 0) << (*m)["method"];
  }
  // At least three regions, each refined by a PGS tour.
  EXPECT_GE(ralc["regions_completed"].get<int>(), 3);
  const auto tours = ralc["region_tour_goals"];
  ASSERT_EQ(tours.size(), ralc["regions_completed"].get<std::size_t>()) << tours.dump();
  for (const auto& t : tours) EXPECT_GE(t.get<int>(), 1) << "a region without a PGS tour: " << tours.dump();
  // Marginalization: at most 30% of the keyframes left; ALCv2 keeps them all.
  const double created = ralc["keyframes_created"].get<double>(), final_kf = ralc["keyframes_final"].get<double>();
  EXPECT_LE(final_kf, 0.3 * created) << final_kf << " of " << created;
  EXPECT_EQ(alcv2["keyframes_final"].get<double>(), alcv2["keyframes_created"].get<double>());
  EXPECT_EQ(alcv2["regions_completed"].get<int>(), 0);
  // The map as good as ALCv2's on the same seed (at most 0.02 worse; a better one is no defect).
  EXPECT_GE(ralc["miou"].get<double>(), alcv2["miou"].get<double>() - 0.02);
  // A checkpoint per completed region (issue #8), each verifying, each after its region with the regions
  // completed so far; ALCv2 has no regions and writes none.
  const std::string ckpt = dir.path() + "/ralc/checkpoints";
  const int regions = ralc["regions_completed"].get<int>();
  const checkpointer::CheckpointDir store(ckpt);
  const auto verified = store.Verify();
  EXPECT_TRUE(verified.bad.empty()) << (verified.bad.empty() ? "" : verified.bad[0].what());
  ASSERT_EQ(verified.good.size(), static_cast<std::size_t>(regions));
  for (const auto& c : verified.good) {
    const std::uint32_t r = c.header.region_id();
    EXPECT_EQ(c.header.sequence(), r) << c.path;
    EXPECT_EQ(c.body.explorer().regions_completed(), r) << c.path;
    EXPECT_EQ(c.body.explorer().method(), "ralc");
    ASSERT_EQ(c.body.regions().regions_size(), static_cast<int>(r)) << c.path;
    for (const auto& reg : c.body.regions().regions()) EXPECT_EQ(reg.phase(), checkpoint::REGION_COMPLETED) << c.path;
    EXPECT_GT(c.body.pose_graph().nodes_size(), 0) << c.path;
    EXPECT_GT(c.body.pose_graph().marginalized_size(), 0) << c.path << ": saved before its marginalization";
    EXPECT_GT(c.body.map().submaps_size(), 0) << c.path;
  }
  const auto cli = ralc::testing::Run(Bin("ralc"), {"checkpoint", "verify", dir.path() + "/ralc"}, 30);
  EXPECT_EQ(cli.status.code, 0) << cli.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/alcv2/checkpoints"));
  std::printf(
      "ralc: %.0f s, %d regions, keyframes %.0f of %.0f, submaps %.0f, PGO %.2f ms, mIoU %.3f\n"
      "alcv2: %.0f s, keyframes %.0f, submaps %.0f, PGO %.2f ms, mIoU %.3f\n",
      ralc["duration_s"].get<double>(), ralc["regions_completed"].get<int>(), final_kf, created,
      ralc["submaps"].get<double>(), ralc["pgo_time_mean_ms"].get<double>(), ralc["miou"].get<double>(),
      alcv2["duration_s"].get<double>(), alcv2["keyframes_final"].get<double>(), alcv2["submaps"].get<double>(),
      alcv2["pgo_time_mean_ms"].get<double>(), alcv2["miou"].get<double>());
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(0)), std::vector<std::string>{});
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(1)), std::vector<std::string>{});
}

}  // namespace
}  // namespace ralc
