#pragma once

// A floor plan as the simulator builds its world from: a grid of free / occupied / unknown cells in the
// map frame. Loaders for ROS map_server (YAML + PGM/PNG) and HouseExpo JSON; every bad input is an
// InputError naming the file and the problem.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "components/grid/core/occupancy_grid.h"

namespace YAML {
class Node;
}

namespace ralc::sim {

enum class Cell : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

// Cell (col, row) covers [origin_x + col * res, origin_x + (col + 1) * res) x
// [origin_y + row * res, origin_y + (row + 1) * res); row 0 is the lowest y (the bottom image row).
struct FloorPlan {
  std::string name;
  std::string source;  // the file it was read from
  double resolution_m = 0.05;
  double origin_x = 0.0;
  double origin_y = 0.0;
  double origin_yaw = 0.0;  // map_server allows it; the simulator requires 0 (checked by the loader)
  int width = 0;
  int height = 0;
  std::vector<Cell> cells;  // row-major, width * height

  Cell at(int col, int row) const { return cells[static_cast<std::size_t>(row) * width + col]; }
  bool InBounds(int col, int row) const { return col >= 0 && row >= 0 && col < width && row < height; }
  // Walls are every cell that is not free (unknown space is solid to the robot).
  bool Solid(int col, int row) const { return !InBounds(col, row) || at(col, row) != Cell::kFree; }

  double width_m() const { return width * resolution_m; }
  double height_m() const { return height * resolution_m; }
  // Centre of a cell in the map frame.
  double CellX(int col) const { return origin_x + (col + 0.5) * resolution_m; }
  double CellY(int row) const { return origin_y + (row + 0.5) * resolution_m; }
  // Cell containing a map-frame point (may be out of bounds).
  int Col(double x) const;
  int Row(double y) const;

  std::size_t CountCells(Cell c) const;
  double FreeArea_m2() const { return static_cast<double>(CountCells(Cell::kFree)) * resolution_m * resolution_m; }
};

// How map_server turns a pixel into a cell.
struct MapServerSemantics {
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
};

// Classifies one 8-bit grey value (0 = black) the way map_server's trinary mode does: p = (255 - v) / 255
// (or v / 255 when negated); occupied when p > occupied_thresh, free when p < free_thresh, else unknown.
Cell ClassifyPixel(std::uint8_t grey, const MapServerSemantics& s);

// An 8-bit grey image, row 0 at the top (as files store it).
struct GreyImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
};

// PGM (P2 ascii or P5 binary, 8 or 16 bit) and PNG (grey, grey+alpha, RGB, RGBA; colour is averaged, a
// fully transparent pixel reads as unknown-grey 205). InputError on anything else.
GreyImage ReadImage(const std::string& path);
// The same from a file's bytes (`path` names it in errors). Sizes are checked against the bytes before
// anything is allocated.
GreyImage DecodePgm(const std::string& bytes, const std::string& path);
GreyImage DecodePng(const std::string& bytes, const std::string& path);

// ROS map_server YAML: image (relative to the YAML), resolution > 0, origin [x, y, yaw] with yaw 0,
// negate, occupied_thresh, free_thresh, optional mode (trinary only).
FloorPlan LoadMapServer(const std::string& yaml_path);
// The same from the parsed YAML; `read_image` reads the image named in it (ReadImage for files).
using ImageReader = std::function<GreyImage(const std::string& image_path)>;
FloorPlan MapServerFromYaml(const YAML::Node& root, const std::string& yaml_path, const ImageReader& read_image);

// HouseExpo JSON: `verts`, one outer polygon in metres (interior walls are thin slits of it). Rasterized at
// `resolution_m`: a cell is free when its centre is inside the polygon; a margin of solid cells surrounds it.
FloorPlan LoadHouseExpo(const std::string& json_path, double resolution_m = 0.05);
// The same from the file's text (`json_path` names it in errors).
FloorPlan ParseHouseExpo(const std::string& json_text, const std::string& json_path, double resolution_m = 0.05);

// The plan as an occupancy grid (free 0, occupied 100, unknown -1): what a perfect mapper would publish.
grid::OccupancyGrid ToOccupancyGrid(const FloorPlan& plan);

// A built-in plan name (see BuiltinPlans()) or a file (.yaml map_server, .json HouseExpo).
// `plans_dir` is where the built-in plans live.
FloorPlan LoadPlan(const std::string& name_or_file, const std::string& plans_dir);
std::vector<std::string> BuiltinPlans();

// Where the built-in plans are: $RALC_PLANS_DIR, else share/ralc/plans beside the executable's directory,
// else the source tree this was built from.
std::string DefaultPlansDir();

// Checks that the plan can host a robot: non-empty, at least one free cell. InputError otherwise.
void ValidatePlan(const FloorPlan& plan);

}  // namespace ralc::sim
