#include "sim_bridge/core/floor_plan.h"

#include <gtest/gtest.h>
#include <png.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "components/common/core/errors.h"
#include "sim_bridge/core/walls.h"
#include "sim_bridge/test/test_plans.h"
#include "tests/support/harness.h"

namespace ralc::sim {
namespace {

using ralc::testing::TempDir;

std::string SharedData(const std::string& rel) { return ralc::testing::SourceDir() + "/../shared/data/" + rel; }

// Writes a binary PGM with rows given top first.
std::string WritePgm(const TempDir& dir, const std::string& name, int w, int h, const std::vector<int>& px) {
  std::string data = "P5\n# test\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
  for (int v : px) data.push_back(static_cast<char>(v));
  return dir.Write(name, data);
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(MapServer, TrinarySemanticsAndNegate) {
  MapServerSemantics s;
  EXPECT_EQ(ClassifyPixel(254, s), Cell::kFree);
  EXPECT_EQ(ClassifyPixel(0, s), Cell::kOccupied);
  EXPECT_EQ(ClassifyPixel(205, s), Cell::kUnknown);
  s.negate = true;
  EXPECT_EQ(ClassifyPixel(254, s), Cell::kOccupied);
  EXPECT_EQ(ClassifyPixel(0, s), Cell::kFree);
  s.negate = false;
  s.occupied_thresh = 0.9;
  EXPECT_EQ(ClassifyPixel(40, s), Cell::kUnknown);  // p = 0.84: no longer occupied
}

TEST(MapServer, TopImageRowIsHighestYAndOriginIsHonoured) {
  TempDir dir;
  // 3 wide, 2 high. Top row: occupied, free, unknown. Bottom row: free, free, occupied.
  WritePgm(dir, "m.pgm", 3, 2, {0, 254, 205, 254, 254, 0});
  const auto yaml = dir.Write("m.yaml",
                              "image: m.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
                              "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const FloorPlan p = LoadMapServer(yaml);
  ASSERT_EQ(p.width, 3);
  ASSERT_EQ(p.height, 2);
  EXPECT_EQ(p.at(0, 1), Cell::kOccupied);
  EXPECT_EQ(p.at(1, 1), Cell::kFree);
  EXPECT_EQ(p.at(2, 1), Cell::kUnknown);
  EXPECT_EQ(p.at(2, 0), Cell::kOccupied);
  EXPECT_DOUBLE_EQ(p.CellX(0), -0.75);
  EXPECT_DOUBLE_EQ(p.CellY(1), 2.75);
  EXPECT_EQ(p.Col(-0.9), 0);
  EXPECT_EQ(p.Row(3.1), 2);  // out of bounds above
  EXPECT_TRUE(p.Solid(2, 1)) << "unknown is solid";
  EXPECT_TRUE(p.Solid(-1, 0)) << "outside is solid";
  EXPECT_DOUBLE_EQ(p.FreeArea_m2(), 3 * 0.25);
}

TEST(MapServer, AsciiSixteenBitAndPngImages) {
  TempDir dir;
  dir.Write("a.pgm", "P2\n2 1\n# comment between\n15\n15 0\n");
  dir.Write("a.yaml", "image: a.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n");
  const FloorPlan a = LoadMapServer(dir.path() + "/a.yaml");
  EXPECT_EQ(a.at(0, 0), Cell::kFree);
  EXPECT_EQ(a.at(1, 0), Cell::kOccupied);

  std::string b16 = "P5 2 1 65535\n";
  for (int v : {0xFF, 0xFF, 0x00, 0x00}) b16.push_back(static_cast<char>(v));
  dir.Write("b.pgm", b16);
  dir.Write("b.yaml", "image: b.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n");
  const FloorPlan b = LoadMapServer(dir.path() + "/b.yaml");
  EXPECT_EQ(b.at(0, 0), Cell::kFree);
  EXPECT_EQ(b.at(1, 0), Cell::kOccupied);

  // RGBA PNG: white, black, transparent.
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  img.width = 3;
  img.height = 1;
  img.format = PNG_FORMAT_RGBA;
  const unsigned char px[] = {255, 255, 255, 255, 0, 0, 0, 255, 10, 10, 10, 0};
  ASSERT_NE(png_image_write_to_file(&img, (dir.path() + "/c.png").c_str(), 0, px, 0, nullptr), 0);
  dir.Write("c.yaml", "image: c.png\nresolution: 0.1\norigin: [0, 0, 0]\n");
  const FloorPlan c = LoadMapServer(dir.path() + "/c.yaml");
  EXPECT_EQ(c.at(0, 0), Cell::kFree);
  EXPECT_EQ(c.at(1, 0), Cell::kOccupied);
  EXPECT_EQ(c.at(2, 0), Cell::kUnknown);
}

TEST(MapServer, BadInputNamesFileAndProblem) {
  TempDir dir;
  WritePgm(dir, "ok.pgm", 2, 1, {254, 0});
  WritePgm(dir, "walls.pgm", 2, 1, {0, 0});
  dir.Write("trunc.pgm", "P5\n4 4\n255\nab");
  dir.Write("bad.pgm", "P7\n1 1\n255\n\x01");
  dir.Write("hdr.pgm", "P5\nfour 4\n255\n");
  auto yaml = [&](const std::string& name, const std::string& body) { return dir.Write(name, body); };
  const std::string base = "resolution: 0.1\norigin: [0, 0, 0]\n";
  EXPECT_NE(ErrorOf([&] { LoadMapServer(yaml("a.yaml", "image: [ok.pgm\n")); }).find("malformed YAML"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadMapServer(yaml("b.yaml", "image: none.pgm\n" + base)); }).find("image file not found"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              LoadMapServer(yaml("c.yaml", "image: ok.pgm\nresolution: 0\norigin: [0, 0, 0]\n"));
            }).find("key 'resolution': must be > 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              LoadMapServer(yaml("d.yaml", "image: ok.pgm\nresolution: -0.05\norigin: [0, 0, 0]\n"));
            }).find("must be > 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadMapServer(yaml("e.yaml", "image: walls.pgm\n" + base)); }).find("no free cell"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadMapServer(yaml("f.yaml", "image: trunc.pgm\n" + base)); }).find("truncated PGM"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadMapServer(yaml("g.yaml", "image: bad.pgm\n" + base)); }).find("not a PGM"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadMapServer(yaml("h.yaml", "image: hdr.pgm\n" + base)); }).find("bad width"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              LoadMapServer(yaml("i.yaml", "image: ok.pgm\nresolution: 0.1\norigin: [0, 0]\n"));
            }).find("key 'origin'"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              LoadMapServer(yaml("j.yaml", "image: ok.pgm\n" + base + "colour: red\n"));
            }).find("key 'colour': unknown key"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              LoadMapServer(yaml("k.yaml", "resolution: 0.1\norigin: [0, 0, 0]\n"));
            }).find("key 'image': missing"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              LoadMapServer(yaml("l.yaml", "image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0.5]\n"));
            }).find("rotated origin"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadMapServer(dir.path() + "/none.yaml"); }).find("cannot open file"), std::string::npos);
  dir.Write("garbage.png", "\x89PNG this is not a PNG");
  EXPECT_NE(ErrorOf([&] { LoadMapServer(yaml("n.yaml", "image: garbage.png\n" + base)); }).find("PNG"),
            std::string::npos);
  // A key that is a list (found by fuzz_map_server: yaml-cpp's exception escaped).
  EXPECT_NE(
      ErrorOf([&] { LoadMapServer(yaml("o.yaml", "image: ok.pgm\n" + base + "? [a]\n: 1\n")); }).find("expected a key"),
      std::string::npos);
  // A header alone claiming 400 million pixels: refused from the bytes, before any allocation.
  dir.Write("huge.pgm", "P5\n20000 20000\n255\nab");
  EXPECT_NE(ErrorOf([&] {
              LoadMapServer(yaml("p.yaml", "image: huge.pgm\n" + base));
            }).find("truncated PGM: 20000x20000 pixels in 2 bytes"),
            std::string::npos);
  dir.Write("huge2.pgm", "P2\n20000 20000\n255\n0 0 0");
  EXPECT_NE(ErrorOf([&] { LoadMapServer(yaml("q.yaml", "image: huge2.pgm\n" + base)); }).find("truncated PGM"),
            std::string::npos);
  const std::string e = ErrorOf([&] { LoadMapServer(yaml("m.yaml", "image: none.pgm\n" + base)); });
  EXPECT_NE(e.find("m.yaml"), std::string::npos) << e;
}

TEST(HouseExpo, FillsTheOuterPolygonAndRejectsBadJson) {
  TempDir dir;
  // An L-shaped flat: 4 x 2 m plus 2 x 2 m = 12 m^2.
  const auto f = dir.Write("l.json", R"({"id": "lflat", "verts": [[0,0],[4,0],[4,2],[2,2],[2,4],[0,4]]})");
  const FloorPlan p = LoadHouseExpo(f, 0.05);
  EXPECT_EQ(p.name, "lflat");
  EXPECT_NEAR(p.FreeArea_m2(), 12.0, 0.1);
  EXPECT_EQ(p.at(p.Col(1.0), p.Row(1.0)), Cell::kFree);
  EXPECT_EQ(p.at(p.Col(3.0), p.Row(3.0)), Cell::kOccupied);
  EXPECT_TRUE(p.Solid(p.Col(-0.2), p.Row(1.0)));
  EXPECT_NE(ErrorOf([&] { LoadHouseExpo(dir.Write("a.json", "{\"verts\": [[0,0],[1,0]")); }).find("malformed JSON"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadHouseExpo(dir.Write("b.json", "{\"room_num\": 2}")); }).find("key 'verts': missing"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadHouseExpo(dir.Write("c.json", "{\"verts\": [[0,0],[1,0],[1]]}")); }).find("verts[2]"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf([&] { LoadHouseExpo(dir.Write("d.json", "{\"verts\": [[0,0],[1,0],[2,0]]}")); }).find("no free cell"),
      std::string::npos);
  // Kilometres wide: refused before the sizes are cast to int (they overflowed).
  EXPECT_NE(
      ErrorOf([&] { ParseHouseExpo(R"({"verts": [[0,0],[1e300,0],[0,1e300]]})", "e.json"); }).find("plan too large"),
      std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ParseHouseExpo(R"({"verts": [[0,0],[1,0],[0,1]]})", "f.json", 0.0);
            }).find("resolution must be finite and > 0"),
            std::string::npos);
}

TEST(HouseExpo, SharedPlanHasItsDocumentedFloorArea) {
  const std::string dir = SharedData("floorplans/houseexpo");
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "shared data not found at " << dir;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    const FloorPlan p = LoadHouseExpo(e.path().string(), 0.05);
    // The data README: 116.6 m^2 of floor; thin interior-wall slits take a little of it at 5 cm cells.
    EXPECT_NEAR(p.FreeArea_m2(), 116.6, 116.6 * 0.05) << e.path();
  }
}

TEST(MapServer, ExploreBenchMapsLoadAsTheyAre) {
  const std::string dir = SharedData("floorplans/explore_bench");
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "shared data not found at " << dir;
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    const FloorPlan p = LoadMapServer(e.path().string());
    EXPECT_EQ(p.width, 250);
    EXPECT_EQ(p.height, 250);
    EXPECT_DOUBLE_EQ(p.origin_x, -12.5);
    // Explore-Bench counts the ground-truth area as the non-unknown pixels: 204-398 m^2.
    const double known = (p.CountCells(Cell::kFree) + p.CountCells(Cell::kOccupied)) * 0.01;
    EXPECT_GE(known, 200.0) << e.path();
    EXPECT_LE(known, 400.0) << e.path();
    ++n;
  }
  EXPECT_EQ(n, 6);
}

TEST(LoadPlan, ResolvesBuiltinsAndFileTypes) {
  TempDir dir;
  EXPECT_NE(ErrorOf([&] { LoadPlan("castle", dir.path()); }).find("not a built-in plan (home, office, two_rooms)"),
            std::string::npos);
  const auto f = dir.Write("l.json", R"({"verts": [[0,0],[2,0],[2,2],[0,2]]})");
  EXPECT_NEAR(LoadPlan(f, dir.path()).FreeArea_m2(), 4.0, 0.05);
}

// Every solid cell is covered by exactly one rectangle, and none covers a free cell.
void ExpectExactCover(const FloorPlan& p) {
  std::vector<int> covered(static_cast<std::size_t>(p.width) * p.height, 0);
  for (const auto& r : MergeSolidCells(p)) {
    for (int row = r.row0; row < r.row1; ++row) {
      for (int col = r.col0; col < r.col1; ++col) ++covered[static_cast<std::size_t>(row) * p.width + col];
    }
  }
  for (int row = 0; row < p.height; ++row) {
    for (int col = 0; col < p.width; ++col) {
      ASSERT_EQ(covered[static_cast<std::size_t>(row) * p.width + col], p.Solid(col, row) ? 1 : 0)
          << "cell " << col << "," << row;
    }
  }
}

TEST(Walls, MergedRectanglesCoverSolidCellsExactly) {
  ExpectExactCover(testing::MakeRoom(3.0, 2.0));
  FloorPlan noisy = testing::MakeRoom(4.0, 4.0, 0.05, 1);
  std::mt19937 rng(7);
  for (auto& c : noisy.cells) {
    if (rng() % 5 == 0) c = Cell::kOccupied;
  }
  ExpectExactCover(noisy);
  const FloorPlan room = testing::MakeRoom(10.0, 8.0);
  const auto rects = MergeSolidCells(room);
  EXPECT_LE(rects.size(), 4u) << "a plain room needs at most 4 wall rectangles";
}

}  // namespace
}  // namespace ralc::sim
