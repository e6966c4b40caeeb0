// Charts for benchmark figures: tick choice, the font, bars, lines, tiling and PNG output, read back from
// the pixels (bars and lines are found as connected areas of their series' colour).
#include "components/evaluation/core/plot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tests/support/harness.h"

namespace ralc::evaluation::plot {
namespace {

using ralc::testing::TempDir;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Color At(const sim::RgbImage& img, int x, int y) {
  const std::size_t i = (static_cast<std::size_t>(y) * img.width + x) * 3;
  return {img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
}

int Count(const sim::RgbImage& img, Color c, int x0 = 0, int y0 = 0, int x1 = -1, int y1 = -1) {
  if (x1 < 0) x1 = img.width;
  if (y1 < 0) y1 = img.height;
  int n = 0;
  for (int y = std::max(0, y0); y < std::min(y1, img.height); ++y) {
    for (int x = std::max(0, x0); x < std::min(x1, img.width); ++x) n += At(img, x, y) == c;
  }
  return n;
}

// A 4-connected area of one colour: its bounding box (inclusive), its size, and the y of its first pixel
// in its leftmost and in its rightmost column.
struct Blob {
  int x0, y0, x1, y1, pixels;
  int y_at_left, y_at_right;
};

std::vector<Blob> Blobs(const sim::RgbImage& img, Color c) {
  std::vector<char> seen(static_cast<std::size_t>(img.width) * img.height, 0);
  std::vector<Blob> blobs;
  for (int sy = 0; sy < img.height; ++sy) {
    for (int sx = 0; sx < img.width; ++sx) {
      if (seen[sy * img.width + sx] || At(img, sx, sy) != c) continue;
      Blob b{sx, sy, sx, sy, 0, sy, sy};
      std::vector<std::pair<int, int>> stack{{sx, sy}};
      seen[sy * img.width + sx] = 1;
      while (!stack.empty()) {
        const auto [x, y] = stack.back();
        stack.pop_back();
        ++b.pixels;
        if (x < b.x0) b.x0 = x, b.y_at_left = y;
        if (x > b.x1) b.x1 = x, b.y_at_right = y;
        b.y0 = std::min(b.y0, y);
        b.y1 = std::max(b.y1, y);
        const int nx[] = {x - 1, x + 1, x, x}, ny[] = {y, y, y - 1, y + 1};
        for (int k = 0; k < 4; ++k) {
          if (nx[k] < 0 || ny[k] < 0 || nx[k] >= img.width || ny[k] >= img.height) continue;
          char& s = seen[ny[k] * img.width + nx[k]];
          if (s || At(img, nx[k], ny[k]) != c) continue;
          s = 1;
          stack.push_back({nx[k], ny[k]});
        }
      }
      blobs.push_back(b);
    }
  }
  return blobs;
}

// The bars of one colour in a chart whose bars all stand on the same baseline: the blobs reaching the
// lowest row any blob of that colour reaches (the legend swatch sits above the plot), left to right.
std::vector<Blob> Bars(const sim::RgbImage& img, Color c) {
  std::vector<Blob> blobs = Blobs(img, c), bars;
  int baseline = -1;
  for (const auto& b : blobs) baseline = std::max(baseline, b.y1);
  for (const auto& b : blobs) {
    if (b.y1 == baseline) bars.push_back(b);
  }
  std::sort(bars.begin(), bars.end(), [](const Blob& a, const Blob& b) { return a.x0 < b.x0; });
  return bars;
}

// step / 10^floor(log10(step)) is 1, 2 or 5.
bool NiceStep(double step) {
  const double norm = step / std::pow(10.0, std::floor(std::log10(step)));
  return std::fabs(norm - 1) < 1e-6 || std::fabs(norm - 2) < 1e-6 || std::fabs(norm - 5) < 1e-6;
}

// Ticks are evenly spaced by a 1-2-5 step, each a multiple of it, and cover [lo, hi]; `tight`: by less
// than a step past either end (not so for a single value, which is widened first).
void ExpectNice(const std::vector<double>& t, double lo, double hi, bool tight = true) {
  ASSERT_GE(t.size(), 2u);
  const double step = t[1] - t[0];
  ASSERT_GT(step, 0);
  EXPECT_TRUE(NiceStep(step)) << step;
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], step, 1e-9 * step);
  for (double v : t) EXPECT_NEAR(v / step, std::round(v / step), 1e-6) << v;
  EXPECT_LE(t.front(), lo);
  EXPECT_GE(t.back(), hi);
  if (!tight) return;
  EXPECT_GT(t.front(), lo - step);
  EXPECT_LT(t.back(), hi + step);
}

TEST(NiceTicks, RoundStepsCoverTheRange) {
  EXPECT_EQ(NiceTicks(0, 937), (std::vector<double>{0, 200, 400, 600, 800, 1000}));
  EXPECT_EQ(NiceTicks(0, 1000), (std::vector<double>{0, 200, 400, 600, 800, 1000}));
  ExpectNice(NiceTicks(0, 937), 0, 937);
  const auto small = NiceTicks(0.83, 0.91);
  ExpectNice(small, 0.83, 0.91);
  EXPECT_NEAR(small[1] - small[0], 0.02, 1e-12);
  ExpectNice(NiceTicks(0, 1), 0, 1);
  ExpectNice(NiceTicks(3, 3.5), 3, 3.5);
  ExpectNice(NiceTicks(12345, 67890), 12345, 67890);
  ExpectNice(NiceTicks(1e-7, 3e-7), 1e-7, 3e-7);
  ExpectNice(NiceTicks(0, 4e9), 0, 4e9);
  for (int count : {2, 3, 5, 8, 10}) {
    const auto t = NiceTicks(0, 100, count);
    ExpectNice(t, 0, 100);
    EXPECT_LE(static_cast<int>(t.size()), 2 * count + 2) << count;
    EXPECT_GE(static_cast<int>(t.size()), count / 2 + 1) << count;
  }
}

TEST(NiceTicks, NegativesIncludeZero) {
  const auto t = NiceTicks(-3.2, 7.5);
  ExpectNice(t, -3.2, 7.5);
  EXPECT_NE(std::find(t.begin(), t.end(), 0.0), t.end());
  EXPECT_EQ(t, (std::vector<double>{-4, -2, 0, 2, 4, 6, 8}));
  ExpectNice(NiceTicks(-0.91, -0.83), -0.91, -0.83);
  EXPECT_EQ(NiceTicks(7.5, -3.2), t);  // either order
}

TEST(NiceTicks, DegenerateRanges) {
  EXPECT_EQ(NiceTicks(0, 0).front(), 0.0);
  EXPECT_EQ(NiceTicks(0, 0).back(), 1.0);
  ExpectNice(NiceTicks(5, 5), 5, 5, false);
  ExpectNice(NiceTicks(-2, -2), -2, -2, false);
  ExpectNice(NiceTicks(1e300, 1e300), 1e300, 1e300, false);
  ExpectNice(NiceTicks(1e-300, 1e-300), 1e-300, 1e-300, false);
  EXPECT_LE(NiceTicks(5, 5).size(), 8u);
  EXPECT_EQ(NiceTicks(kNaN, 1), (std::vector<double>{0, 1}));
  EXPECT_EQ(NiceTicks(0, std::numeric_limits<double>::infinity()), (std::vector<double>{0, 1}));
  // Too wide for a finite step: the bounds themselves.
  const auto wide = NiceTicks(-1e308, 1e308);
  ASSERT_GE(wide.size(), 2u);
  EXPECT_LT(wide.front(), wide.back());
  // A count below 1 is 1.
  ExpectNice(NiceTicks(0, 10, 0), 0, 10);
  // Values too close to label apart are widened, and their labels differ.
  const auto close = NiceTicks(1e15, 1e15 + 1e-3);
  ASSERT_GE(close.size(), 2u);
  EXPECT_NE(TickLabel(close[0]), TickLabel(close[1]));
}

TEST(TickLabel, PlainShortText) {
  EXPECT_EQ(TickLabel(0), "0");
  EXPECT_EQ(TickLabel(-0.0), "0");
  EXPECT_EQ(TickLabel(200), "200");
  EXPECT_EQ(TickLabel(0.5), "0.5");
  EXPECT_EQ(TickLabel(-2.5), "-2.5");
  EXPECT_EQ(TickLabel(0.1 * 3), "0.3");
  EXPECT_EQ(TickLabel(41 * 0.02), "0.82");
  EXPECT_EQ(TickLabel(1e6), "1000000");
  EXPECT_EQ(TickLabel(250000), "250000");
  EXPECT_EQ(TickLabel(123456.5), "123456.5");
  EXPECT_EQ(TickLabel(0.0001), "0.0001");
  // Every tick of a range labels distinctly.
  for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{{0, 937}, {0.83, 0.91}, {-3.2, 7.5}}) {
    const auto t = NiceTicks(lo, hi);
    for (std::size_t i = 1; i < t.size(); ++i) EXPECT_NE(TickLabel(t[i - 1]), TickLabel(t[i]));
  }
}

TEST(PlotText, WidthIsTheGlyphAdvance) {
  EXPECT_EQ(TextWidth(""), 0);
  EXPECT_EQ(TextWidth("a"), kGlyphAdvance);
  EXPECT_EQ(TextWidth("Hello", 1), 5 * kGlyphAdvance);
  EXPECT_EQ(TextWidth("Hello", 3), 15 * kGlyphAdvance);
  EXPECT_EQ(TextWidth("Hello", 0), TextWidth("Hello", 1));
  EXPECT_EQ(TextHeight(2), 2 * kGlyphHeight);
}

TEST(PlotText, DrawsInTheColourInsideItsBox) {
  const Color red{200, 10, 20};
  for (int scale : {1, 2, 3}) {
    sim::RgbImage img = Blank(200, 60);
    const std::string text = "Ag|y9_";
    const int w = DrawText(img, 10, 5, text, red, scale);
    EXPECT_EQ(w, TextWidth(text, scale));
    const int inside = Count(img, red, 10, 5, 10 + w, 5 + TextHeight(scale));
    EXPECT_GT(inside, 6 * 5 * scale * scale);  // some pixels per glyph
    EXPECT_EQ(Count(img, red), inside);        // none outside the box
    EXPECT_EQ(Count(img, red) + Count(img, {255, 255, 255}), img.width * img.height);
  }
  // Turned text fills the turned box.
  sim::RgbImage up = Blank(60, 200);
  const int h = DrawTextUp(up, 5, 10, "Label", red, 2);
  EXPECT_EQ(h, TextWidth("Label", 2));
  EXPECT_GT(Count(up, red), 0);
  EXPECT_EQ(Count(up, red, 5, 10, 5 + TextHeight(2), 10 + h), Count(up, red));
}

TEST(PlotText, EveryGlyphIsDistinctAndUnknownBytesAreQuestionMarks) {
  std::vector<std::vector<std::uint8_t>> seen;
  for (int c = 32; c <= 126; ++c) {
    sim::RgbImage img = Blank(kGlyphAdvance, kGlyphHeight);
    DrawText(img, 0, 0, std::string(1, static_cast<char>(c)), {0, 0, 0});
    const int ink = Count(img, {0, 0, 0});
    if (c == ' ') {
      EXPECT_EQ(ink, 0);
    } else {
      EXPECT_GT(ink, 0) << static_cast<char>(c);
      EXPECT_EQ(Count(img, {0, 0, 0}, kGlyphWidth, 0, kGlyphAdvance, kGlyphHeight), 0) << static_cast<char>(c);
    }
    EXPECT_EQ(std::find(seen.begin(), seen.end(), img.rgb), seen.end()) << static_cast<char>(c);
    seen.push_back(img.rgb);
  }
  sim::RgbImage q = Blank(30, 10), other = Blank(30, 10);
  DrawText(q, 0, 0, "???", {0, 0, 0});
  DrawText(other, 0, 0, std::string("\n\x01\xc3"), {0, 0, 0});
  EXPECT_EQ(q.rgb, other.rgb);
}

TEST(PlotText, ClipsAtTheEdges) {
  sim::RgbImage img = Blank(20, 10);
  DrawText(img, -7, -3, "clipped text", {0, 0, 0}, 2);
  DrawText(img, 15, 8, "x", {0, 0, 0}, 4);
  DrawText(img, -100000, 100000, "far", {0, 0, 0}, 1000);
  DrawTextUp(img, -3, -50, "turned", {0, 0, 0}, 3);
  DrawText(img, 0, std::numeric_limits<int>::max(), "edge", {0, 0, 0}, 1000);
  DrawText(img, std::numeric_limits<int>::min(), std::numeric_limits<int>::min(), "edge", {0, 0, 0}, 1000);
  DrawTextUp(img, std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), "edge", {0, 0, 0}, 1000);
  DrawTextUp(img, std::numeric_limits<int>::min(), 0, "edge", {0, 0, 0}, 1000);
  DrawLine(img, -100, -100, 100, 50, {0, 0, 0}, 3);
  FillRect(img, -5, -5, 1000, 2, {0, 0, 0});
  EXPECT_EQ(img.rgb.size(), 20u * 10 * 3);
  EXPECT_GT(Count(img, {0, 0, 0}), 0);
  sim::RgbImage empty = Blank(0, 0);
  DrawText(empty, 0, 0, "x", {0, 0, 0});
  DrawLine(empty, 0, 0, 5, 5, {0, 0, 0}, 2);
  EXPECT_TRUE(empty.rgb.empty());
}

TEST(PlotLine, ConnectsItsEnds) {
  const Color c{1, 2, 3};
  sim::RgbImage img = Blank(50, 50);
  DrawLine(img, 5, 40, 45, 10, c, 1);
  EXPECT_EQ(At(img, 5, 40), c);
  EXPECT_EQ(At(img, 45, 10), c);
  for (int x = 5; x <= 45; ++x) EXPECT_EQ(Count(img, c, x, 0, x + 1, 50), 1) << x;  // one per column
  EXPECT_EQ(Count(img, c), 41);
  // Two pixels wide: a 2 x 2 brush at each of the 41 points.
  sim::RgbImage thick = Blank(50, 50);
  DrawLine(thick, 5, 25, 45, 25, c, 2);
  EXPECT_EQ(Count(thick, c), 2 * 42);
  EXPECT_EQ(Blobs(thick, c).size(), 1u);
}

TEST(PlotColors, PaletteIsDistinctAndRepeats) {
  for (std::size_t i = 0; i < 7; ++i) {
    for (std::size_t j = i + 1; j < 7; ++j) EXPECT_NE(SeriesColor(i), SeriesColor(j)) << i << " " << j;
    EXPECT_NE(SeriesColor(i), (Color{0, 0, 0}));
    EXPECT_NE(SeriesColor(i), (Color{255, 255, 255}));
    EXPECT_EQ(SeriesColor(i), SeriesColor(i + 7));
  }
}

BarChart TwoByTwo(double a0, double b0, double a1, double b1) {
  BarChart chart;
  chart.title = "Coverage by plan";
  chart.y_label = "coverage";
  chart.groups = {"office", "warehouse"};
  chart.series = {{"frontier", {a0, b0}, {}}, {"ralc", {a1, b1}, {}}};
  return chart;
}

TEST(BarChart, TallerValuesMakeTallerBars) {
  const sim::RgbImage img = RenderBars(TwoByTwo(10, 40, 30, 20));
  ASSERT_EQ(img.width, 800);
  ASSERT_EQ(img.height, 500);
  const auto s0 = Bars(img, SeriesColor(0)), s1 = Bars(img, SeriesColor(1));
  ASSERT_EQ(s0.size(), 2u);
  ASSERT_EQ(s1.size(), 2u);
  EXPECT_EQ(s0[0].y1, s1[0].y1);  // one baseline
  // Order in each group: series 0 then series 1; groups left to right.
  EXPECT_LT(s0[0].x1, s1[0].x0);
  EXPECT_LT(s1[0].x1, s0[1].x0);
  EXPECT_LT(s0[1].x1, s1[1].x0);
  EXPECT_GT(s0[1].pixels, s0[0].pixels);
  EXPECT_GT(s1[0].pixels, s1[1].pixels);
  // Heights in proportion to the values (0 at the baseline).
  const double h10 = s0[0].y1 - s0[0].y0 + 1, h40 = s0[1].y1 - s0[1].y0 + 1, h30 = s1[0].y1 - s1[0].y0 + 1;
  EXPECT_NEAR(h40 / h10, 4.0, 0.1);
  EXPECT_NEAR(h30 / h10, 3.0, 0.1);
  // Equal widths.
  EXPECT_EQ(s0[0].x1 - s0[0].x0, s1[1].x1 - s1[1].x0);
  // The legend shows both colours above the plot.
  EXPECT_EQ(Blobs(img, SeriesColor(0)).size(), 3u);
  EXPECT_EQ(Blobs(img, SeriesColor(1)).size(), 3u);
}

TEST(BarChart, MissingValuesDrawNoBar) {
  BarChart chart = TwoByTwo(10, 40, kNaN, 20);
  chart.series[1].values.pop_back();  // and a missing entry: group 1 of series 1 is missing too
  chart.series[1].values.push_back(20);
  chart.series[0].values = {10};  // series 0 has no value for group 1
  const sim::RgbImage img = RenderBars(chart);
  const auto s0 = Bars(img, SeriesColor(0)), s1 = Bars(img, SeriesColor(1));
  ASSERT_EQ(s0.size(), 1u);
  ASSERT_EQ(s1.size(), 1u);
  EXPECT_LT(s0[0].x1, s1[0].x0);
  // Nothing of series 1's colour in group 0's slot (between series 0's bar and series 1's only bar),
  // from the top of the taller bar down to the baseline.
  const int top = std::min(s0[0].y0, s1[0].y0);
  const int slot_end = (s0[0].x1 + s1[0].x0) / 2;
  EXPECT_EQ(Count(img, SeriesColor(1), s0[0].x1 + 1, top, slot_end, s0[0].y1 + 1), 0);
  // An all-missing chart has no bar at all: each colour only in the legend.
  const sim::RgbImage none = RenderBars(TwoByTwo(kNaN, kNaN, kNaN, kNaN));
  EXPECT_EQ(Blobs(none, SeriesColor(0)).size(), 1u);
  EXPECT_EQ(Blobs(none, SeriesColor(1)).size(), 1u);
  EXPECT_LT(Count(none, SeriesColor(0)), 400);
}

TEST(BarChart, ErrorBarsReachAboveTheBar) {
  BarChart chart = TwoByTwo(10, 40, 30, 20);
  chart.series[0].errors = {2, 5};
  const sim::RgbImage img = RenderBars(chart);
  const auto s0 = Bars(img, SeriesColor(0));
  ASSERT_EQ(s0.size(), 2u);
  for (const auto& bar : s0) {
    const int cx = (bar.x0 + bar.x1) / 2;
    const int above = Count(img, {0, 0, 0}, cx - 3, bar.y0 - 60, cx + 4, bar.y0);
    EXPECT_GT(above, 4);
  }
  // The error bar of 40 +- 5 reaches 5/40 of the bar's height above it.
  const int cx = (s0[1].x0 + s0[1].x1) / 2;
  int highest = s0[1].y0;
  while (highest > 0 && At(img, cx, highest - 1) == Color{0, 0, 0}) --highest;
  EXPECT_NEAR(s0[1].y0 - highest, (s0[1].y1 - s0[1].y0 + 1) * 5.0 / 40.0, 3.0);
}

TEST(BarChart, NegativeValuesGrowDownFromZero) {
  const sim::RgbImage img = RenderBars(TwoByTwo(-10, 20, 5, -15));
  const auto b0 = Blobs(img, SeriesColor(0));
  // Legend swatch plus two bars, the negative one wholly below the positive one.
  std::vector<Blob> bars;
  for (const auto& b : b0) {
    if (b.pixels > 500) bars.push_back(b);
  }
  ASSERT_EQ(bars.size(), 2u);
  std::sort(bars.begin(), bars.end(), [](const Blob& a, const Blob& b) { return a.x0 < b.x0; });
  EXPECT_GT(bars[0].y0, bars[1].y1);  // group 0 (-10) below group 1 (+20)
  EXPECT_NEAR((bars[1].y1 - bars[1].y0 + 1) / double(bars[0].y1 - bars[0].y0 + 1), 2.0, 0.15);
}

TEST(BarChart, DegenerateChartsRender) {
  std::vector<BarChart> charts;
  charts.push_back({});
  charts.push_back({"only groups", "", {"a", "b"}, {}});
  charts.push_back({"only series", "y", {}, {{"s", {1, 2}, {}}}});
  charts.push_back(TwoByTwo(kNaN, kNaN, kNaN, kNaN));
  charts.push_back(TwoByTwo(0, 0, 0, 0));
  charts.push_back(TwoByTwo(5, 5, 5, 5));
  charts.push_back(TwoByTwo(1e300, -1e300, 1e-300, 0));
  charts.push_back(TwoByTwo(std::numeric_limits<double>::infinity(), 1, 2, 3));
  charts.push_back(TwoByTwo(1e-9, 2e-9, 3e-9, 4e-9));
  BarChart huge_errors = TwoByTwo(1, 2, 3, 4);
  huge_errors.series[0].errors = {1e308, -5, kNaN};
  charts.push_back(huge_errors);
  BarChart one{"one", "", {"g"}, {{"s", {0.7}, {0.1}}}};
  charts.push_back(one);
  BarChart many{std::string(300, 'T'), std::string(300, 'Y'), {}, {}};
  for (int g = 0; g < 60; ++g) many.groups.push_back("group number " + std::to_string(g));
  for (int i = 0; i < 20; ++i) many.series.push_back({"series " + std::to_string(i), std::vector<double>(60, i), {}});
  charts.push_back(many);
  for (const auto& chart : charts) {
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{800, 500}, {300, 200}, {40, 30}, {1, 1}, {0, 0}}) {
      const sim::RgbImage img = RenderBars(chart, w, h);
      EXPECT_EQ(img.width, w);
      EXPECT_EQ(img.height, h);
      EXPECT_EQ(img.rgb.size(), static_cast<std::size_t>(w) * h * 3);
    }
  }
  EXPECT_EQ(RenderBars({}, -5, 10).width, 0);
  // One value still makes a bar.
  EXPECT_EQ(Bars(RenderBars(one), SeriesColor(0)).size(), 1u);
}

LineChart Rising() {
  LineChart chart;
  chart.title = "Coverage over time";
  chart.x_label = "time (s)";
  chart.y_label = "coverage";
  chart.series = {{"rising", {{0, 0}, {5, 2.5}, {10, 5}}}, {"empty", {}}, {"falling", {{0, 10}, {10, 6}}}};
  return chart;
}

TEST(LineChart, DrawsEachSeriesInItsColour) {
  const sim::RgbImage img = RenderLines(Rising());
  ASSERT_EQ(img.width, 800);
  ASSERT_EQ(img.height, 500);
  auto largest = [&](Color c) {
    auto blobs = Blobs(img, c);
    return *std::max_element(blobs.begin(), blobs.end(),
                             [](const Blob& a, const Blob& b) { return a.pixels < b.pixels; });
  };
  const Blob rising = largest(SeriesColor(0)), falling = largest(SeriesColor(2));
  EXPECT_GT(rising.x1 - rising.x0, 400);  // spans the plot
  EXPECT_GT(rising.y_at_left, rising.y_at_right);
  EXPECT_LT(falling.y_at_left, falling.y_at_right);
  EXPECT_LT(falling.y1, rising.y0 + (rising.y1 - rising.y0) / 2);  // 6..10 is above 0..5 mostly
  // The empty series is in the legend only: a small swatch.
  const int empty = Count(img, SeriesColor(1));
  EXPECT_GT(empty, 0);
  EXPECT_LT(empty, 200);
  EXPECT_GT(Count(img, SeriesColor(0)), 5 * empty);
}

TEST(LineChart, DegenerateChartsRender) {
  std::vector<LineChart> charts;
  charts.push_back({});
  charts.push_back({"t", "x", "y", {{"empty", {}}}});
  charts.push_back({"single point", "x", "y", {{"p", {{3, 4}}}}});
  charts.push_back({"same points", "x", "y", {{"p", {{3, 4}, {3, 4}, {3, 4}}}}});
  charts.push_back({"flat", "x", "y", {{"p", {{0, 4}, {10, 4}}}}});
  charts.push_back({"vertical", "x", "y", {{"p", {{2, 0}, {2, 10}}}}});
  charts.push_back(
      {"nan", "x", "y", {{"p", {{kNaN, 1}, {1, kNaN}, {2, 3}, {std::numeric_limits<double>::infinity(), 1}}}}});
  charts.push_back({"huge", "x", "y", {{"p", {{-1e308, -1e308}, {1e308, 1e308}}}}});
  charts.push_back({"tiny", "x", "y", {{"p", {{0, 1e-300}, {1e-300, 2e-300}}}}});
  LineChart dense{"dense", "x", "y", {{"sin", {}}}};
  for (int i = 0; i < 2000; ++i) dense.series[0].points.push_back({i * 0.01, std::sin(i * 0.01)});
  charts.push_back(dense);
  for (const auto& chart : charts) {
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{800, 500}, {300, 200}, {40, 30}, {1, 1}, {0, 0}}) {
      const sim::RgbImage img = RenderLines(chart, w, h);
      EXPECT_EQ(img.width, w);
      EXPECT_EQ(img.height, h);
      EXPECT_EQ(img.rgb.size(), static_cast<std::size_t>(w) * h * 3);
    }
  }
  // A single point still shows (as its marker), beyond the legend swatch.
  const sim::RgbImage point = RenderLines(charts[2]);
  EXPECT_EQ(Blobs(point, SeriesColor(0)).size(), 2u);
}

TEST(PlotTile, GridOfPanels) {
  sim::RgbImage a = Blank(100, 50, {10, 10, 10}), b = Blank(80, 60, {20, 20, 20}), c = Blank(30, 30, {30, 30, 30});
  const sim::RgbImage two = Tile({a, b, c}, 2, 10);
  EXPECT_EQ(two.width, 2 * 100 + 10);
  EXPECT_EQ(two.height, 2 * 60 + 10);
  EXPECT_EQ(At(two, 0, 0), (Color{10, 10, 10}));
  EXPECT_EQ(At(two, 99, 49), (Color{10, 10, 10}));
  EXPECT_EQ(At(two, 99, 50), (Color{255, 255, 255}));
  EXPECT_EQ(At(two, 105, 5), (Color{255, 255, 255}));  // the gap
  EXPECT_EQ(At(two, 110, 0), (Color{20, 20, 20}));
  EXPECT_EQ(At(two, 189, 59), (Color{20, 20, 20}));
  EXPECT_EQ(At(two, 0, 70), (Color{30, 30, 30}));
  EXPECT_EQ(At(two, 29, 99), (Color{30, 30, 30}));
  EXPECT_EQ(At(two, 30, 70), (Color{255, 255, 255}));
  EXPECT_EQ(Count(two, {20, 20, 20}), 80 * 60);

  const sim::RgbImage row = Tile({a, b, c}, 5, 4);  // more columns than panels: one row
  EXPECT_EQ(row.width, 100 * 3 + 2 * 4);
  EXPECT_EQ(row.height, 60);
  const sim::RgbImage column = Tile({a, b, c}, 0, 0);  // below 1: one column
  EXPECT_EQ(column.width, 100);
  EXPECT_EQ(column.height, 3 * 60);
  EXPECT_EQ(Tile({}, 3).width, 0);
  EXPECT_EQ(Tile({Blank(0, 0), a}, 2).width, 2 * 100 + 10);
  const sim::RgbImage charts = Tile({RenderBars(TwoByTwo(1, 2, 3, 4)), RenderLines(Rising())}, 2);
  EXPECT_EQ(charts.width, 1610);
  EXPECT_EQ(charts.height, 500);
}

TEST(PlotPng, WritesAPngFile) {
  TempDir dir;
  const std::string path = dir.path() + "/bars.png";
  sim::WritePng(RenderBars(TwoByTwo(10, 40, 30, 20)), path);
  const std::string png = ralc::testing::ReadFile(path);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

}  // namespace
}  // namespace ralc::evaluation::plot
