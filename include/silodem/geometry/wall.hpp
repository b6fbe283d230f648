#pragma once
// Walls: convex planar polygons of 3 or 4 vertices, active on the side their right-hand-rule normal
// points to; a moving wall is moved rigidly (moveTo).
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "silodem/core/vec3.hpp"

namespace silodem::geometry {

enum class Feature : std::uint8_t { Face, Edge, Vertex };

struct ClosestPoint {
  Vec3 point;
  Feature feature;
  double signedHeight;  // of the query point above the wall's plane (> 0 on the active side)
};

// The velocity of a moving wall's points: linear + angular × (x − pivot); zero for walls at rest.
struct WallVelocity {
  Vec3 linear = Vec3::Zero();
  Vec3 angular = Vec3::Zero();  // rad/s
  Vec3 pivot = Vec3::Zero();
  Vec3 at(const Vec3& x) const { return linear + angular.cross(x - pivot); }
};

class Wall {
 public:
  static constexpr std::size_t maxVertices = 4;
  Wall(const std::vector<Vec3>& vertices, std::int32_t material, bool active);
  // The same polygon moved rigidly: its new vertices, in the same order.
  void moveTo(std::span<const Vec3> vertices);

  std::span<const Vec3> vertices() const { return {vertices_.data(), count_}; }
  const Vec3& normal() const { return normal_; }
  std::int32_t material() const { return material_; }
  bool active() const { return active_; }
  void setActive(bool active) { active_ = active; }
  Vec3 boundsMin() const;
  Vec3 boundsMax() const;
  const Vec3& centroid() const { return centroid_; }  // of the vertices
  double size() const { return size_; }              // m, the largest distance between two vertices
  double heightAbove(const Vec3& p) const { return (p - vertices_[0]).dot(normal_); }  // > 0 on the active side

  // Closest point of the polygon to p (Ericson, Real-Time Collision Detection, 5.1: project onto the
  // plane; outside an edge's half-plane, clamp onto the nearest edge segment).
  // Inline, and unrolled for each vertex count: the force pass asks it of every wall contact each step.
  ClosestPoint closestPoint(const Vec3& p) const { return count_ == 4 ? closestPointOf<4>(p) : closestPointOf<3>(p); }
  // True when q lies on the polygon (within tol of its plane and inside all edges).
  bool contains(const Vec3& q, double tol) const;
  // Area of the part of the polygon with z0 <= z <= z1.
  double areaBetweenHeights(double z0, double z1) const;

 private:
  template <std::size_t count>
  ClosestPoint closestPointOf(const Vec3& p) const;
  // Fixed storage (3 or 4 used): no pointer to follow per contact.
  std::array<Vec3, maxVertices> vertices_;
  std::array<Vec3, maxVertices> edgeInward_;  // in-plane unit normals of the edges, pointing inside
  std::size_t count_ = 0;
  Vec3 normal_;
  Vec3 centroid_;
  double size_ = 0.0;
  std::int32_t material_;
  bool active_;
};

template <std::size_t count>
ClosestPoint Wall::closestPointOf(const Vec3& p) const {
  const double height = (p - vertices_[0]).dot(normal_);
  const Vec3 projected = p - height * normal_;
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

}  // namespace silodem::geometry
