#pragma once
// A solid sphere's mass and moment of inertia, and when two spheres overlap: one definition each.
#include <numbers>

#include "silodem/core/vec3.hpp"

namespace silodem {

inline double sphereMass(double density, double radius) {
  return density * (4.0 / 3.0) * std::numbers::pi * radius * radius * radius;  // kg
}

inline double sphereInertia(double mass, double radius) { return 0.4 * mass * radius * radius; }  // kg m², 2/5 m R²

// A solid sphere's 1/m and 1/I from 1/ρ and its radius with one division: formed where they are used
// rather than kept, 16 bytes a particle.
struct SphereInverses {
  double mass, inertia;  // 1/kg, 1/(kg m²)
};
inline SphereInverses sphereInverses(double inverseDensity, double radius) {
  const double perRadius = 1.0 / radius, perRadius2 = perRadius * perRadius;
  const double mass = inverseDensity * (0.75 / std::numbers::pi) * perRadius2 * perRadius;
  return {mass, 2.5 * mass * perRadius2};
}

// Spheres whose surfaces are closer than this fraction of the sum of their radii touch, to within
// rounding, but do not overlap: created side by side by hand or on a lattice, they are not refused.
inline constexpr double touchingTolerance = 1e-9;

inline bool spheresOverlap(const Vec3& a, double ra, const Vec3& b, double rb) {
  const double reach = ra + rb;
  return reach - (a - b).norm() > touchingTolerance * reach;
}

}  // namespace silodem
