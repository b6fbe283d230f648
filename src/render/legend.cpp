// The legend over the finished picture: a colour bar with its ends' values, or a swatch per category,
// with text from stb_easy_font (quads, filled black). Everything is clipped to the image.
#include <cmath>
#include <cstdio>
#include <math.h>  // stb_easy_font calls ceil unqualified

#include "detail.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#include <stb/stb_easy_font.h>
#pragma GCC diagnostic pop

namespace silodem::render::detail {
namespace {

// The font knows printable ASCII only: a UTF-8 sequence becomes '?', a control character a space.
std::string printable(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c >= 0x80) {
      if (c >= 0xC0) out += '?';  // a lead byte; continuation bytes are dropped
    } else if (c < 32 || c == 127) {
      out += ' ';
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

class Canvas {
 public:
  explicit Canvas(Image& image) : image_(image) {}
  int width() const { return image_.width; }
  int height() const { return image_.height; }

  // [x0, x1) × [y0, y1), clipped.
  void fill(int x0, int y0, int x1, int y1, Rgb c) {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, width()), y1 = std::min(y1, height());
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        std::uint8_t* p = &image_.rgb[(static_cast<std::size_t>(y) * width() + x) * 3];
        p[0] = c.r, p[1] = c.g, p[2] = c.b;
      }
  }
  // Lightens [x0, x1) × [y0, y1) towards white so that text stays readable over the picture.
  void veil(int x0, int y0, int x1, int y1) {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, width()), y1 = std::min(y1, height());
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        std::uint8_t* p = &image_.rgb[(static_cast<std::size_t>(y) * width() + x) * 3];
        for (int c = 0; c < 3; ++c) p[c] = static_cast<std::uint8_t>(255 - (255 - p[c]) / 4);
      }
  }
  void outline(int x0, int y0, int x1, int y1) {  // 1 px around [x0, x1) × [y0, y1)
    const Rgb black{0, 0, 0};
    fill(x0 - 1, y0 - 1, x1 + 1, y0, black);
    fill(x0 - 1, y1, x1 + 1, y1 + 1, black);
    fill(x0 - 1, y0, x0, y1, black);
    fill(x1, y0, x1 + 1, y1, black);
  }

  static int textWidth(const std::string& text, int scale) {
    std::string s = printable(text);
    return stb_easy_font_width(s.data()) * scale;
  }
  // Black text with its top left at (x, y), each font unit `scale` px.
  void text(int x, int y, const std::string& text, int scale) {
    std::string s = printable(text);
    if (s.empty()) return;
    std::vector<char> vertices(s.size() * 400 + 256);
    const int quads =
        stb_easy_font_print(0.0f, 0.0f, s.data(), nullptr, vertices.data(), static_cast<int>(vertices.size()));
    for (int q = 0; q < quads; ++q) {
      float lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
      for (int v = 0; v < 4; ++v) {
        float xy[2];
        std::memcpy(xy, vertices.data() + (q * 4 + v) * 16, sizeof xy);
        for (int c = 0; c < 2; ++c) lo[c] = std::min(lo[c], xy[c]), hi[c] = std::max(hi[c], xy[c]);
      }
      fill(x + static_cast<int>(std::lround(lo[0] * scale)), y + static_cast<int>(std::lround(lo[1] * scale)),
           x + static_cast<int>(std::lround(hi[0] * scale)), y + static_cast<int>(std::lround(hi[1] * scale)),
           Rgb{0, 0, 0});
    }
  }

 private:
  Image& image_;
};

std::string formatValue(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

}  // namespace

void drawLegend(const LegendContent& legend, Image& image) {
  if (image.width < 8 || image.height < 8) return;
  Canvas canvas(image);
  const int w = image.width, h = image.height;
  const int scale = w >= 320 && h >= 240 ? 2 : 1;
  const int margin = std::max(2, std::min(w, h) / 50);
  const int gap = 3 * scale;
  const int textHeight = 8 * scale;  // capitals are 7 font units tall; descenders reach a little lower
  // A title wider than half the picture would bury it: left out (small pictures).
  const std::string title = Canvas::textWidth(legend.label, scale) <= w / 2 ? legend.label : std::string();
  const int titleWidth = Canvas::textWidth(title, scale);

  if (legend.continuous) {
    const std::string hiText = formatValue(legend.hi), loText = formatValue(legend.lo);
    const int labelWidth = std::max(Canvas::textWidth(hiText, scale), Canvas::textWidth(loText, scale));
    const int barHeight = std::clamp(static_cast<int>(0.28 * h), 8, 200);
    const int barWidth = std::max(3, barHeight / 10);
    const int x1 = legend.left ? margin + barWidth : w - margin - labelWidth - gap, x0 = x1 - barWidth;
    const int y0 = margin + (title.empty() ? 0 : textHeight + gap) + textHeight / 2, y1 = y0 + barHeight;
    const int titleX = legend.left ? margin : std::max(0, w - margin - titleWidth);
    if (legend.left)
      canvas.veil(0, 0, std::max(x1 + gap + labelWidth, titleX + titleWidth) + gap, y1 + textHeight / 2 + gap + 1);
    else
      canvas.veil(std::min(x0, titleX) - gap, 0, w, y1 + textHeight / 2 + gap + 1);
    if (!title.empty()) canvas.text(titleX, margin, title, scale);
    for (int y = y0; y < y1; ++y) canvas.fill(x0, y, x1, y + 1, legend.map(1.0 - (y - y0 + 0.5) / barHeight));
    canvas.outline(x0, y0, x1, y1);
    canvas.text(x1 + gap, y0 - textHeight / 2, hiText, scale);
    canvas.text(x1 + gap, y1 - textHeight / 2, loText, scale);
    return;
  }

  const int swatch = 8 * scale, row = 12 * scale;
  int nameWidth = 0;
  for (const auto& name : legend.categories) nameWidth = std::max(nameWidth, Canvas::textWidth(name, scale));
  const int x0 = std::max(0, w - margin - nameWidth - gap - swatch);
  const int top = margin + (title.empty() ? 0 : textHeight + gap);
  const int rows = std::min(static_cast<int>(legend.categories.size()), std::max(0, (h - top) / row + 1));
  const int titleX = std::max(0, w - margin - titleWidth);
  canvas.veil(std::min(x0, titleX) - gap, 0, w, top + rows * row + gap);
  if (!title.empty()) canvas.text(titleX, margin, title, scale);
  for (int k = 0; k < rows; ++k) {
    const int y = top + k * row;
    canvas.fill(x0, y, x0 + swatch, y + swatch, tab10(k));
    canvas.outline(x0, y, x0 + swatch, y + swatch);
    canvas.text(x0 + swatch + gap, y, legend.categories[k], scale);
  }
}

}  // namespace silodem::render::detail
