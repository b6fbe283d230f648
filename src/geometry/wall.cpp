#include "silodem/geometry/wall.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace silodem::geometry {

Wall::Wall(std::vector<Vec3> vertices, std::int32_t material, bool active) : material_(material), active_(active) {
  moveTo(vertices);
}

void Wall::moveTo(std::span<const Vec3> vertices) {
  vertices_.assign(vertices.begin(), vertices.end());
  edgeInward_.clear();
  size_ = 0.0;
  // Newell's method: robust for any planar polygon, orientation by the right-hand rule.
  Vec3 n = Vec3::Zero();
  const std::size_t count = vertices_.size();
  for (std::size_t k = 0; k < count; ++k) n += vertices_[k].cross(vertices_[(k + 1) % count]);
  normal_ = n.normalized();
  for (std::size_t k = 0; k < count; ++k) {
    const Vec3 edge = vertices_[(k + 1) % count] - vertices_[k];
    edgeInward_.push_back(normal_.cross(edge).normalized());
  }
  centroid_ = Vec3::Zero();
  for (const auto& v : vertices_) centroid_ += v / static_cast<double>(count);
  for (const auto& a : vertices_)
    for (const auto& b : vertices_) size_ = std::max(size_, (a - b).norm());
}

Vec3 Wall::boundsMin() const {
  Vec3 lo = vertices_[0];
  for (const auto& v : vertices_) lo = lo.cwiseMin(v);
  return lo;
}

Vec3 Wall::boundsMax() const {
  Vec3 hi = vertices_[0];
  for (const auto& v : vertices_) hi = hi.cwiseMax(v);
  return hi;
}

ClosestPoint Wall::closestPoint(const Vec3& p) const {
  const double height = (p - vertices_[0]).dot(normal_);
  const Vec3 projected = p - height * normal_;
  const std::size_t count = vertices_.size();
  bool inside = true;
  for (std::size_t k = 0; k < count; ++k)
    if ((projected - vertices_[k]).dot(edgeInward_[k]) < 0.0) inside = false;
  if (inside) return {projected, Feature::Face, height};

  double best = std::numeric_limits<double>::infinity();
  ClosestPoint result{projected, Feature::Edge, height};
  for (std::size_t k = 0; k < count; ++k) {
    const Vec3& a = vertices_[k];
    const Vec3 edge = vertices_[(k + 1) % count] - a;
    const double s = std::clamp((p - a).dot(edge) / edge.squaredNorm(), 0.0, 1.0);
    const Vec3 q = a + s * edge;
    const double d2 = (p - q).squaredNorm();
    if (d2 < best) {
      best = d2;
      result.point = q;
      result.feature = (s == 0.0 || s == 1.0) ? Feature::Vertex : Feature::Edge;
    }
  }
  return result;
}

bool Wall::contains(const Vec3& q, double tol) const {
  if (std::abs((q - vertices_[0]).dot(normal_)) > tol) return false;
  for (std::size_t k = 0; k < vertices_.size(); ++k)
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
  const std::vector<Vec3> part = clipAtHeight(clipAtHeight(vertices_, z0, 1.0), z1, -1.0);
  Vec3 twiceArea = Vec3::Zero();
  for (std::size_t i = 2; i < part.size(); ++i) twiceArea += (part[i - 1] - part[0]).cross(part[i] - part[0]);
  return 0.5 * twiceArea.norm();
}

}  // namespace silodem::geometry
