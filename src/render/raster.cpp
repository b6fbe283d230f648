// Rasterisers. Pixel (i, j) samples at (i + 0.5, j + 0.5). Spheres: a ray per pixel of the sphere's exact
// screen rectangle, the nearer root. Segments and polygons: convex screen regions (intersections of half
// planes) filled by row spans, so a long thin line costs its length, not its bounding box.
#include <cmath>
#include <limits>
#include <numbers>

#include "detail.hpp"

namespace silodem::render::detail {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();
constexpr double edgeTolerance = 1e-7;  // px: centres exactly on an edge are inside despite rounding

// The least i in [0, n] with i + 0.5 >= edge (n: none).
int firstIndex(double edge, int n) {
  const double v = edge - 0.5;
  if (!(v > 0.0)) return 0;
  if (v > n) return n;
  return static_cast<int>(std::ceil(v));
}
// The largest i in [-1, n - 1] with i + 0.5 <= edge (-1: none).
int lastIndex(double edge, int n) {
  const double v = edge - 0.5;
  if (!(v < n - 1)) return n - 1;
  if (v < -1.0) return -1;
  return static_cast<int>(std::floor(v));
}

// a x + b y + c >= 0 with (a, b) a unit vector.
struct HalfPlane {
  double a, b, c;
};

// Calls fragment(i, j, x, y) for every pixel whose centre (x, y) lies in all half planes and in the
// rectangle [xLo, xHi] × [yLo, yHi] (which should bound the region).
template <class Fragment>
void fillConvex(const HalfPlane* planes, int count, double xLo, double xHi, double yLo, double yHi, int width,
                int height, Fragment&& fragment) {
  xLo -= edgeTolerance, xHi += edgeTolerance, yLo -= edgeTolerance, yHi += edgeTolerance;
  if (!(xLo <= xHi && yLo <= yHi)) return;
  const int j0 = firstIndex(yLo, height), j1 = lastIndex(yHi, height);
  for (int j = j0; j <= j1; ++j) {
    const double y = j + 0.5;
    double lo = xLo, hi = xHi;
    bool empty = false;
    for (int k = 0; k < count; ++k) {
      const double rest = planes[k].b * y + planes[k].c;
      const double a = planes[k].a;
      if (a > 0.0)
        lo = std::max(lo, -rest / a);
      else if (a < 0.0)
        hi = std::min(hi, -rest / a);
      else if (rest < 0.0) {
        empty = true;
        break;
      }
    }
    if (empty || !(lo <= hi)) continue;
    const int i0 = firstIndex(lo, width), i1 = lastIndex(hi, width);
    for (int i = i0; i <= i1; ++i) fragment(i, j, i + 0.5, y);
  }
}

// a x + b y + c + offset >= 0, normalised and widened by the tolerance.
HalfPlane halfPlane(double a, double b, double c, double offset) {
  const double length = std::hypot(a, b);
  return {a / length, b / length, c / length + offset + edgeTolerance};
}

// The range of q/z over the part z > 0 of the disc of radius r centred at (q, z); false when that part is
// empty. The disc is the sphere's shadow on the (q, z) plane, q/z the projection along one screen axis.
bool ratioRange(double q, double z, double r, double& lo, double& hi) {
  if (z > r) {  // the tangents from the eye
    const double a = z * z - r * r;
    const double root = r * std::sqrt(q * q + a);
    lo = (q * z - root) / a;
    hi = (q * z + root) / a;
    return true;
  }
  const double d2 = q * q + z * z;
  if (d2 <= r * r) {  // the disc holds the eye's line: unbounded both ways
    lo = -infinity;
    hi = infinity;
    return true;
  }
  // Straddling the camera plane: the tangents' angles from the z axis, cut to the visible half.
  constexpr double quarter = 0.5 * std::numbers::pi;
  const double centre = std::atan2(q, z), half = std::asin(r / std::sqrt(d2));
  const double a0 = std::max(centre - half, -quarter), a1 = std::min(centre + half, quarter);
  if (!(a0 < a1)) return false;
  lo = a0 <= -quarter ? -infinity : std::tan(a0);
  hi = a1 >= quarter ? infinity : std::tan(a1);
  return true;
}

}  // namespace

void drawSphere(const Camera& cam, const Vec3& centre, double radius, Rgb base, DepthBuffer& buffer) {
  if (!(radius > 0.0)) return;
  const Vec3 v = cam.toView(centre);
  const double r2 = radius * radius, invR = 1.0 / radius;
  const Vec3& light = cam.lightView;
  const int width = cam.width, height = cam.height;

  if (cam.projection == Projection::Parallel) {
    if (!(v.z() > 0.0)) return;  // every nearer root lies at z <= v.z
    const double s = cam.pixel, inv = 1.0 / s;
    const double pxc = cam.cx + v.x() * inv, pyc = cam.cy - v.y() * inv, rp = radius * inv;
    const int j0 = firstIndex(pyc - rp, height), j1 = lastIndex(pyc + rp, height);
    const int i0 = firstIndex(pxc - rp, width), i1 = lastIndex(pxc + rp, width);
    if (i0 > i1) return;
    for (int j = j0; j <= j1; ++j) {
      const double dy = (cam.cy - (j + 0.5)) * s - v.y();
      const double rest = r2 - dy * dy;
      if (rest < 0.0) continue;
      const double halfPx = std::sqrt(rest) * inv;
      const int a0 = std::max(i0, firstIndex(pxc - halfPx, width)), a1 = std::min(i1, lastIndex(pxc + halfPx, width));
      const double lightY = dy * light.y();
      for (int i = a0; i <= a1; ++i) {
        const double dx = (i + 0.5 - cam.cx) * s - v.x();
        const double d = rest - dx * dx;
        if (d < 0.0) continue;
        const double root = std::sqrt(d);
        const double t = v.z() - root;
        if (!(t > 0.0)) continue;
        const double nl = (dx * light.x() + lightY - root * light.z()) * invR;
        buffer.put(i, j, t, shade(base, 0.25 + 0.75 * std::max(0.0, nl)));
      }
    }
    return;
  }

  if (!(v.z() + radius > 0.0)) return;  // wholly behind the camera
  const double c2 = v.squaredNorm() - r2;
  if (!(c2 > 0.0)) return;  // the camera inside: refused before drawing
  // The exact screen rectangle: per axis the tangents from the eye (unbounded where the sphere straddles
  // the camera plane).
  const double f = cam.focal;
  double lo, hi;
  if (!ratioRange(v.x(), v.z(), radius, lo, hi)) return;
  const int i0 = firstIndex(cam.cx + f * lo, width), i1 = lastIndex(cam.cx + f * hi, width);
  if (!ratioRange(v.y(), v.z(), radius, lo, hi)) return;
  const int j0 = firstIndex(cam.cy - f * hi, height), j1 = lastIndex(cam.cy - f * lo, height);
  if (i0 > i1) return;
  const double invF = 1.0 / f;
  for (int j = j0; j <= j1; ++j) {
    const double b = (cam.cy - (j + 0.5)) * invF;
    const double bb1 = b * b + 1.0, dcb = b * v.y() + v.z();
    for (int i = i0; i <= i1; ++i) {
      const double a = (i + 0.5 - cam.cx) * invF;
      const double dd = a * a + bb1, dc = a * v.x() + dcb;
      const double disc = dc * dc - dd * c2;
      if (disc < 0.0) continue;
      const double t = (dc - std::sqrt(disc)) / dd;  // the ray (a, b, 1): t is the view z
      if (!(t > 0.0)) continue;
      const double nl = ((a * t - v.x()) * light.x() + (b * t - v.y()) * light.y() + (t - v.z()) * light.z()) * invR;
      buffer.put(i, j, t, shade(base, 0.25 + 0.75 * std::max(0.0, nl)));
    }
  }
}

void drawSegment(const Camera& cam, const Vec3& from, const Vec3& to, const SegmentStyle& style, DepthBuffer& buffer) {
  Vec3 a = cam.toView(from), b = cam.toView(to);
  double ra = style.fromRadius, rb = style.toRadius;
  if (style.skipBehind) {
    if (!(a.z() > 0.0) || !(b.z() > 0.0)) return;
  } else {  // cut at the near plane
    const double n = cam.nearZ;
    if (!(a.z() >= n) && !(b.z() >= n)) return;
    if (!(a.z() >= n)) {
      const double t = (n - a.z()) / (b.z() - a.z());
      a += t * (b - a);
      a.z() = n;
      ra += t * (rb - ra);
    } else if (!(b.z() >= n)) {
      const double t = (n - b.z()) / (a.z() - b.z());
      b += t * (a - b);
      b.z() = n;
      rb += t * (ra - rb);
    }
  }
  double ax, ay, bx, by;
  cam.project(a, ax, ay);
  cam.project(b, bx, by);
  const double dx = bx - ax, dy = by - ay, length = std::hypot(dx, dy);
  if (!(length > 1e-9) || !std::isfinite(length)) return;  // seen end-on
  const double ex = dx / length, ey = dy / length;         // along
  const double nx = -ey, ny = ex;                          // across
  const double half = 0.5 * style.width;
  const HalfPlane planes[4] = {
      halfPlane(ex, ey, -(ex * ax + ey * ay), 0.0),   // s >= 0
      halfPlane(-ex, -ey, ex * bx + ey * by, 0.0),    // s <= 1
      halfPlane(nx, ny, -(nx * ax + ny * ay), half),  // across >= -half
      halfPlane(-nx, -ny, nx * ax + ny * ay, half),   // across <= half
  };
  const double hx = std::abs(nx) * half, hy = std::abs(ny) * half;
  const double xLo = std::min(ax, bx) - hx, xHi = std::max(ax, bx) + hx;
  const double yLo = std::min(ay, by) - hy, yHi = std::max(ay, by) + hy;

  const bool perspective = cam.projection == Projection::Perspective;
  const double za = a.z(), zb = b.z(), invZa = 1.0 / za, invZb = 1.0 / zb;
  const Vec3 wa = style.clip ? cam.toWorld(a) : Vec3::Zero(),
             wab = style.clip ? Vec3(cam.toWorld(b) - wa) : Vec3::Zero();
  const double invLength = 1.0 / length;
  fillConvex(planes, 4, xLo, xHi, yLo, yHi, cam.width, cam.height, [&](int i, int j, double x, double y) {
    const double s = std::clamp((ex * (x - ax) + ey * (y - ay)) * invLength, 0.0, 1.0);
    if (style.dashed && std::fmod(s * length, 14.0) >= 8.0) return;
    double z, t;
    if (perspective) {  // 1/z is linear on the screen
      z = 1.0 / ((1.0 - s) * invZa + s * invZb);
      t = s * invZb * z;
    } else {
      z = za + s * (zb - za);
      t = s;
    }
    if (style.clip && !inside(*style.clip, wa + t * wab)) return;
    const double depth = (z - 1.001 * (ra + t * (rb - ra))) * style.depthScale;
    buffer.put(i, j, std::max(depth, 1e-12), style.rgb);
  });
}

void drawPolygon(const Camera& cam, const Vec3* vertices, int count, std::uint32_t rgb, const Box* clip,
                 DepthBuffer& buffer) {
  if (count < 3 || count > 4) return;
  Vec3 view[4];
  for (int k = 0; k < count; ++k) view[k] = cam.toView(vertices[k]);
  // The plane (Newell's normal) in view coordinates.
  Vec3 normal = Vec3::Zero();
  for (int k = 0; k < count; ++k) normal += view[k].cross(view[(k + 1) % count]);
  if (!(normal.norm() > 0.0)) return;
  normal.normalize();
  const double offset = normal.dot(view[0]);

  // Cut at the near plane (Sutherland–Hodgman against z >= nearZ).
  Vec3 kept[8];
  int n = 0;
  const double near = cam.nearZ;
  for (int k = 0; k < count; ++k) {
    const Vec3& p = view[k];
    const Vec3& q = view[(k + 1) % count];
    const bool pIn = p.z() >= near, qIn = q.z() >= near;
    if (pIn) kept[n++] = p;
    if (pIn != qIn) {
      Vec3 m = p + (near - p.z()) / (q.z() - p.z()) * (q - p);
      m.z() = near;
      kept[n++] = m;
    }
  }
  if (n < 3) return;
  double px[8], py[8];
  for (int k = 0; k < n; ++k) cam.project(kept[k], px[k], py[k]);

  const bool perspective = cam.projection == Projection::Perspective;
  const double nx = normal.x(), ny = normal.y(), nz = normal.z();
  auto fragment = [&](int i, int j, double x, double y) {
    Vec3 point;
    if (perspective) {
      const double a = (x - cam.cx) / cam.focal, b = (cam.cy - y) / cam.focal;
      const double t = offset / (nx * a + ny * b + nz);
      point = Vec3(a * t, b * t, t);
    } else {
      const double vx = (x - cam.cx) * cam.pixel, vy = (cam.cy - y) * cam.pixel;
      point = Vec3(vx, vy, (offset - nx * vx - ny * vy) / nz);
    }
    if (!(point.z() > 0.0 && point.z() < 1e300)) return;
    if (clip && !inside(*clip, cam.toWorld(point))) return;
    buffer.put(i, j, point.z(), rgb);
  };
  // A fan of triangles from the first vertex.
  for (int k = 1; k + 1 < n; ++k) {
    const int corner[3] = {0, k, k + 1};
    const double area2 = (px[k] - px[0]) * (py[k + 1] - py[0]) - (px[k + 1] - px[0]) * (py[k] - py[0]);
    if (!(std::abs(area2) > 1e-12)) continue;
    const double sign = area2 > 0.0 ? 1.0 : -1.0;
    HalfPlane planes[3];
    double xLo = infinity, xHi = -infinity, yLo = infinity, yHi = -infinity;
    for (int e = 0; e < 3; ++e) {
      const int p = corner[e], q = corner[(e + 1) % 3];
      // (q - p) × (x - p) has the sign of the area inside.
      const double a = -(py[q] - py[p]), b = px[q] - px[p];
      const double c = -(b * py[p] + a * px[p]);
      planes[e] = halfPlane(sign * a, sign * b, sign * c, 0.0);
      xLo = std::min(xLo, px[p]), xHi = std::max(xHi, px[p]), yLo = std::min(yLo, py[p]), yHi = std::max(yHi, py[p]);
    }
    fillConvex(planes, 3, xLo, xHi, yLo, yHi, cam.width, cam.height, fragment);
  }
}

void drawBoxEdges(const Camera& cam, const Box& box, const SegmentStyle& style, DepthBuffer& buffer) {
  auto corner = [&](int k) {
    return Vec3(k & 1 ? box.max.x() : box.min.x(), k & 2 ? box.max.y() : box.min.y(),
                k & 4 ? box.max.z() : box.min.z());
  };
  for (int k = 0; k < 8; ++k)
    for (int bit = 1; bit < 8; bit <<= 1)
      if (!(k & bit)) drawSegment(cam, corner(k), corner(k | bit), style, buffer);
}

}  // namespace silodem::render::detail
