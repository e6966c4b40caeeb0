#pragma once

// Charts for benchmark figures, drawn in plain C++ into an RGB image (write it with sim::WritePng):
// grouped bars with error bars, lines, and a grid of panels. Text uses a built-in 5x8 bitmap font
// (printable ASCII, capitals 7 pixels tall, one row for descenders) scaled by an integer factor. Every
// pixel write is clipped to the image, and no input (empty, NaN, a zero or huge range) divides by zero.
//
// The charts pick their text size from the image: scale 2 (glyphs 10 x 16 pixels) from 480 x 360 up,
// else scale 1; the title one step larger. Text that does not fit its place is drawn smaller, then cut
// with "..".

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sim_bridge/core/render.h"

namespace ralc::evaluation::plot {

struct Color {
  std::uint8_t r = 0, g = 0, b = 0;
};

inline bool operator==(const Color& a, const Color& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
inline bool operator!=(const Color& a, const Color& b) { return !(a == b); }

// The colour of series `i`: the Okabe-Ito palette without its black (blue, orange, bluish green,
// vermillion, reddish purple, sky blue, yellow), repeating after seven.
Color SeriesColor(std::size_t i);

// Glyph cell of the font at scale 1: 5 x 8 pixels, advanced by 6 (one empty column after each glyph).
constexpr int kGlyphWidth = 5;
constexpr int kGlyphHeight = 8;
constexpr int kGlyphAdvance = 6;

// The width of `text` at `scale` (a scale below 1 counts as 1): kGlyphAdvance * scale per byte,
// including the empty column after the last glyph; 0 for an empty text.
int TextWidth(const std::string& text, int scale = 1);
// The height of a line of text at `scale`: kGlyphHeight * scale.
int TextHeight(int scale = 1);

// Draws `text` with its top-left corner at (x, y), one glyph per byte; bytes outside 32..126 (newlines,
// UTF-8) are drawn as '?'. Returns the width drawn, TextWidth(text, scale).
int DrawText(sim::RgbImage& img, int x, int y, const std::string& text, Color c, int scale = 1);

// The same text turned a quarter turn anticlockwise (read bottom to top) in the box whose top-left corner
// is (x, y), TextHeight(scale) wide and TextWidth(text, scale) tall. Returns that height.
int DrawTextUp(sim::RgbImage& img, int x, int y, const std::string& text, Color c, int scale = 1);

// An image of the size (negative sizes count as 0) filled with `background`.
sim::RgbImage Blank(int width, int height, Color background = {255, 255, 255});

// Fills the pixels x0 <= x < x1, y0 <= y < y1 (clipped to the image).
void FillRect(sim::RgbImage& img, int x0, int y0, int x1, int y1, Color c);

// A straight line from (x0, y0) to (x1, y1), both ends included, `thickness` pixels wide (a square brush).
void DrawLine(sim::RgbImage& img, int x0, int y0, int x1, int y1, Color c, int thickness = 1);

// Grouped bars: one group per entry of `groups` (e.g. plans), one bar per series in each group (e.g.
// methods), in series order and colour. `values[g]` is the bar of group g; a NaN or infinite value, or a
// missing entry, is a missing bar (drawn as a small grey "n/a" where it fits). `errors[g]` (optional;
// empty = none, NaN = none for that bar) draws an error bar of value +- |error|.
struct BarSeries {
  std::string label;
  std::vector<double> values;
  std::vector<double> errors;
};

struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> groups;
  std::vector<BarSeries> series;
};

// The title on top, the legend (a swatch and label per series) under it, then the plot: a y axis with
// about five NiceTicks and their labels and light grid lines, covering 0 and every value and error bar;
// bars grow from 0 (down for negative values, with a line at 0), group labels under the groups.
sim::RgbImage RenderBars(const BarChart& chart, int width = 800, int height = 500);

// Lines: each series a polyline through its points (sorted by x by the caller; points with a NaN or
// infinite coordinate are skipped and break the line), with a square marker on each point when the series
// has at most 40. A series with no points is listed in the legend only.
struct LineSeries {
  std::string label;
  std::vector<std::pair<double, double>> points;
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<LineSeries> series;
};

// The title, the legend under it, then the plot with NiceTicks and grid lines on both axes covering all
// points, the x label under the x axis and the y label turned along the y axis.
sim::RgbImage RenderLines(const LineChart& chart, int width = 800, int height = 500);

// `panels` in a grid of `columns` (below 1 counts as 1; more than there are panels shrinks to them)
// filled row by row, each cell as large as the largest panel with the panel at its top-left corner, `gap`
// pixels of white between cells. An empty image (0 x 0) for no panels.
sim::RgbImage Tile(const std::vector<sim::RgbImage>& panels, int columns, int gap = 10);

// Round tick values covering [lo, hi] (either order) about `count` intervals apart: multiples of a step
// of 1, 2 or 5 times a power of ten, the first <= lo and the last >= hi, e.g. [0, 937] -> 0, 200, ...,
// 1000. Always at least two distinct values: lo == hi is widened (by 10% of its size, or to [0, 1] for
// 0), a non-finite bound gives 0, 1, and a range too wide for a finite step gives lo, hi.
std::vector<double> NiceTicks(double lo, double hi, int count = 5);

// A tick value as text: up to 12 significant digits without trailing zeros, "0" for -0, plain decimals
// (no exponent) for magnitudes from 1e-4 below 1e12, e.g. "0.5", "200", "1000000", "-2.5".
std::string TickLabel(double v);

}  // namespace ralc::evaluation::plot
