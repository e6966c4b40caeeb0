#pragma once

// Pictures of a plan for people: walls, free and unknown space, landmarks, the dock, a trajectory.

#include <cstdint>
#include <string>
#include <vector>

#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/core/world.h"

namespace ralc::sim {

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, top row first

  void Set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b);
};

struct RenderOptions {
  int pixels_per_cell = 2;
  double robot_radius_m = 0.17;
};

// Free white, occupied black, unknown grey; the dock as a green disc of the robot's radius with a heading
// tick. `landmarks` (map-frame points) are drawn as small orange squares.
RgbImage RenderPlan(const FloorPlan& plan, const Pose2& dock, const std::vector<std::pair<double, double>>& landmarks,
                    const RenderOptions& options);

// Writes a PNG; std::runtime_error on failure.
void WritePng(const RgbImage& image, const std::string& path);

}  // namespace ralc::sim
