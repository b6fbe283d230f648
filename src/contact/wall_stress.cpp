#include "silodem/contact/wall_stress.hpp"

#include <cmath>

namespace silodem::contact {

namespace {

struct Point2 {
  double a, b;
};

// The polygon's part on the side a * sign >= limit (Sutherland-Hodgman, one edge of the clip box).
std::vector<Point2> clip(const std::vector<Point2>& polygon, bool first, double sign, double limit) {
  std::vector<Point2> out;
  const auto value = [&](const Point2& p) { return sign * (first ? p.a : p.b) - limit; };
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Point2& p = polygon[k];
    const Point2& q = polygon[(k + 1) % polygon.size()];
    const double vp = value(p), vq = value(q);
    if (vp >= 0) out.push_back(p);
    if ((vp >= 0) != (vq >= 0)) {
      const double t = vp / (vp - vq);
      out.push_back({p.a + t * (q.a - p.a), p.b + t * (q.b - p.b)});
    }
  }
  return out;
}

double area(const std::vector<Point2>& polygon) {
  double twice = 0;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Point2& p = polygon[k];
    const Point2& q = polygon[(k + 1) % polygon.size()];
    twice += p.a * q.b - q.a * p.b;
  }
  return 0.5 * std::abs(twice);
}

}  // namespace

MapFrame MapFrame::of(const geometry::Wall& wall, int rows, int columns) {
  const Vec3& n = wall.normal();
  Vec3 across = Vec3::UnitZ().cross(n);
  // A horizontal wall (normal within 1e-9 of vertical) has no slope: its map runs along x and y.
  across = across.norm() > 1e-9 ? Vec3(across.normalized()) : Vec3(Vec3::UnitX());
  const Vec3 up = n.cross(across).normalized();
  const auto& v = wall.vertices();
  const Vec3 e1 = v[1] - v[0], e2 = v.back() - v[0];
  // axis = c0 e1 + c1 e2 with [e1.axis, e2.axis] = Gram [c0, c1].
  const double g11 = e1.dot(e1), g12 = e1.dot(e2), g22 = e2.dot(e2), det = g11 * g22 - g12 * g12;
  const auto coefficients = [&](const Vec3& axis) {
    const double r1 = e1.dot(axis), r2 = e2.dot(axis);
    return std::array<double, 2>{(g22 * r1 - g12 * r2) / det, (g11 * r2 - g12 * r1) / det};
  };
  MapFrame f;
  f.across = coefficients(across);
  f.up = coefficients(up);
  double acrossMax = -INFINITY, upMax = -INFINITY;
  f.acrossMin = f.upMin = INFINITY;
  for (const Vec3& vertex : v) {
    const Vec3 d = vertex - v[0];
    f.acrossMin = std::min(f.acrossMin, d.dot(across));
    acrossMax = std::max(acrossMax, d.dot(across));
    f.upMin = std::min(f.upMin, d.dot(up));
    upMax = std::max(upMax, d.dot(up));
  }
  f.acrossPerCell = columns / (acrossMax - f.acrossMin);
  f.upPerCell = rows / (upMax - f.upMin);
  return f;
}

namespace {

// The wall's polygon in map coordinates (from vertex 0, along the current axes), cut to one cell.
std::vector<Point2> partInCell(const MapFrame& f, const geometry::Wall& wall, int row, int column) {
  Vec3 acrossAxis, upAxis;
  f.axes(wall, acrossAxis, upAxis);
  const auto& v = wall.vertices();
  std::vector<Point2> polygon;
  for (const Vec3& vertex : v) polygon.push_back({(vertex - v[0]).dot(acrossAxis), (vertex - v[0]).dot(upAxis)});
  const double a0 = f.acrossMin + column / f.acrossPerCell, a1 = f.acrossMin + (column + 1) / f.acrossPerCell;
  const double b0 = f.upMin + row / f.upPerCell, b1 = f.upMin + (row + 1) / f.upPerCell;
  auto part = clip(polygon, true, 1.0, a0);
  part = clip(part, true, -1.0, -a1);
  part = clip(part, false, 1.0, b0);
  return clip(part, false, -1.0, -b1);
}

}  // namespace

std::vector<double> MapFrame::cellAreas(const geometry::Wall& wall, int rows, int columns) const {
  std::vector<double> areas;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c) {
      const auto part = partInCell(*this, wall, r, c);
      areas.push_back(part.size() >= 3 ? area(part) : 0.0);
    }
  return areas;
}

std::vector<Vec3> MapFrame::cellPolygon(const geometry::Wall& wall, int row, int column) const {
  const auto part = partInCell(*this, wall, row, column);
  if (part.size() < 3 || !(area(part) > 0.0)) return {};
  Vec3 acrossAxis, upAxis;
  axes(wall, acrossAxis, upAxis);
  std::vector<Vec3> out;
  for (const Point2& p : part) out.push_back(wall.vertices()[0] + p.a * acrossAxis + p.b * upAxis);
  return out;
}

}  // namespace silodem::contact
