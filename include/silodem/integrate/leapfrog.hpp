#pragma once
// Leapfrog (central differences) in its kick–drift–kick form (Verlet 1967; Allen & Tildesley 3.2):
//   v(n+½) = v(n) + a(n) dt/2,  x(n+1) = x(n) + v(n+½) dt,  forces at x(n+1),  v(n+1) = v(n+½) + a(n+1) dt/2.
// Velocity-dependent forces (damping, tangential slip) at step n+1 see v(n+½) and ω(n+½), the
// central-difference velocity over the step that produced x(n+1). Stored velocities are v(n): a
// snapshot's velocity is at the snapshot's time.
#include <cmath>
#include <cstdint>

#include "silodem/core/vec3.hpp"
#include "silodem/particles/store.hpp"

namespace silodem::integrate {

struct DriftReport {
  double largestStep2 = 0.0;  // m², largest squared displacement this step
  std::uint32_t largestStepParticle = 0;
  double largestSinceRebuild2 = 0.0;  // m², for the neighbour-list skin criterion
};

// Particle i's half-kick by its force and torque over `half` = dt/2. The step's closing one is given by
// the force pass as each particle's sum is done (contact::gatherForces), while it is in cache.
template <bool rotates>
inline void halfKick(particles::ParticleStore& s, std::size_t i, const Vec3& gravity, double half) {
  const SphereInverses inverse = s.inverses(i);
  s.velocity[i] += half * (s.force[i] * inverse.mass + gravity);
  if constexpr (rotates) s.angularVelocity[i] += half * inverse.inertia * s.torque[i];
}

template <bool rotates>
DriftReport kickDrift(particles::ParticleStore& s, const Vec3& gravity, double dt) {
  DriftReport report;
  const double half = 0.5 * dt;
  const std::size_t count = s.owned;
  for (std::size_t i = 0; i < count; ++i) {
    halfKick<rotates>(s, i, gravity, half);
    const Vec3 step = dt * s.velocity[i];
    s.position[i] += step;
    const double step2 = step.squaredNorm();
    // Written so that a NaN counts as the largest step and stays so (nothing compares above a NaN).
    if (!(step2 <= report.largestStep2) && report.largestStep2 == report.largestStep2) {
      report.largestStep2 = step2;
      report.largestStepParticle = static_cast<std::uint32_t>(i);
    }
    const double moved2 = (s.position[i] - s.positionAtRebuild[i]).squaredNorm();
    report.largestSinceRebuild2 = std::max(report.largestSinceRebuild2, moved2);
  }
  return report;
}


}  // namespace silodem::integrate
