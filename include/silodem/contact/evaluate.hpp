#pragma once
// One contact evaluation per law, the same for a particle pair, a particle on a wall and the contact
// records of the output (as HOOMD-blue's evaluators serve pairs and walls alike). Bodies A and B touch
// at a point; the caller gives the geometry and the relative motion there, and turns the result into
// forces and torques on its bodies.
#include "silodem/contact/laws.hpp"
#include "silodem/core/vec3.hpp"

namespace silodem::contact {

struct ContactForce {
  double normal = 0.0;      // N, Fn >= 0, pressing A and B apart
  Vec3 onA = Vec3::Zero();  // N, the whole contact force on A; B gets the opposite
  // n × ft (laws with friction): the torque on a body is its lever arm to the contact point times this.
  Vec3 turning = Vec3::Zero();
};

// `normal` is the unit vector from A's centre towards B, `overlap` > 0, `relative` the velocity of B's
// material point relative to A's at the contact, `kn` the pair's stiffness (Normal::pairStiffness).
// The spring (laws with history; nullptr for the others) is turned into the tangent plane and advanced by the slip over
// `slipDuration`: dt in a step, 0 when the forces are evaluated again without advancing the history.
template <class Law>
inline ContactForce evaluateContact(const PairParams& params, double kn, const Vec3& normal, double overlap,
                                    const Vec3& relative, double slipDuration, Vec3* spring) {
  ContactForce out;
  const double normalSpeed = relative.dot(normal);
  out.normal = Law::Normal::force(params, kn, overlap, -normalSpeed);
  if constexpr (Law::hasHistory) {
    const Vec3 slip = relative - normalSpeed * normal;
    const Vec3 ft = Law::Tangential::force(params, normal, slip, out.normal, slipDuration, *spring);
    out.onA = ft - out.normal * normal;
    out.turning = normal.cross(ft);
  } else {
    out.onA = -out.normal * normal;
  }
  return out;
}

}  // namespace silodem::contact
