#include "sim_bridge/core/render.h"

#include <png.h>

#include <cmath>
#include <stdexcept>

namespace ralc::sim {

void RgbImage::Set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
  rgb[i] = r;
  rgb[i + 1] = g;
  rgb[i + 2] = b;
}

RgbImage RenderPlan(const FloorPlan& plan, const Pose2& dock, const std::vector<std::pair<double, double>>& landmarks,
                    const RenderOptions& options) {
  const int k = std::max(1, options.pixels_per_cell);
  RgbImage img;
  img.width = plan.width * k;
  img.height = plan.height * k;
  img.rgb.assign(static_cast<std::size_t>(img.width) * img.height * 3, 0);
  for (int row = 0; row < plan.height; ++row) {
    for (int col = 0; col < plan.width; ++col) {
      std::uint8_t v = 0;
      switch (plan.at(col, row)) {
        case Cell::kFree: v = 255; break;
        case Cell::kOccupied: v = 0; break;
        case Cell::kUnknown: v = 160; break;
      }
      const int y0 = (plan.height - 1 - row) * k;
      for (int dy = 0; dy < k; ++dy) {
        for (int dx = 0; dx < k; ++dx) img.Set(col * k + dx, y0 + dy, v, v, v);
      }
    }
  }
  // Map-frame metres to image pixels (top row = highest y).
  const double ppm = k / plan.resolution_m;
  auto px = [&](double x) { return (x - plan.origin_x) * ppm; };
  auto py = [&](double y) { return img.height - (y - plan.origin_y) * ppm; };
  const int half = std::max(1, k);
  for (const auto& [x, y] : landmarks) {
    const int cx = static_cast<int>(px(x)), cy = static_cast<int>(py(y));
    for (int dy = -half; dy <= half; ++dy) {
      for (int dx = -half; dx <= half; ++dx) img.Set(cx + dx, cy + dy, 255, 140, 0);
    }
  }
  const double r = options.robot_radius_m * ppm;
  const double cx = px(dock.x), cy = py(dock.y);
  for (int dy = static_cast<int>(-r) - 1; dy <= static_cast<int>(r) + 1; ++dy) {
    for (int dx = static_cast<int>(-r) - 1; dx <= static_cast<int>(r) + 1; ++dx) {
      if (dx * dx + dy * dy <= r * r) img.Set(static_cast<int>(cx) + dx, static_cast<int>(cy) + dy, 0, 170, 0);
    }
  }
  for (double t = 0; t <= 2.0 * r; t += 0.5) {
    img.Set(static_cast<int>(cx + t * std::cos(dock.yaw)), static_cast<int>(cy - t * std::sin(dock.yaw)), 0, 90, 0);
  }
  return img;
}

void WritePng(const RgbImage& image, const std::string& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  if (png_image_write_to_file(&png, path.c_str(), 0, image.rgb.data(), 0, nullptr) == 0) {
    throw std::runtime_error("cannot write " + path + ": " + png.message);
  }
}

}  // namespace ralc::sim
