#pragma once
// Leapfrog (central differences) in its kick–drift–kick form (Verlet 1967; Allen & Tildesley 3.2):
//   v(n+½) = v(n) + a(n) dt/2,  x(n+1) = x(n) + v(n+½) dt,  forces at x(n+1),  v(n+1) = v(n+½) + a(n+1) dt/2.
// Velocity-dependent forces (damping, tangential slip) at step n+1 see v(n+½) and ω(n+½), the
// central-difference velocity over the step that produced x(n+1). Stored velocities are v(n): a
// snapshot's velocity is at the snapshot's time.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>

#include "silodem/core/vec3.hpp"
#include "silodem/core/wide.hpp"
#include "silodem/particles/store.hpp"

namespace silodem::integrate {

struct DriftReport {
  double largestStep2 = 0.0;  // m², largest squared displacement this step
  std::uint32_t largestStepParticle = 0;
  // m², the largest squared move since the last rebuild less a move all share (kickDrift's `shared`): two
  // particles come nearer by at most twice its root, so a bed and a stream falling onto it, or a stream
  // alone, count by how they move apart, not by how fast they fall; a particle's own move is at most its
  // root plus the shared move's length (the skin's criterion, rebuild_schedule.hpp).
  double largestRelativeMove2 = 0.0;
  // m, per axis the least and the most any particle has moved since the last rebuild (none: +∞ and −∞);
  // their middle serves as the next shared move.
  Vec3 leastMove = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 mostMove = Vec3::Constant(-std::numeric_limits<double>::infinity());
};

// Particle i's half-kick by its force and torque over `half` = dt/2. A step's closing one waits for the
// next step's kick-drift pass (kickDrift's `closing`), or for closingKicks at the end of a run of steps:
// the velocities are then read and written once a step, in one streaming pass.
template <bool rotates>
inline void halfKick(particles::ParticleStore& s, std::size_t i, const Vec3& gravity, double half) {
  const SphereInverses inverse = s.inverses(i);
  s.velocity[i] += half * (s.force[i] * inverse.mass + gravity);
  if constexpr (rotates) s.angularVelocity[i] += half * inverse.inertia * s.torque[i];
}

// Slots [begin, end) hold grains with no contact candidates (in flight): their forces and torques are zero,
// and their spins as a kick by those zeros leaves them (ω + 0: a −0 component becomes +0), so that the
// kicks until the next build need not read or write them (EightKicks::inFlight).
template <bool rotates>
inline void clearInFlight(particles::ParticleStore& s, std::size_t begin, std::size_t end) {
  std::fill(s.force.begin() + begin, s.force.begin() + end, Vec3::Zero());
  if constexpr (rotates) {
    std::fill(s.torque.begin() + begin, s.torque.begin() + end, Vec3::Zero());
    for (std::size_t i = begin; i < end; ++i)
      for (int k = 0; k < 3; ++k) s.angularVelocity[i][k] += 0.0;
  }
}

#if defined(SILODEM_WIDE)
namespace wide {
// Eight particles' Vec3s are three registers of 24 doubles (x0 y0 z0 x1 ...). `spread` gives register k
// of a per-particle value repeated over each particle's three components; `squaredNorms` the eight
// |v|², as (x² + y²) + z², the order of Vec3::squaredNorm.
inline __m512d spread(__m512d perParticle, int k) {
  static const __m512i index[3] = {_mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2), _mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5),
                                   _mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7)};
  return _mm512_permutexvar_pd(index[k], perParticle);
}
inline __m512d component(const __m512d v[3], int axis) {
  static const __m512i first[3] = {_mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0),
                                   _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0)};
  static const __m512i second[3] = {_mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13), _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14),
                                    _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15)};
  return _mm512_permutex2var_pd(_mm512_permutex2var_pd(v[0], first[axis], v[1]), second[axis], v[2]);
}
inline __m512d squaredNorms(const __m512d v[3]) {
  const __m512d x = component(v, 0), y = component(v, 1), z = component(v, 2);
  return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(x, x), _mm512_mul_pd(y, y)), _mm512_mul_pd(z, z));
}
// One Vec3 for each of eight particles, as their three component registers.
inline void repeated(const Vec3& value, __m512d out[3]) {
  double pattern[24];
  for (int k = 0; k < 24; ++k) pattern[k] = value[k % 3];
  for (int k = 0; k < 3; ++k) out[k] = _mm512_loadu_pd(pattern + 8 * k);
}

// The half-kicks of the eight particles from slot i (a masked pass: `lanes`, their components `part`),
// each as halfKick gives it: `kicks` of them in a row by the same force and torque (2: a step's deferred
// closing kick, then the next step's opening one); the new velocities in `v`, by component register.
// With `sameSpheres` (every particle of one radius and one material: PairList::oneRadius, oneMaterial)
// the inverse mass and inertia are formed once (formedOnce), by the same operations, for the same bits.
template <bool rotates, int kicks>
struct EightKicks {
  __m512d g[3], half;
  bool formedOnce = false;
  __m512d onceMass = _mm512_setzero_pd(), onceTurn = _mm512_setzero_pd();
  const double* radius;
  const std::int32_t* material;
  const double* inverseDensity;
  const double* force;
  const double* torque;
  double* velocity;
  double* spin;

  EightKicks(particles::ParticleStore& s, const Vec3& gravity, double dt, bool sameSpheres = false)
      : half(_mm512_set1_pd(0.5 * dt)),
        radius(s.radius.data()),
        material(s.material.data()),
        inverseDensity(s.inverseDensity.data()),
        force(s.force.data()->data()),
        torque(s.torque.data()->data()),
        velocity(s.velocity.data()->data()),
        spin(s.angularVelocity.data()->data()) {
    repeated(gravity, g);
    if (sameSpheres && s.owned > 0) {
      formedOnce = true;
      inverses(_mm512_set1_pd(s.radius[0]), _mm512_set1_pd(inverseDensity[s.material[0]]), onceMass, onceTurn);
    }
  }

  // as sphereInverses, the turn's over half a step
  void inverses(__m512d r, __m512d perDensity, __m512d& mass, __m512d& turn) const {
    const __m512d perRadius = _mm512_div_pd(_mm512_set1_pd(1.0), r);
    const __m512d perRadius2 = _mm512_mul_pd(perRadius, perRadius);
    mass = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(perDensity, _mm512_set1_pd(0.75 / std::numbers::pi)), perRadius2),
                         perRadius);
    turn = _mm512_mul_pd(half, _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(2.5), mass), perRadius2));
  }

  // As operator() for eight grains in flight (PairList::inFlightBlocks), without reading their forces and
  // torques (zero), radii, materials or spins: the same operations on those zeros give the acceleration
  // g + 0, and leave the spins as clearInFlight has made them.
  void inFlight(std::size_t i, const __mmask8 part[3], __m512d v[3]) const {
    const std::size_t at = 3 * i;
    for (int k = 0; k < 3; ++k) {
      const std::size_t c = at + 8 * k;
      const __m512d acceleration = _mm512_add_pd(g[k], _mm512_setzero_pd());
      v[k] = _mm512_maskz_loadu_pd(part[k], velocity + c);
      for (int n = 0; n < kicks; ++n) v[k] = _mm512_fmadd_pd(half, acceleration, v[k]);
      _mm512_mask_storeu_pd(velocity + c, part[k], v[k]);
    }
  }

  void operator()(std::size_t i, __mmask8 lanes, const __mmask8 part[3], __m512d v[3]) const {
    __m512d mass = onceMass, turn = onceTurn;
    if (!formedOnce) {
      const __m512d r = _mm512_mask_loadu_pd(_mm512_set1_pd(1.0), lanes, radius + i);
      const __m256i m = _mm256_maskz_loadu_epi32(lanes, material + i);
      inverses(r, _mm512_mask_i32gather_pd(_mm512_setzero_pd(), lanes, m, inverseDensity, 8), mass, turn);
    }
    const std::size_t at = 3 * i;
    for (int k = 0; k < 3; ++k) {
      const std::size_t c = at + 8 * k;
      // a value the same in every lane needs no spreading
      const __m512d massOf = formedOnce ? mass : spread(mass, k), turnOf = formedOnce ? turn : spread(turn, k);
      const __m512d acceleration = _mm512_fmadd_pd(_mm512_maskz_loadu_pd(part[k], force + c), massOf, g[k]);
      v[k] = _mm512_maskz_loadu_pd(part[k], velocity + c);
      for (int n = 0; n < kicks; ++n) v[k] = _mm512_fmadd_pd(half, acceleration, v[k]);
      _mm512_mask_storeu_pd(velocity + c, part[k], v[k]);
      if constexpr (rotates) {
        const __m512d t = _mm512_maskz_loadu_pd(part[k], torque + c);
        __m512d w = _mm512_maskz_loadu_pd(part[k], spin + c);
        for (int n = 0; n < kicks; ++n) w = _mm512_fmadd_pd(turnOf, t, w);
        _mm512_mask_storeu_pd(spin + c, part[k], w);
      }
    }
  }
};

// The masks of the pass over the eight particles from slot i of `count`: its lanes and their components.
inline __mmask8 passLanes(std::size_t i, std::size_t count, __mmask8 part[3]) {
  const std::size_t left = count - i;
  const std::uint32_t components = left >= 8 ? 0xffffffu : (1u << (3 * left)) - 1;
  for (int k = 0; k < 3; ++k) part[k] = static_cast<__mmask8>(components >> (8 * k));
  return left >= 8 ? 0xff : static_cast<__mmask8>((1u << left) - 1);
}
}  // namespace wide

// Eight particles at a time, the last pass masked (no remainder one by one: the same bits in any lane).
// With `closing`, each particle first gets the previous step's closing half-kick (halfKick's doc).
// `sameSpheres`: every particle has one radius and one material (EightKicks). `inFlightBlocks`: the
// blocks of eight whose forces and torques are zero (PairList::inFlightBlocks), kicked without reading them.
template <bool rotates, bool closing = false>
DriftReport kickDrift(particles::ParticleStore& s, const Vec3& gravity, double dt, const Vec3& shared = Vec3::Zero(),
                      [[maybe_unused]] bool sameSpheres = false,
                      [[maybe_unused]] std::span<const std::uint64_t> inFlightBlocks = {}) {
  const __m512d step = _mm512_set1_pd(dt);
  __m512d sharedMove[3];
  wide::repeated(shared, sharedMove);
  __m512d least[3], most[3];  // by component register
  for (int k = 0; k < 3; ++k) {
    least[k] = _mm512_set1_pd(std::numeric_limits<double>::infinity());
    most[k] = _mm512_set1_pd(-std::numeric_limits<double>::infinity());
  }
  __m512d largestRelative2 = _mm512_setzero_pd();
  const wide::EightKicks<rotates, closing ? 2 : 1> kick(s, gravity, dt, sameSpheres);
  double* const position = s.position.data()->data();
  const float* const atRebuild = s.positionAtRebuild.data()->data();
  // Per lane: the largest step (the first NaN, else the first largest) and the particle taking it.
  __m512d largestStep2 = _mm512_setzero_pd();
  __m256i largestParticle = _mm256_setzero_si256();
  const std::size_t count = s.owned;
  for (std::size_t i = 0; i < count; i += 8) {
    __mmask8 part[3];
    const __mmask8 lanes = wide::passLanes(i, count, part);
    __m512d v[3];
    const std::size_t block = i / 8;
    if (block / 64 < inFlightBlocks.size() && (inFlightBlocks[block / 64] >> (block % 64) & 1))
      kick.inFlight(i, part, v);
    else
      kick(i, lanes, part, v);
    const std::size_t at = 3 * i;
    __m512d moved[3], stepped[3], relative[3];
    for (int k = 0; k < 3; ++k) {
      const std::size_t c = at + 8 * k;
      stepped[k] = _mm512_mul_pd(step, v[k]);
      const __m512d x = _mm512_add_pd(_mm512_maskz_loadu_pd(part[k], position + c), stepped[k]);
      _mm512_mask_storeu_pd(position + c, part[k], x);
      moved[k] = _mm512_sub_pd(x, _mm512_cvtps_pd(_mm256_maskz_loadu_ps(part[k], atRebuild + c)));
      relative[k] = _mm512_sub_pd(moved[k], sharedMove[k]);
      least[k] = _mm512_mask_min_pd(least[k], part[k], moved[k], least[k]);
      most[k] = _mm512_mask_max_pd(most[k], part[k], moved[k], most[k]);
    }
    const __m512d step2 = wide::squaredNorms(stepped);
    largestRelative2 = _mm512_mask_max_pd(largestRelative2, lanes, wide::squaredNorms(relative), largestRelative2);
    // as one at a time: a NaN counts as the largest step and stays so (nothing compares above a NaN)
    const __mmask8 larger = _mm512_mask_cmp_pd_mask(lanes, step2, largestStep2, _CMP_NLE_UQ) &
                            _mm512_cmp_pd_mask(largestStep2, largestStep2, _CMP_EQ_OQ);
    largestStep2 = _mm512_mask_mov_pd(largestStep2, larger, step2);
    largestParticle = _mm256_mask_mov_epi32(
        largestParticle, larger,
        _mm256_add_epi32(_mm256_set1_epi32(static_cast<std::int32_t>(i)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
  }
  alignas(64) double steps[8], relative2[8], leastOf[24], mostOf[24];
  alignas(32) std::uint32_t particles[8];
  _mm512_store_pd(steps, largestStep2);
  _mm512_store_pd(relative2, largestRelative2);
  for (int k = 0; k < 3; ++k) {
    _mm512_store_pd(leastOf + 8 * k, least[k]);
    _mm512_store_pd(mostOf + 8 * k, most[k]);
  }
  _mm256_store_si256(reinterpret_cast<__m256i*>(particles), largestParticle);
  DriftReport report;
  for (int k = 0; k < 24; ++k) {
    report.leastMove[k % 3] = std::min(report.leastMove[k % 3], leastOf[k]);
    report.mostMove[k % 3] = std::max(report.mostMove[k % 3], mostOf[k]);
  }
  // Over the lanes as over the particles: the first NaN, else the largest, of the lowest particle.
  bool first = true;
  for (int lane = 0; lane < 8; ++lane) {
    report.largestRelativeMove2 = std::max(report.largestRelativeMove2, relative2[lane]);
    const double step2 = steps[lane];
    const bool nan = step2 != step2, bestNan = report.largestStep2 != report.largestStep2;
    const bool better = first || (nan && (!bestNan || particles[lane] < report.largestStepParticle)) ||
                        (!nan && !bestNan &&
                         (step2 > report.largestStep2 ||
                          (step2 == report.largestStep2 && particles[lane] < report.largestStepParticle)));
    if (better) {
      report.largestStep2 = step2;
      report.largestStepParticle = particles[lane];
      first = false;
    }
  }
  return report;
}

// A step's deferred closing half-kick alone (the end of a run of steps: stored velocities are v(n)).
template <bool rotates>
void closingKicks(particles::ParticleStore& s, const Vec3& gravity, double dt,
                  [[maybe_unused]] bool sameSpheres = false) {
  const wide::EightKicks<rotates, 1> kick(s, gravity, dt, sameSpheres);
  for (std::size_t i = 0; i < s.owned; i += 8) {
    __mmask8 part[3];
    const __mmask8 lanes = wide::passLanes(i, s.owned, part);
    __m512d v[3];
    kick(i, lanes, part, v);
  }
}
#else
template <bool rotates, bool closing = false>
DriftReport kickDrift(particles::ParticleStore& s, const Vec3& gravity, double dt, const Vec3& shared = Vec3::Zero(),
                      [[maybe_unused]] bool sameSpheres = false,
                      [[maybe_unused]] std::span<const std::uint64_t> inFlightBlocks = {}) {
  DriftReport report;
  const double half = 0.5 * dt;
  const std::size_t count = s.owned;
  for (std::size_t i = 0; i < count; ++i) {
    if constexpr (closing) halfKick<rotates>(s, i, gravity, half);
    halfKick<rotates>(s, i, gravity, half);
    const Vec3 step = dt * s.velocity[i];
    s.position[i] += step;
    const double step2 = step.squaredNorm();
    // Written so that a NaN counts as the largest step and stays so (nothing compares above a NaN).
    if (!(step2 <= report.largestStep2) && report.largestStep2 == report.largestStep2) {
      report.largestStep2 = step2;
      report.largestStepParticle = static_cast<std::uint32_t>(i);
    }
    const Vec3 moved = s.position[i] - s.positionAtRebuild[i].cast<double>();
    report.largestRelativeMove2 = std::max(report.largestRelativeMove2, (moved - shared).squaredNorm());
    report.leastMove = report.leastMove.cwiseMin(moved);
    report.mostMove = report.mostMove.cwiseMax(moved);
  }
  return report;
}

template <bool rotates>
void closingKicks(particles::ParticleStore& s, const Vec3& gravity, double dt,
                  [[maybe_unused]] bool sameSpheres = false) {
  for (std::size_t i = 0; i < s.owned; ++i) halfKick<rotates>(s, i, gravity, 0.5 * dt);
}
#endif

}  // namespace silodem::integrate
