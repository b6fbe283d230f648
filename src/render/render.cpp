// render(): the collective part. One maximum over ranks gathers everything the view needs (the bounds of
// what is shown, the colour field's range, the largest force); the camera follows; each rank rasterises
// its share into a buffer of fragment keys; the element-wise minimum on root is the picture.
#include <chrono>
#include <cstdio>
#include <optional>

#include "detail.hpp"
#include "silodem/core/error.hpp"

namespace silodem::render {
namespace {

using namespace detail;

std::string format(const Vec3& p) {
  char text[96];
  std::snprintf(text, sizeof text, "(%g, %g, %g)", p.x(), p.y(), p.z());
  return text;
}

// Inconsistent frame data of this rank (sizes that do not match); the caller reports it collectively.
std::optional<std::string> checkData(const ViewOptions& o, const FrameData& d) {
  const auto n = std::to_string(d.position.size());
  if (d.radius.size() != d.position.size())
    return "the frame has " + n + " particle positions but " + std::to_string(d.radius.size()) + " radii";
  if (o.particles && o.color != ColorField::Grey && d.field.size() != d.position.size())
    return "the frame has " + n + " particles but " + std::to_string(d.field.size()) +
           " values of the colour field to draw them with";
  for (const auto& w : d.walls)
    if (w.vertexCount != 3 && w.vertexCount != 4)
      return "a wall shape has " + std::to_string(w.vertexCount) + " vertices; only 3 or 4 can be drawn";
  return std::nullopt;
}

Vec3 wallNormal(const FrameData::WallShape& w) {  // Newell: the right-hand rule of the vertex order
  Vec3 n = Vec3::Zero();
  for (int k = 0; k < w.vertexCount; ++k) n += w.vertices[k].cross(w.vertices[(k + 1) % w.vertexCount]);
  return n.norm() > 0.0 ? Vec3(n.normalized()) : Vec3::Zero();
}

}  // namespace

Image render(const ViewOptions& o, const FrameData& mine, const parallel::Context& context, RenderTimes* times) {
  using Clock = std::chrono::steady_clock;
  validate(o);
  const Box* clip = o.clip ? &*o.clip : nullptr;
  auto shown = [clip](const Vec3& p) { return !clip || inside(*clip, p); };
  const bool coloured = o.particles && o.color != ColorField::Grey;
  bool wallLegend = false;  // root: walls coloured by pressure, and the range of the colours
  double wallLegendLo = 0.0, wallLegendHi = 1.0;

  // Everything reduced over ranks, as maxima: -min and max of the bounds, -min and max of the field, the
  // largest force, whether some rank's data is bad, whether some particle is shown.
  enum Slot { boundsLo = 0, boundsHi = 3, fieldLo = 6, fieldHi = 7, force = 8, bad = 9, anyShown = 10, slots = 11 };
  std::array<double, slots> reduced;
  reduced.fill(-INFINITY);
  const std::optional<std::string> badData = checkData(o, mine);
  if (badData) {
    reduced[bad] = 1.0;
  } else {
    auto extend = [&](const Vec3& lo, const Vec3& hi) {
      for (int c = 0; c < 3; ++c) {
        reduced[boundsLo + c] = std::max(reduced[boundsLo + c], -lo[c]);
        reduced[boundsHi + c] = std::max(reduced[boundsHi + c], hi[c]);
      }
    };
    for (std::size_t i = 0; i < mine.position.size(); ++i) {
      const Vec3& p = mine.position[i];
      if (!shown(p)) continue;
      const Vec3 r = Vec3::Constant(mine.radius[i]);
      extend(p - r, p + r);
      if (!o.particles) continue;
      reduced[anyShown] = 1.0;
      if (coloured) {
        reduced[fieldLo] = std::max(reduced[fieldLo], -mine.field[i]);
        reduced[fieldHi] = std::max(reduced[fieldHi], mine.field[i]);
      }
    }
    if (o.walls != WallStyle::None)
      for (const auto& w : mine.walls)
        for (int k = 0; k < w.vertexCount; ++k) extend(w.vertices[k], w.vertices[k]);
    if (o.forces && !o.forceMax) {
      for (const auto& l : mine.pairLines)
        if (shown(l.from) && shown(l.to)) reduced[force] = std::max(reduced[force], l.force);
      for (const auto& l : mine.wallLines)
        if (shown(l.from)) reduced[force] = std::max(reduced[force], l.force);
    }
  }
  context.maxInPlace(reduced);
  if (reduced[bad] > 0.0) {
    const auto message = context.firstMessage(badData);
    throw InputError({}, message.value_or("the frame data are inconsistent"));
  }

  Box bounds{Vec3(-reduced[boundsLo], -reduced[boundsLo + 1], -reduced[boundsLo + 2]),
             Vec3(reduced[boundsHi], reduced[boundsHi + 1], reduced[boundsHi + 2])};
  if (clip) bounds = {bounds.min.cwiseMax(clip->min), bounds.max.cwiseMin(clip->max)};
  if (!(bounds.min.array() <= bounds.max.array()).all()) {
    if (clip)
      throw InputError({}, "nothing to draw: no particle or wall lies inside the clip box " + format(clip->min) +
                               " – " + format(clip->max));
    throw InputError({}, "nothing to draw: the frame has no particles or walls");
  }
  const Camera camera = makeCamera(o, bounds);

  std::optional<std::string> cameraInside;
  if (o.particles)
    for (std::size_t i = 0; i < mine.position.size(); ++i) {
      const Vec3& p = mine.position[i];
      if (shown(p) && (camera.position - p).norm() < mine.radius[i]) {
        char radius[32];
        std::snprintf(radius, sizeof radius, "%g", mine.radius[i]);
        cameraInside = "the camera at " + format(camera.position) + " is inside the particle at " + format(p) +
                       " of radius " + radius + "; move the camera (position) or use zoom";
        break;
      }
    }
  if (const auto message = context.firstMessage(cameraInside)) throw InputError({}, *message);

  // The colour field's range.
  double lo = 0.0, hi = 1.0;
  const bool anyParticle = reduced[anyShown] > 0.0;
  if (coloured && anyParticle) {
    if (o.range) {
      lo = (*o.range)[0], hi = (*o.range)[1];
    } else {
      lo = -reduced[fieldLo], hi = reduced[fieldHi];
    }
    if (!(lo < hi)) {  // one value: widen around it
      const double widen = lo != 0.0 && std::isfinite(lo) ? std::abs(lo) * 1e-3 : 0.5;
      lo -= widen, hi += widen;
    }
  }
  const bool categorical = o.color == ColorField::Material || o.color == ColorField::Rank;
  const double invSpan = 1.0 / (hi - lo);

  const auto start = Clock::now();
  DepthBuffer buffer(o.width, o.height);
  if (o.particles) {
    for (std::size_t i = 0; i < mine.position.size(); ++i) {
      const Vec3& p = mine.position[i];
      if (!shown(p)) continue;
      Rgb base{200, 200, 200};
      if (coloured) {
        const double v = mine.field[i];
        if (categorical)
          base = tab10(std::isfinite(v) ? std::lround(v) : 0);
        else
          base = viridis((v - lo) * invSpan);
      }
      drawSphere(camera, p, mine.radius[i], base, buffer);
    }
  }
  if (o.forces) {
    const double forceMax = o.forceMax ? *o.forceMax : reduced[force];
    if (forceMax > 0.0) {
      auto line = [&](const FrameData::Line& l, std::uint32_t rgb) {
        if (!(l.force > 0.0)) return;
        SegmentStyle style;
        style.width = std::max(1.0, o.forceWidth * l.force / forceMax);
        style.rgb = rgb;
        style.fromRadius = l.fromRadius;
        style.toRadius = l.toRadius;
        style.skipBehind = true;
        drawSegment(camera, l.from, l.to, style, buffer);
      };
      for (const auto& l : mine.pairLines)
        if (shown(l.from) && shown(l.to)) line(l, packRgb(40, 90, 230));
      for (const auto& l : mine.wallLines)
        if (shown(l.from)) line(l, packRgb(220, 40, 40));
    }
  }
  if (!mine.cells.empty()) {
    SegmentStyle style;
    style.width = 1.0;
    style.rgb = packRgb(150, 150, 150);
    style.clip = clip;
    for (const auto& cell : mine.cells) drawBoxEdges(camera, cell, style, buffer);
  }
  if (context.isRoot()) {
    if (o.walls != WallStyle::None) {
      const bool faces = o.walls == WallStyle::Solid || o.walls == WallStyle::Combined;
      const bool edges = o.walls == WallStyle::Wireframe || o.walls == WallStyle::Combined;
      SegmentStyle edge;
      edge.width = 1.5;
      edge.rgb = packRgb(40, 40, 40);
      edge.depthScale = 1.0 - 1e-5;
      edge.clip = clip;
      SegmentStyle dashed = edge;
      dashed.dashed = true;
      // Walls by pressure: the map cells' colours between the range's ends.
      double wallLo = INFINITY, wallHi = -INFINITY;
      if (o.wallColor == WallColor::Pressure) {
        for (const auto& w : mine.walls)
          if (w.active && std::isfinite(w.value)) wallLo = std::min(wallLo, w.value), wallHi = std::max(wallHi, w.value);
        if (o.wallRange) wallLo = (*o.wallRange)[0], wallHi = (*o.wallRange)[1];
        if (!(wallHi > wallLo)) wallHi = wallLo + 1.0;
      }
      wallLegend = o.wallColor == WallColor::Pressure && std::isfinite(wallLo);
      wallLegendLo = wallLo, wallLegendHi = wallHi;
      for (const auto& w : mine.walls) {
        const SegmentStyle* outline = nullptr;
        if (w.active) {
          if (faces && w.face) {
            const Vec3 n = wallNormal(w);
            if (n != Vec3::Zero()) {
              // The side the camera sees: along the view direction (parallel) or from the camera (perspective).
              const double facing = o.projection == Projection::Parallel ? -n.dot(camera.forward)
                                                                         : n.dot(camera.position - w.vertices[0]);
              const double light = 0.55 + 0.45 * std::abs(n.dot(camera.lightWorld));
              const Rgb base = o.wallColor == WallColor::Pressure && std::isfinite(w.value)
                                   ? heat((w.value - wallLo) / (wallHi - wallLo))
                               : facing > 0.0 ? Rgb{190, 195, 205}
                                              : Rgb{215, 160, 120};
              drawPolygon(camera, w.vertices.data(), w.vertexCount, shade(base, light), clip, buffer);
            }
          }
          if (edges && w.edges) outline = &edge;
        } else if (o.inactiveWalls == InactiveWalls::Dashed && w.edges) {
          outline = &dashed;
        }
        if (outline)
          for (int k = 0; k < w.vertexCount; ++k)
            drawSegment(camera, w.vertices[k], w.vertices[(k + 1) % w.vertexCount], *outline, buffer);
      }
    }
    SegmentStyle domain;
    domain.width = 2.0;
    domain.clip = clip;
    for (const auto& d : mine.domains) {
      domain.rgb = packRgb(tab10(d.rank));
      drawBoxEdges(camera, d.box, domain, buffer);
    }
  }
  const auto drawn = Clock::now();

  context.minToRoot(buffer.keys);
  Image image;
  if (context.isRoot()) {
    image.width = o.width;
    image.height = o.height;
    image.rgb.resize(buffer.keys.size() * 3);
    for (std::size_t k = 0; k < buffer.keys.size(); ++k) {
      const std::uint64_t key = buffer.keys[k];
      std::uint8_t* p = &image.rgb[k * 3];
      if (key == emptyKey) {
        p[0] = p[1] = p[2] = 255;
      } else {
        p[0] = static_cast<std::uint8_t>(key >> 16), p[1] = static_cast<std::uint8_t>(key >> 8);
        p[2] = static_cast<std::uint8_t>(key);
      }
    }
  }
  const auto composited = Clock::now();

  if (context.isRoot() && o.legend && coloured && anyParticle) {
    LegendContent legend;
    legend.continuous = !categorical;
    legend.lo = lo;
    legend.hi = hi;
    legend.label = mine.fieldLabel;
    if (categorical) {
      legend.categories = mine.categories;
      if (legend.categories.empty()) {  // no names: the indices up to the largest shown
        const long last = std::clamp(std::lround(std::isfinite(reduced[fieldHi]) ? reduced[fieldHi] : 0.0), 0L, 63L);
        for (long k = 0; k <= last; ++k) legend.categories.push_back(std::to_string(k));
      }
    }
    drawLegend(legend, image);
  }
  if (context.isRoot() && o.legend && wallLegend) {
    LegendContent legend;
    legend.lo = wallLegendLo;
    legend.hi = wallLegendHi;
    legend.label = "wall pressure [Pa]";
    legend.left = true;
    legend.map = heat;
    drawLegend(legend, image);
  }
  const auto finished = Clock::now();

  if (times) {
    auto seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
    times->draw = seconds(drawn - start);
    times->composite = seconds(composited - drawn);
    times->finish = seconds(finished - composited);
  }
  return image;
}

}  // namespace silodem::render
