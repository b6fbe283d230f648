#include "silodem/geometry/wall.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace silodem::geometry {

Wall::Wall(const std::vector<Vec3>& vertices, std::int32_t material, bool active)
    : material_(material), active_(active) {
  moveTo(vertices);
}

void Wall::moveTo(std::span<const Vec3> vertices) {
  if (vertices.size() < 3 || vertices.size() > maxVertices)
    throw std::invalid_argument("a wall has 3 or 4 vertices, not " + std::to_string(vertices.size()));
  count_ = vertices.size();
  std::copy(vertices.begin(), vertices.end(), vertices_.begin());
  size_ = 0.0;
  // Newell's method: robust for any planar polygon, orientation by the right-hand rule.
  Vec3 n = Vec3::Zero();
  for (std::size_t k = 0; k < count_; ++k) n += vertices_[k].cross(vertices_[(k + 1) % count_]);
  normal_ = n.normalized();
  for (std::size_t k = 0; k < count_; ++k) {
    const Vec3 edge = vertices_[(k + 1) % count_] - vertices_[k];
    edgeInward_[k] = normal_.cross(edge).normalized();
  }
  centroid_ = Vec3::Zero();
  for (const auto& v : this->vertices()) centroid_ += v / static_cast<double>(count_);
  for (const auto& a : this->vertices())
    for (const auto& b : this->vertices()) size_ = std::max(size_, (a - b).norm());
}

Vec3 Wall::boundsMin() const {
  Vec3 lo = vertices_[0];
  for (const auto& v : vertices()) lo = lo.cwiseMin(v);
  return lo;
}

Vec3 Wall::boundsMax() const {
  Vec3 hi = vertices_[0];
  for (const auto& v : vertices()) hi = hi.cwiseMax(v);
  return hi;
}

bool Wall::contains(const Vec3& q, double tol) const {
  if (std::abs((q - vertices_[0]).dot(normal_)) > tol) return false;
  for (std::size_t k = 0; k < count_; ++k)
    if ((q - vertices_[k]).dot(edgeInward_[k]) < -tol) return false;
  return true;
}

namespace {

// Sutherland–Hodgman against one half-space: keeps the points with sign · (z − level) >= 0.
std::vector<Vec3> clipAtHeight(const std::vector<Vec3>& polygon, double level, double sign) {
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Vec3& a = polygon[i];
    const Vec3& b = polygon[(i + 1) % polygon.size()];
    const double da = sign * (a.z() - level), db = sign * (b.z() - level);
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  return out;
}

}  // namespace

double Wall::areaBetweenHeights(double z0, double z1) const {
  const std::vector<Vec3> polygon(vertices().begin(), vertices().end());
  const std::vector<Vec3> part = clipAtHeight(clipAtHeight(polygon, z0, 1.0), z1, -1.0);
  Vec3 twiceArea = Vec3::Zero();
  for (std::size_t i = 2; i < part.size(); ++i) twiceArea += (part[i - 1] - part[0]).cross(part[i] - part[0]);
  return 0.5 * twiceArea.norm();
}

}  // namespace silodem::geometry
