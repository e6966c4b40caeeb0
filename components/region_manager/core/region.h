#pragma once

// A region's rectangle (paper, "Region Definition"): created at (W_min, H_min) around the robot and grown,
// as the robot moves, to cover the disc of radius r around it, until its width and height reach
// (W_max, H_max). Pure C++ (no DDS). The phases, the completion and the next region's placement come
// with the region manager proper (issue #7).
//
// Growth, per axis (our rule where the paper is silent): the new interval has the length of the old one
// joined with the disc's extent, at most the maximum; it always contains the old interval (a region never
// shrinks or moves away from what it covered) and otherwise is as close to centred on the robot as that
// allows. So a region at its maximum along an axis stops growing along it; a robot that walks out of it
// stays out (the explorer's frontier restriction keeps it in).

namespace ralc::region_manager {

struct Point {
  double x = 0;
  double y = 0;
};

struct Rect {
  double x_min = 0, y_min = 0, x_max = 0, y_max = 0;
  double width() const { return x_max - x_min; }
  double height() const { return y_max - y_min; }
  bool Contains(const Point& p) const { return p.x >= x_min && p.x <= x_max && p.y >= y_min && p.y <= y_max; }
};

// Sizes in metres. Defaults are ours (the paper gives none): the 118 m^2 home in six regions (6 m measured
// better than 8 and 10 m there; docs/exploration.md).
struct RegionSize {
  double w_min = 3.0, h_min = 3.0;
  double w_max = 6.0, h_max = 6.0;
  double radius = 1.5;  // r: the disc around the robot a region grows to cover
};

// Throws std::invalid_argument unless 0 < min <= max and radius > 0.
void Validate(const RegionSize& size);

// The rectangle a region starts with: (w_min, h_min) centred on the robot.
Rect InitialRect(const Point& robot, const RegionSize& size);

// `rect` grown towards the disc of radius r around the robot (the rule above).
Rect Grow(const Rect& rect, const Point& robot, const RegionSize& size);

}  // namespace ralc::region_manager
