#include <Eigen/Geometry>  // cross()
#include <algorithm>
#include <cmath>

#include "generated_walls.hpp"

namespace silodem::scene::detail {

std::string wallGeometryProblem(const std::vector<Vec3>& v) {
  const std::size_t n = v.size();
  double size = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) size = std::max(size, (v[i] - v[j]).norm());
  if (!(size > 0)) return "degenerate wall: all vertices coincide (zero area)";
  const double lengthTol = 1e-9 * size;
  const double areaTol = 1e-12 * size * size;
  for (std::size_t i = 0; i < n; ++i)
    if ((v[(i + 1) % n] - v[i]).norm() <= lengthTol)
      return "degenerate wall: vertices " + std::to_string(i + 1) + " and " + std::to_string((i + 1) % n + 1) +
             " coincide";
  const Vec3 normal = (v[1] - v[0]).cross(v[2] - v[0]);
  if (normal.norm() <= areaTol) {
    if (n == 3) return "degenerate wall: the 3 vertices are collinear (zero area)";
    return "degenerate wall: vertices 1, 2 and 3 are collinear, so they do not define the wall's plane (give a "
           "triangle as 3 vertices)";
  }
  if (n == 3) return {};
  const Vec3 unit = normal.normalized();
  const double offPlane = std::abs((v[3] - v[0]).dot(unit));
  if (offPlane > lengthTol)
    return "non-planar wall: vertex 4 is " + formatNumber(offPlane) +
           " m off the plane of vertices 1-3 (tolerance 1e-9 × size = " + formatNumber(lengthTol) + " m)";
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 turn = (v[(i + 1) % n] - v[i]).cross(v[(i + 2) % n] - v[(i + 1) % n]);
    if (!(turn.dot(unit) > areaTol))
      return "non-convex wall: the corner at vertex " + std::to_string((i + 1) % n + 1) +
             " turns the wrong way; list the 4 vertices in order around a convex quadrilateral";
  }
  return {};
}

}  // namespace silodem::scene::detail
