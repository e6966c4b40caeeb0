#include "components/evaluation/core/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace ralc::evaluation::plot {
namespace {

// The font, glyph c - 32 for c in 32..126: five column bytes, bit r of column x set when the pixel in
// column x and row r (0 = top) is on. Capitals and digits use rows 0..6, row 7 holds descenders.
constexpr std::uint8_t kFont[95][5] = {
    {0x00, 0x00, 0x00, 0x00, 0x00},  // ' '
    {0x00, 0x00, 0x5F, 0x00, 0x00},  // '!'
    {0x00, 0x03, 0x00, 0x03, 0x00},  // '"'
    {0x14, 0x7F, 0x14, 0x7F, 0x14},  // '#'
    {0x24, 0x2A, 0x7F, 0x2A, 0x12},  // '$'
    {0x23, 0x13, 0x08, 0x64, 0x62},  // '%'
    {0x36, 0x49, 0x55, 0x22, 0x50},  // '&'
    {0x00, 0x00, 0x03, 0x00, 0x00},  // quote
    {0x00, 0x1C, 0x22, 0x41, 0x00},  // '('
    {0x00, 0x41, 0x22, 0x1C, 0x00},  // ')'
    {0x14, 0x08, 0x3E, 0x08, 0x14},  // '*'
    {0x08, 0x08, 0x3E, 0x08, 0x08},  // '+'
    {0x00, 0xA0, 0x60, 0x00, 0x00},  // ','
    {0x08, 0x08, 0x08, 0x08, 0x08},  // '-'
    {0x00, 0x60, 0x60, 0x00, 0x00},  // '.'
    {0x20, 0x10, 0x08, 0x04, 0x02},  // '/'
    {0x3E, 0x51, 0x49, 0x45, 0x3E},  // '0'
    {0x00, 0x42, 0x7F, 0x40, 0x00},  // '1'
    {0x42, 0x61, 0x51, 0x49, 0x46},  // '2'
    {0x21, 0x41, 0x45, 0x4B, 0x31},  // '3'
    {0x18, 0x14, 0x12, 0x7F, 0x10},  // '4'
    {0x27, 0x45, 0x45, 0x45, 0x39},  // '5'
    {0x3C, 0x4A, 0x49, 0x49, 0x30},  // '6'
    {0x01, 0x71, 0x09, 0x05, 0x03},  // '7'
    {0x36, 0x49, 0x49, 0x49, 0x36},  // '8'
    {0x06, 0x49, 0x49, 0x29, 0x1E},  // '9'
    {0x00, 0x36, 0x36, 0x00, 0x00},  // ':'
    {0x00, 0x56, 0x36, 0x00, 0x00},  // ';'
    {0x08, 0x14, 0x22, 0x41, 0x00},  // '<'
    {0x14, 0x14, 0x14, 0x14, 0x14},  // '='
    {0x00, 0x41, 0x22, 0x14, 0x08},  // '>'
    {0x02, 0x01, 0x51, 0x09, 0x06},  // '?'
    {0x32, 0x49, 0x79, 0x41, 0x3E},  // '@'
    {0x7E, 0x09, 0x09, 0x09, 0x7E},  // 'A'
    {0x7F, 0x49, 0x49, 0x49, 0x36},  // 'B'
    {0x3E, 0x41, 0x41, 0x41, 0x22},  // 'C'
    {0x7F, 0x41, 0x41, 0x22, 0x1C},  // 'D'
    {0x7F, 0x49, 0x49, 0x49, 0x41},  // 'E'
    {0x7F, 0x09, 0x09, 0x09, 0x01},  // 'F'
    {0x3E, 0x41, 0x49, 0x49, 0x7A},  // 'G'
    {0x7F, 0x08, 0x08, 0x08, 0x7F},  // 'H'
    {0x00, 0x41, 0x7F, 0x41, 0x00},  // 'I'
    {0x20, 0x40, 0x41, 0x3F, 0x01},  // 'J'
    {0x7F, 0x08, 0x14, 0x22, 0x41},  // 'K'
    {0x7F, 0x40, 0x40, 0x40, 0x40},  // 'L'
    {0x7F, 0x02, 0x0C, 0x02, 0x7F},  // 'M'
    {0x7F, 0x04, 0x08, 0x10, 0x7F},  // 'N'
    {0x3E, 0x41, 0x41, 0x41, 0x3E},  // 'O'
    {0x7F, 0x09, 0x09, 0x09, 0x06},  // 'P'
    {0x3E, 0x41, 0x51, 0x21, 0x5E},  // 'Q'
    {0x7F, 0x09, 0x19, 0x29, 0x46},  // 'R'
    {0x46, 0x49, 0x49, 0x49, 0x31},  // 'S'
    {0x01, 0x01, 0x7F, 0x01, 0x01},  // 'T'
    {0x3F, 0x40, 0x40, 0x40, 0x3F},  // 'U'
    {0x1F, 0x20, 0x40, 0x20, 0x1F},  // 'V'
    {0x3F, 0x40, 0x38, 0x40, 0x3F},  // 'W'
    {0x63, 0x14, 0x08, 0x14, 0x63},  // 'X'
    {0x07, 0x08, 0x70, 0x08, 0x07},  // 'Y'
    {0x61, 0x51, 0x49, 0x45, 0x43},  // 'Z'
    {0x00, 0x7F, 0x41, 0x41, 0x00},  // '['
    {0x02, 0x04, 0x08, 0x10, 0x20},  // backslash
    {0x00, 0x41, 0x41, 0x7F, 0x00},  // ']'
    {0x04, 0x02, 0x01, 0x02, 0x04},  // '^'
    {0x80, 0x80, 0x80, 0x80, 0x80},  // '_'
    {0x00, 0x01, 0x02, 0x00, 0x00},  // '`'
    {0x20, 0x54, 0x54, 0x54, 0x78},  // 'a'
    {0x7F, 0x48, 0x44, 0x44, 0x38},  // 'b'
    {0x38, 0x44, 0x44, 0x44, 0x20},  // 'c'
    {0x38, 0x44, 0x44, 0x48, 0x7F},  // 'd'
    {0x38, 0x54, 0x54, 0x54, 0x18},  // 'e'
    {0x08, 0x7E, 0x09, 0x01, 0x02},  // 'f'
    {0x18, 0xA4, 0xA4, 0xA4, 0x7C},  // 'g'
    {0x7F, 0x08, 0x04, 0x04, 0x78},  // 'h'
    {0x00, 0x44, 0x7D, 0x40, 0x00},  // 'i'
    {0x40, 0x80, 0x84, 0x7D, 0x00},  // 'j'
    {0x7F, 0x10, 0x28, 0x44, 0x00},  // 'k'
    {0x00, 0x41, 0x7F, 0x40, 0x00},  // 'l'
    {0x7C, 0x04, 0x18, 0x04, 0x78},  // 'm'
    {0x7C, 0x08, 0x04, 0x04, 0x78},  // 'n'
    {0x38, 0x44, 0x44, 0x44, 0x38},  // 'o'
    {0xFC, 0x24, 0x24, 0x24, 0x18},  // 'p'
    {0x18, 0x24, 0x24, 0x24, 0xFC},  // 'q'
    {0x7C, 0x08, 0x04, 0x04, 0x08},  // 'r'
    {0x48, 0x54, 0x54, 0x54, 0x24},  // 's'
    {0x04, 0x3F, 0x44, 0x40, 0x20},  // 't'
    {0x3C, 0x40, 0x40, 0x20, 0x7C},  // 'u'
    {0x1C, 0x20, 0x40, 0x20, 0x1C},  // 'v'
    {0x3C, 0x40, 0x30, 0x40, 0x3C},  // 'w'
    {0x44, 0x28, 0x10, 0x28, 0x44},  // 'x'
    {0x1C, 0xA0, 0xA0, 0xA0, 0x7C},  // 'y'
    {0x44, 0x64, 0x54, 0x4C, 0x44},  // 'z'
    {0x00, 0x08, 0x36, 0x41, 0x00},  // '{'
    {0x00, 0x00, 0x7F, 0x00, 0x00},  // '|'
    {0x00, 0x41, 0x36, 0x08, 0x00},  // '}'
    {0x08, 0x04, 0x08, 0x10, 0x08},  // '~'
};

constexpr Color kBlack{0, 0, 0};
constexpr Color kGrid{225, 225, 225};
constexpr Color kMissing{150, 150, 150};

// Capital letters and digits are this many rows tall (the rest of the cell is the descender row).
constexpr int kCapHeight = 7;

void Put(sim::RgbImage& img, int x, int y, Color c) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  const std::size_t i = (static_cast<std::size_t>(y) * img.width + x) * 3;
  if (i + 2 >= img.rgb.size()) return;
  img.rgb[i] = c.r;
  img.rgb[i + 1] = c.g;
  img.rgb[i + 2] = c.b;
}

const std::uint8_t* Glyph(char ch) {
  const int code = static_cast<unsigned char>(ch);
  return kFont[(code < 32 || code > 126) ? '?' - 32 : code - 32];
}

int Scale(int scale) { return std::clamp(scale, 1, 1000); }

// A pixel coordinate from a double: rounded, and kept well inside int (NaN counts as 0).
int Px(double v) {
  if (!std::isfinite(v)) return 0;
  return static_cast<int>(std::lround(std::clamp(v, -1e7, 1e7)));
}

// The width of the ink of `text`: TextWidth without the empty column after the last glyph.
int Ink(const std::string& text, int scale) { return text.empty() ? 0 : TextWidth(text, scale) - Scale(scale); }

struct Fitted {
  std::string text;
  int scale = 1;
};

// `text` cut to fit its ink in `max_width` at `scale`, ending in ".." when cut (empty when not even three
// glyphs fit).
std::string Cut(const std::string& text, int max_width, int scale) {
  if (Ink(text, scale) <= max_width) return text;
  const long long chars = (static_cast<long long>(max_width) + Scale(scale)) / (kGlyphAdvance * Scale(scale));
  if (chars < 3) return "";
  return text.substr(0, static_cast<std::size_t>(chars - 2)) + "..";
}

// `text` at the largest scale <= `scale` whose ink fits in `max_width`, else cut to fit at scale 1.
Fitted Fit(const std::string& text, int max_width, int scale) {
  for (int s = Scale(scale); s >= 1; --s) {
    if (Ink(text, s) <= max_width) return {text, s};
  }
  return {Cut(text, max_width, 1), 1};
}

// Sizes of a chart's parts, from the image size.
struct Style {
  int s = 1;       // text scale; also line thickness
  int title = 2;   // title scale
  int margin = 6;  // space around the chart and between its parts
  int tick = 3;    // length of a tick mark
};

Style StyleFor(int width, int height) {
  Style st;
  st.s = (width >= 480 && height >= 360) ? 2 : 1;
  st.title = st.s + 1;
  st.margin = 6 * st.s;
  st.tick = 3 * st.s;
  return st;
}

// A linear map from values to pixels: lo to pixel p0, hi to pixel p1 (any order). A range that is empty
// or not finite maps everything to the middle; values far outside are held within a range's length.
struct Axis {
  double lo = 0, hi = 1;
  int p0 = 0, p1 = 1;

  double Pixel(double v) const {
    const double span = hi - lo;
    double t = 0.5;
    if (span > 0 && std::isfinite(span)) t = (v - lo) / span;
    if (!std::isfinite(t)) t = 0.5;
    t = std::clamp(t, -1.0, 2.0);
    return p0 + t * (p1 - p0);
  }
};

// The title centred on top and the legend (rows of a swatch and a label per entry, each row centred)
// under it. `line_swatch`: a short thick line (for line charts) instead of a square. Returns the first
// row below them.
int DrawHeader(sim::RgbImage& img, const std::string& title, const std::vector<std::string>& labels, bool line_swatch,
               const Style& st) {
  const int s = st.s;
  const int avail = img.width - 2 * st.margin;
  int y = st.margin;
  if (!title.empty()) {
    const Fitted f = Fit(title, avail, st.title);
    DrawText(img, (img.width - Ink(f.text, f.scale)) / 2, y, f.text, kBlack, f.scale);
    y += TextHeight(f.scale) + st.margin;
  }
  if (labels.empty()) return y;
  const int swatch = line_swatch ? 14 * s : kCapHeight * s;
  const int gap = 4 * s, spacing = 12 * s;
  struct Item {
    std::string text;
    int width;
    std::size_t index;
  };
  std::vector<std::vector<Item>> rows(1);
  int row_width = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::string text = Cut(labels[i], avail - swatch - gap, s);
    const int w = swatch + gap + Ink(text, s);
    if (!rows.back().empty() && row_width + spacing + w > avail) {
      rows.emplace_back();
      row_width = 0;
    }
    row_width += (rows.back().empty() ? 0 : spacing) + w;
    rows.back().push_back({text, w, i});
  }
  for (const auto& row : rows) {
    int total = 0;
    for (const auto& item : row) total += item.width;
    total += spacing * static_cast<int>(row.size() - 1);
    int x = (img.width - total) / 2;
    for (const auto& item : row) {
      const Color c = SeriesColor(item.index);
      if (line_swatch) {
        FillRect(img, x, y + 3 * s, x + swatch, y + 3 * s + s, c);
        FillRect(img, x + swatch / 2 - s, y + 2 * s, x + swatch / 2 + 2 * s, y + 5 * s, c);
      } else {
        FillRect(img, x, y, x + swatch, y + swatch, c);
      }
      DrawText(img, x + swatch + gap, y, item.text, kBlack, s);
      x += item.width + spacing;
    }
    y += TextHeight(s) + 2 * s;
  }
  return y + st.margin;
}

// The plot area: columns x0 <= x < x1, rows y0 <= y <= y1 (y1 is the lowest row; the axes are drawn
// just outside, at column x0 - 1 and row y1 + 1).
struct Frame {
  int x0 = 0, y0 = 0, x1 = 1, y1 = 0;
};

// The left margin the y axis needs: the turned label, the tick labels and the tick marks.
int YAxisWidth(const std::vector<double>& ticks, const std::string& y_label, const Style& st) {
  int labels = 0;
  for (double t : ticks) labels = std::max(labels, Ink(TickLabel(t), st.s));
  return st.margin + (y_label.empty() ? 0 : TextHeight(st.s) + st.margin) + labels + st.s + st.tick + 1;
}

Frame MakeFrame(const sim::RgbImage& img, int left, int top, int right, int bottom) {
  Frame f;
  f.x0 = std::max(1, left);
  f.x1 = std::max(f.x0 + 1, img.width - right);
  f.y0 = top;
  f.y1 = std::max(f.y0, img.height - bottom - 2);
  return f;
}

// Grid lines, tick marks and labels of the y axis, and its label turned along it.
void DrawYAxis(sim::RgbImage& img, const Frame& f, const Axis& axis, const std::vector<double>& ticks,
               const std::string& y_label, const Style& st) {
  const int s = st.s;
  for (double t : ticks) {
    const int py = Px(axis.Pixel(t));
    FillRect(img, f.x0, py, f.x1, py + 1, kGrid);
    FillRect(img, f.x0 - 1 - st.tick, py, f.x0 - 1, py + 1, kBlack);
    const std::string label = TickLabel(t);
    DrawText(img, f.x0 - 1 - st.tick - s - Ink(label, s), py - kCapHeight * s / 2, label, kBlack, s);
  }
  if (!y_label.empty()) {
    const Fitted fit = Fit(y_label, f.y1 - f.y0 + 1, s);
    const int h = Ink(fit.text, fit.scale);
    DrawTextUp(img, st.margin, (f.y0 + f.y1) / 2 - h / 2, fit.text, kBlack, fit.scale);
  }
}

void DrawAxes(sim::RgbImage& img, const Frame& f) {
  FillRect(img, f.x0 - 1, f.y0, f.x0, f.y1 + 2, kBlack);
  FillRect(img, f.x0 - 1, f.y1 + 1, f.x1, f.y1 + 2, kBlack);
}

double ValueAt(const std::vector<double>& v, std::size_t i) {
  return i < v.size() ? v[i] : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

Color SeriesColor(std::size_t i) {
  static constexpr Color kPalette[] = {{0, 114, 178},   {230, 159, 0},  {0, 158, 115}, {213, 94, 0},
                                       {204, 121, 167}, {86, 180, 233}, {240, 228, 66}};
  return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

int TextWidth(const std::string& text, int scale) {
  const long long w = static_cast<long long>(text.size()) * kGlyphAdvance * Scale(scale);
  return static_cast<int>(std::min<long long>(w, std::numeric_limits<int>::max()));
}

int TextHeight(int scale) { return kGlyphHeight * Scale(scale); }

int DrawText(sim::RgbImage& img, int x, int y, const std::string& text, Color c, int scale) {
  const int s = Scale(scale);
  if (y >= img.height || static_cast<long long>(y) + kGlyphHeight * s <= 0) return TextWidth(text, s);
  long long pen = x;
  for (char ch : text) {
    if (pen >= img.width) break;
    if (pen + kGlyphAdvance * s > 0) {
      const std::uint8_t* g = Glyph(ch);
      const int px = static_cast<int>(pen);
      for (int col = 0; col < kGlyphWidth; ++col) {
        for (int row = 0; row < kGlyphHeight; ++row) {
          if ((g[col] >> row) & 1) FillRect(img, px + col * s, y + row * s, px + (col + 1) * s, y + (row + 1) * s, c);
        }
      }
    }
    pen += kGlyphAdvance * s;
  }
  return TextWidth(text, s);
}

int DrawTextUp(sim::RgbImage& img, int x, int y, const std::string& text, Color c, int scale) {
  const int s = Scale(scale);
  const int height = TextWidth(text, s);
  if (x >= img.width || static_cast<long long>(x) + kGlyphHeight * s <= 0) return height;
  const long long bottom = static_cast<long long>(y) + height;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const long long base = bottom - static_cast<long long>(i) * kGlyphAdvance * s;  // below this glyph
    if (base <= 0) break;
    if (base - kGlyphAdvance * s >= img.height) continue;
    const std::uint8_t* g = Glyph(text[i]);
    for (int col = 0; col < kGlyphWidth; ++col) {
      const int py = static_cast<int>(base - (col + 1) * s);
      for (int row = 0; row < kGlyphHeight; ++row) {
        if ((g[col] >> row) & 1) FillRect(img, x + row * s, py, x + (row + 1) * s, py + s, c);
      }
    }
  }
  return height;
}

sim::RgbImage Blank(int width, int height, Color background) {
  sim::RgbImage img;
  img.width = std::max(0, width);
  img.height = std::max(0, height);
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  for (std::size_t i = 0; i < img.rgb.size(); i += 3) {
    img.rgb[i] = background.r;
    img.rgb[i + 1] = background.g;
    img.rgb[i + 2] = background.b;
  }
  return img;
}

void FillRect(sim::RgbImage& img, int x0, int y0, int x1, int y1, Color c) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, img.width);
  y1 = std::min(y1, img.height);
  if (img.rgb.size() < static_cast<std::size_t>(std::max(0, img.width)) * std::max(0, img.height) * 3) return;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) Put(img, x, y, c);
  }
}

void DrawLine(sim::RgbImage& img, int x0, int y0, int x1, int y1, Color c, int thickness) {
  const int t = std::clamp(thickness, 1, 1000);
  const int off = (t - 1) / 2;
  // Bresenham in 64 bits, so that far-away ends cannot overflow.
  long long x = x0, y = y0;
  const long long dx = std::llabs(static_cast<long long>(x1) - x0), dy = -std::llabs(static_cast<long long>(y1) - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  long long err = dx + dy;
  const long long w = img.width, h = img.height;
  while (true) {
    if (x + t > 0 && y + t > 0 && x - t < w && y - t < h) {
      const int ix = static_cast<int>(x) - off, iy = static_cast<int>(y) - off;
      if (t == 1) {
        Put(img, ix, iy, c);
      } else {
        FillRect(img, ix, iy, ix + t, iy + t, c);
      }
    }
    if (x == x1 && y == y1) break;
    const long long e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
}

std::vector<double> NiceTicks(double lo, double hi, int count) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
  if (lo > hi) std::swap(lo, hi);
  count = std::max(count, 1);
  const double size = std::max(std::fabs(lo), std::fabs(hi));
  if (hi - lo <= 1e-9 * size) {  // one value (or too close to tell apart in a label): widen
    if (size == 0) {
      lo = 0.0;
      hi = 1.0;
    } else {
      lo -= 0.1 * size;
      hi += 0.1 * size;
    }
  }
  const double span = hi - lo;
  if (!std::isfinite(span) || !(span > 0)) return {lo, hi};
  const double raw = span / count;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0) * mag;
  if (!std::isfinite(step) || !(step > 0)) return {lo, hi};
  const double k0 = std::floor(lo / step + 1e-9), k1 = std::ceil(hi / step - 1e-9);
  if (!std::isfinite(k0) || !std::isfinite(k1) || k1 - k0 < 1 || k1 - k0 > std::max(1000, 3 * count)) {
    return {lo, hi};
  }
  std::vector<double> ticks;
  for (double k = k0; k <= k1; k += 1) {
    double v = k * step;
    if (std::fabs(v) < 1e-9 * step) v = 0.0;
    ticks.push_back(v);
  }
  return ticks;
}

std::string TickLabel(double v) {
  if (v == 0) return "0";
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.12g", v);
  return buf;
}

sim::RgbImage RenderBars(const BarChart& chart, int width, int height) {
  sim::RgbImage img = Blank(width, height);
  if (img.width == 0 || img.height == 0) return img;
  const Style st = StyleFor(img.width, img.height);
  const int s = st.s;
  const std::size_t groups = chart.groups.size(), series = chart.series.size();

  // The value range: 0, every value and the ends of its error bar.
  double lo = 0, hi = 0;
  for (const auto& ser : chart.series) {
    for (std::size_t g = 0; g < groups; ++g) {
      const double v = ValueAt(ser.values, g);
      if (!std::isfinite(v)) continue;
      const double e = std::fabs(ValueAt(ser.errors, g));
      const double a = std::isfinite(e) ? v - e : v, b = std::isfinite(e) ? v + e : v;
      lo = std::min(lo, std::isfinite(a) ? a : v);
      hi = std::max(hi, std::isfinite(b) ? b : v);
    }
  }
  const std::vector<double> ticks = NiceTicks(lo, hi);

  std::vector<std::string> labels;
  for (const auto& ser : chart.series) labels.push_back(ser.label);
  const int top = DrawHeader(img, chart.title, labels, false, st) + kCapHeight * s / 2;
  const int bottom = st.margin + TextHeight(s) + 2 * s;
  const Frame f = MakeFrame(img, YAxisWidth(ticks, chart.y_label, st), top, st.margin, bottom);
  const Axis axis{ticks.front(), ticks.back(), f.y1, f.y0};
  DrawYAxis(img, f, axis, ticks, chart.y_label, st);

  const double slot = static_cast<double>(f.x1 - f.x0) / static_cast<double>(std::max<std::size_t>(groups, 1));
  const double bar = series > 0 ? 0.8 * slot / static_cast<double>(series) : 0.0;
  const double zero = axis.Pixel(0.0);
  const int z = Px(zero);
  for (std::size_t g = 0; g < groups; ++g) {
    const double sx = f.x0 + static_cast<double>(g) * slot;
    for (std::size_t i = 0; i < series; ++i) {
      int bx0 = Px(sx + 0.1 * slot + static_cast<double>(i) * bar),
          bx1 = Px(sx + 0.1 * slot + (static_cast<double>(i) + 1.0) * bar);
      if (bx1 - bx0 >= 8) {  // a white column between neighbours
        ++bx0;
        --bx1;
      }
      bx1 = std::max(bx1, bx0 + 1);
      const double v = ValueAt(chart.series[i].values, g);
      if (!std::isfinite(v)) {
        const Fitted na = Fit("n/a", bx1 - bx0, s);
        if (na.text == "n/a") {  // not cut
          DrawText(img, (bx0 + bx1 - Ink(na.text, na.scale)) / 2, z - TextHeight(na.scale) - s, na.text, kMissing,
                   na.scale);
        }
        continue;
      }
      const int yv = Px(axis.Pixel(v));
      if (yv < z) FillRect(img, bx0, yv, bx1, z + 1, SeriesColor(i));
      if (yv > z) FillRect(img, bx0, z, bx1, yv + 1, SeriesColor(i));
      const double e = std::fabs(ValueAt(chart.series[i].errors, g));
      if (std::isfinite(e) && e > 0) {
        const int ya = Px(axis.Pixel(v + e)), yb = Px(axis.Pixel(v - e));
        const int cx = (bx0 + bx1) / 2 - s / 2;
        const int cap = std::clamp((bx1 - bx0) / 4, 2, 6 * s);
        FillRect(img, cx, ya, cx + s, yb + 1, kBlack);
        FillRect(img, cx - cap, ya, cx + s + cap, ya + s, kBlack);
        FillRect(img, cx - cap, yb + 1 - s, cx + s + cap, yb + 1, kBlack);
      }
    }
    const Fitted name = Fit(chart.groups[g], Px(slot) - 2 * s, s);
    DrawText(img, Px(sx + slot / 2) - Ink(name.text, name.scale) / 2, f.y1 + 2 + 2 * s, name.text, kBlack, name.scale);
  }
  DrawAxes(img, f);
  if (ticks.front() < 0) FillRect(img, f.x0, z, f.x1, z + 1, kBlack);
  return img;
}

sim::RgbImage RenderLines(const LineChart& chart, int width, int height) {
  sim::RgbImage img = Blank(width, height);
  if (img.width == 0 || img.height == 0) return img;
  const Style st = StyleFor(img.width, img.height);
  const int s = st.s;

  const double inf = std::numeric_limits<double>::infinity();
  double xlo = inf, xhi = -inf, ylo = inf, yhi = -inf;
  for (const auto& ser : chart.series) {
    for (const auto& [x, y] : ser.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      xlo = std::min(xlo, x);
      xhi = std::max(xhi, x);
      ylo = std::min(ylo, y);
      yhi = std::max(yhi, y);
    }
  }
  if (xlo > xhi) xlo = xhi = ylo = yhi = 0;  // no point: the unit square
  const std::vector<double> xt = NiceTicks(xlo, xhi), yt = NiceTicks(ylo, yhi);

  std::vector<std::string> labels;
  for (const auto& ser : chart.series) labels.push_back(ser.label);
  const int top = DrawHeader(img, chart.title, labels, true, st) + kCapHeight * s / 2;
  const int bottom =
      st.margin + st.tick + 2 * s + TextHeight(s) + (chart.x_label.empty() ? 0 : TextHeight(s) + st.margin);
  const int right = std::max(st.margin, Ink(TickLabel(xt.back()), s) / 2 + s);
  const Frame f = MakeFrame(img, YAxisWidth(yt, chart.y_label, st), top, right, bottom);
  const Axis xa{xt.front(), xt.back(), f.x0, f.x1 - 1}, ya{yt.front(), yt.back(), f.y1, f.y0};

  DrawYAxis(img, f, ya, yt, chart.y_label, st);
  const int label_y = f.y1 + 2 + st.tick + s;
  for (double t : xt) {
    const int px = Px(xa.Pixel(t));
    FillRect(img, px, f.y0, px + 1, f.y1 + 1, kGrid);
    FillRect(img, px, f.y1 + 2, px + 1, f.y1 + 2 + st.tick, kBlack);
    const std::string label = TickLabel(t);
    DrawText(img, px - Ink(label, s) / 2, label_y, label, kBlack, s);
  }
  if (!chart.x_label.empty()) {
    const Fitted fit = Fit(chart.x_label, f.x1 - f.x0, s);
    DrawText(img, (f.x0 + f.x1) / 2 - Ink(fit.text, fit.scale) / 2, label_y + TextHeight(s) + st.margin / 2, fit.text,
             kBlack, fit.scale);
  }

  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const auto& points = chart.series[i].points;
    const Color c = SeriesColor(i);
    const bool markers = points.size() <= 40;
    bool have_last = false;
    int lx = 0, ly = 0;
    for (const auto& [x, y] : points) {
      if (!std::isfinite(x) || !std::isfinite(y)) {
        have_last = false;
        continue;
      }
      const int px = Px(xa.Pixel(x)), py = Px(ya.Pixel(y));
      if (have_last) DrawLine(img, lx, ly, px, py, c, s);
      if (markers) FillRect(img, px - s - 1, py - s - 1, px + s + 2, py + s + 2, c);
      have_last = true;
      lx = px;
      ly = py;
    }
  }
  DrawAxes(img, f);
  return img;
}

sim::RgbImage Tile(const std::vector<sim::RgbImage>& panels, int columns, int gap) {
  if (panels.empty()) return sim::RgbImage{};
  const int n = static_cast<int>(panels.size());
  const int cols = std::clamp(columns, 1, n), rows = (n + cols - 1) / cols;
  gap = std::max(gap, 0);
  int cw = 0, ch = 0;
  for (const auto& p : panels) {
    cw = std::max(cw, p.width);
    ch = std::max(ch, p.height);
  }
  sim::RgbImage out = Blank(cols * cw + (cols - 1) * gap, rows * ch + (rows - 1) * gap);
  for (int i = 0; i < n; ++i) {
    const auto& p = panels[i];
    if (p.width <= 0 || p.height <= 0 || p.rgb.size() < static_cast<std::size_t>(p.width) * p.height * 3) continue;
    const int ox = (i % cols) * (cw + gap), oy = (i / cols) * (ch + gap);
    for (int y = 0; y < p.height; ++y) {
      std::memcpy(&out.rgb[(static_cast<std::size_t>(oy + y) * out.width + ox) * 3],
                  &p.rgb[static_cast<std::size_t>(y) * p.width * 3], static_cast<std::size_t>(p.width) * 3);
    }
  }
  return out;
}

}  // namespace ralc::evaluation::plot
