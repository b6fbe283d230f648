#pragma once
// The renderer's insides: the camera, the depth buffer of 64-bit fragment keys, the colour maps and the
// rasterisers (spheres by ray casting, segments and polygons by row spans of convex screen regions).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "silodem/render/render.hpp"

namespace silodem::render::detail {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};
inline std::uint32_t packRgb(Rgb c) { return std::uint32_t{c.r} << 16 | std::uint32_t{c.g} << 8 | c.b; }
inline std::uint32_t packRgb(int r, int g, int b) {
  return static_cast<std::uint32_t>(r) << 16 | static_cast<std::uint32_t>(g) << 8 | static_cast<std::uint32_t>(b);
}
// round(base * factor) per channel, factor in [0, 1].
inline std::uint32_t shade(Rgb base, double factor) {
  return packRgb(static_cast<int>(base.r * factor + 0.5), static_cast<int>(base.g * factor + 0.5),
                 static_cast<int>(base.b * factor + 0.5));
}

// Colour maps: viridis by piecewise-linear interpolation of 17 samples, matplotlib's tab10 by index mod 10.
Rgb viridis(double t);  // t clamped to [0, 1]
Rgb heat(double t);     // light yellow to dark red (ColorBrewer's YlOrRd), t clamped to [0, 1]
Rgb tab10(long index);

inline constexpr std::uint64_t emptyKey = ~std::uint64_t{0};

// Per pixel the least key: depth (float bits; positive floats order as their bits) above colour.
struct DepthBuffer {
  int width = 0, height = 0;
  std::vector<std::uint64_t> keys;
  DepthBuffer(int w, int h) : width(w), height(h), keys(static_cast<std::size_t>(w) * h, emptyKey) {}
  void put(int i, int j, double depth, std::uint32_t rgb) {
    const float z = static_cast<float>(depth);
    std::uint32_t bits;
    std::memcpy(&bits, &z, sizeof bits);
    const std::uint64_t key = std::uint64_t{bits} << 32 | rgb;
    std::uint64_t& slot = keys[static_cast<std::size_t>(j) * width + i];
    if (key < slot) slot = key;
  }
};

inline bool inside(const Box& box, const Vec3& p) {
  return p.x() >= box.min.x() && p.x() <= box.max.x() && p.y() >= box.min.y() && p.y() <= box.max.y() &&
         p.z() >= box.min.z() && p.z() <= box.max.z();
}

struct Camera {
  Projection projection = Projection::Perspective;
  Vec3 position = Vec3::Zero(), forward = Vec3::UnitY(), right = Vec3::UnitX(), up = Vec3::UnitZ();
  int width = 1, height = 1;
  double cx = 0.5, cy = 0.5;        // the image centre, px
  double pixel = 1.0;               // parallel: m per px
  double focal = 1.0;               // perspective: px
  double nearZ = 1e-9;              // segments and polygons are cut at view z = nearZ
  Vec3 lightWorld = Vec3::UnitZ();  // towards the light
  Vec3 lightView = Vec3::UnitZ();   // the same in view coordinates (right, up, forward)

  Vec3 toView(const Vec3& p) const {
    const Vec3 d = p - position;
    return {d.dot(right), d.dot(up), d.dot(forward)};
  }
  Vec3 toWorld(const Vec3& v) const { return position + v.x() * right + v.y() * up + v.z() * forward; }
  // Continuous pixel coordinates (column, row from the top) of a view point; perspective needs z > 0.
  void project(const Vec3& v, double& px, double& py) const {
    if (projection == Projection::Parallel) {
      px = cx + v.x() / pixel;
      py = cy - v.y() / pixel;
    } else {
      px = cx + focal * v.x() / v.z();
      py = cy - focal * v.y() / v.z();
    }
  }
};

// Checks the options that do not depend on the data (the same on every rank). Throws InputError.
void validate(const ViewOptions& options);
// The camera fitted to the bounds of what is shown (non-empty). Throws InputError for a bad up vector or
// a position on the target.
Camera makeCamera(const ViewOptions& options, const Box& bounds);

// Ray-cast sphere, shaded by the headlight.
void drawSphere(const Camera& camera, const Vec3& centre, double radius, Rgb base, DepthBuffer& buffer);

struct SegmentStyle {
  double width = 1.0;  // px
  std::uint32_t rgb = 0;
  double fromRadius = 0.0, toRadius = 0.0;  // the depth is pulled forward by 1.001 × the radius
  double depthScale = 1.0;                  // < 1 to win over a face the segment lies on
  bool dashed = false;                      // 8 px on, 6 px off from the segment's (visible) start
  bool skipBehind = false;                  // true: a segment with an end at z <= 0 is not drawn; false: cut at nearZ
  const Box* clip = nullptr;                // per fragment: the segment's point inside
};
void drawSegment(const Camera& camera, const Vec3& from, const Vec3& to, const SegmentStyle& style,
                 DepthBuffer& buffer);

// A planar polygon (up to 4 vertices) filled with one colour, depth from the ray–plane intersection.
void drawPolygon(const Camera& camera, const Vec3* vertices, int count, std::uint32_t rgb, const Box* clip,
                 DepthBuffer& buffer);

// The 12 edges of a box.
void drawBoxEdges(const Camera& camera, const Box& box, const SegmentStyle& style, DepthBuffer& buffer);

// The colour bar or the categories' swatches, over the finished picture (root).
struct LegendContent {
  bool continuous = true;
  double lo = 0.0, hi = 1.0;
  std::string label;
  std::vector<std::string> categories;
  bool left = false;            // at the top left (the walls' legend) instead of the top right
  Rgb (*map)(double) = viridis;  // a continuous legend's colour map
};
void drawLegend(const LegendContent& legend, Image& image);

}  // namespace silodem::render::detail
