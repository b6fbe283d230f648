#pragma once
// One contact evaluation per law, the same for a particle pair, a particle on a wall and the contact
// records of the output (as HOOMD-blue's evaluators serve pairs and walls alike). Bodies A and B touch
// at a point; the caller gives the geometry and the relative motion there, and turns the result into
// forces and torques on its bodies.
#include "silodem/contact/laws.hpp"
#include "silodem/core/vec3.hpp"

namespace silodem::contact {

// T double and V Vec3 for one contact; Wide and WideVec3 for eight (core/wide.hpp).
template <class T, class V>
struct BasicContactForce {
  T normal = 0.0;       // N, Fn >= 0, pressing A and B apart
  V onA = V::Zero();    // N, the whole contact force on A; B gets the opposite
  // n × ft (laws with friction): the torque on a body is its lever arm to the contact point times this.
  V turning = V::Zero();
};
using ContactForce = BasicContactForce<double, Vec3>;

// `normal` is the unit vector from A's centre towards B, `overlap` > 0, `relative` the velocity of B's
// material point relative to A's at the contact, `kn` the pair's stiffness (Normal::pairStiffness).
// The spring (laws with history; nullptr for the others) is turned into the tangent plane and advanced by the slip over
// `slipDuration`: dt in a step, 0 when the forces are evaluated again without advancing the history.
// P, T, V: PairParams, double, Vec3 for one contact, or their eight-lane forms.
template <class Law, class P, class T, class V>
inline BasicContactForce<T, V> evaluateContact(const P& params, T kn, const V& normal, T overlap, const V& relative,
                                               double slipDuration, V* spring) {
  BasicContactForce<T, V> out;
  const T normalSpeed = relative.dot(normal);
  out.normal = Law::Normal::force(params, kn, overlap, T(-normalSpeed));
  if constexpr (Law::hasHistory) {
    const V slip = relative - normalSpeed * normal;
    const V ft = Law::Tangential::force(params, normal, slip, out.normal, slipDuration, *spring);
    out.onA = ft - out.normal * normal;
    out.turning = normal.cross(ft);
  } else {
    out.onA = -out.normal * normal;
  }
  return out;
}

}  // namespace silodem::contact
