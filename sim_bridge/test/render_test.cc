#include "sim_bridge/core/render.h"

#include <gtest/gtest.h>

#include "sim_bridge/test/test_plans.h"
#include "tests/support/harness.h"

namespace ralc::sim {
namespace {

TEST(Render, WallsFreeSpaceDockAndLandmarksLandWhereTheyAre) {
  const FloorPlan room = testing::MakeRoom(2.0, 1.0);  // 44 x 24 cells at 5 cm, 2-cell walls
  RenderOptions o;
  o.pixels_per_cell = 2;
  const RgbImage img = RenderPlan(room, Pose2{0.5, 0.5, 0.0}, {{1.5, 0.5}}, o);
  ASSERT_EQ(img.width, room.width * 2);
  ASSERT_EQ(img.height, room.height * 2);
  auto px = [&](int x, int y) {
    const std::size_t i = (static_cast<std::size_t>(y) * img.width + x) * 3;
    return std::array<int, 3>{img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
  };
  // Map point (x, y) -> pixel.
  auto at = [&](double x, double y) {
    return px(static_cast<int>((x - room.origin_x) / 0.05 * 2),
              static_cast<int>(img.height - (y - room.origin_y) / 0.05 * 2));
  };
  EXPECT_EQ(at(-0.05, 0.5), (std::array<int, 3>{0, 0, 0})) << "west wall";
  EXPECT_EQ(at(1.0, 0.9), (std::array<int, 3>{255, 255, 255})) << "free, near the top";
  EXPECT_EQ(at(0.5, 0.5), (std::array<int, 3>{0, 170, 0})) << "dock";
  EXPECT_EQ(at(1.5, 0.5), (std::array<int, 3>{255, 140, 0})) << "landmark";
  EXPECT_EQ(at(1.0, 1.05), (std::array<int, 3>{0, 0, 0})) << "north wall is at the top of the image";
}

TEST(Render, PngRoundTripsThroughTheImageReader) {
  ralc::testing::TempDir dir;
  const FloorPlan room = testing::MakeRoom(1.0, 1.0);
  RenderOptions o;
  o.pixels_per_cell = 1;
  const std::string path = dir.path() + "/room.png";
  WritePng(RenderPlan(room, Pose2{0.5, 0.5, 0}, {}, o), path);
  const GreyImage back = ReadImage(path);
  EXPECT_EQ(back.width, room.width);
  EXPECT_EQ(back.height, room.height);
  EXPECT_EQ(back.pixels[0], 0);                                               // corner: wall
  EXPECT_EQ(back.pixels[static_cast<std::size_t>(3) * back.width + 3], 255);  // inside, away from the dock
  EXPECT_THROW(WritePng(RenderPlan(room, Pose2{0.5, 0.5, 0}, {}, o), "/nonexistent/dir/x.png"), std::runtime_error);
}

}  // namespace
}  // namespace ralc::sim
