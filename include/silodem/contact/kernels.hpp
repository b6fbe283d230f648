#pragma once
// The force passes, instantiated per contact law (one translation unit per composition): each contact
// is evaluated by evaluateContact, the forces are summed in the order of summation_order.hpp. They take
// the particle store and contact lists and know nothing of ranks or files.
#include <algorithm>
#include <bit>
#include <array>
#include <span>
#include <cmath>
#include <cstdint>
#include <vector>

#include "silodem/contact/contact_lists.hpp"
#include "silodem/core/exact_sum.hpp"
#include "silodem/core/refill.hpp"
#include "silodem/core/wide.hpp"
#include "silodem/contact/evaluate.hpp"
#include "silodem/contact/laws.hpp"
#include "silodem/contact/summation_order.hpp"
#include "silodem/integrate/leapfrog.hpp"
#include "silodem/contact/wall_stress.hpp"
#include "silodem/geometry/wall.hpp"
#include "silodem/particles/store.hpp"

namespace silodem::contact {

// Parameters by material pair (particle–particle and particle–wall alike); rows: first material,
// columns: second.
struct ParamTable {
  int columns = 0;
  std::vector<PairParams> entries;
  const PairParams& of(std::int32_t first, std::int32_t second) const {
    return entries[static_cast<std::size_t>(first) * columns + second];
  }
};

// What a force pass saw: the contact counts and the deepest overlap relative to what is allowed (above
// 1: numerical trouble), with where it was, so that trouble can be reported by particle.
struct ForceReport {
  enum class Partner { None, Particle, Wall };
  std::int64_t pairContacts = 0;
  std::int64_t wallContacts = 0;
  double deepestRatio = 0.0;
  std::uint32_t deepestParticle = 0;
  Partner deepestPartnerKind = Partner::None;
  std::uint32_t deepestPartner = 0;  // the partner's slot, or the wall's index
  void noteOverlap(double ratio, std::uint32_t particle, Partner kind, std::uint32_t partner) {
    if (!(ratio > deepestRatio)) return;
    deepestRatio = ratio;
    deepestParticle = particle;
    deepestPartnerKind = kind;
    deepestPartner = partner;
  }
};

// The geometry of a touching pair i–j with d = x_j − x_i: the normal from i to j, the overlap, the
// lever arms to the contact point (la + lb = |d|, so angular momentum is conserved exactly) and the
// pair's lopsidedness s = (ri − rj)/|d|, with which la = |d|(1 + s)/2 and lb = |d|(1 − s)/2 (zero for
// equal radii). V, T: Vec3 and double for one pair, WideVec3 and Wide for eight.
template <class V, class T>
struct BasicPairContact {
  V normal;
  T overlap, armA, armB, lopsided;
};
using PairContact = BasicPairContact<Vec3, double>;
// Coincident centres (no direction) push apart along +z, a defined force; the overlap of two radii then
// stops the run as trouble naming both particles.
template <class V, class T>
inline BasicPairContact<V, T> pairContact(const V& d, T dist2, T ri, T rj) {
  using std::sqrt;
  const T dist = sqrt(dist2);
  const T overlap = ri + rj - dist;
  const T inverse = 1.0 / dist;
  const auto apart = dist > 0.0;
  return {select(apart, V(d * inverse), V::UnitZ()), overlap, ri - 0.5 * overlap, rj - 0.5 * overlap,
          select(apart, T((ri - rj) * inverse), T(0.0))};
}

// The torque a pair's force exerts on one of its particles: its lever arm |d|(1 ± s)/2 (+ for the pair's
// first particle, `sign` 1; − for the second, `sign` −1) times n × f, which is (1 ± s)/2 (toPartner × f),
// as the normal part of f lies along toPartner. `onThis` is the force on this particle, `toPartner` the
// vector from its centre to the partner's. The per-particle sum forms it, so a pair keeps 32 bytes.
inline Vec3 pairTorque(const Vec3& toPartner, const Vec3& onThis, double sign, double lopsided) {
  return (0.5 + 0.5 * sign * lopsided) * toPartner.cross(onThis);
}

// A particle's moment of inertia about a contact point at `arm` from its centre (I + m arm²), kg m².
inline double inertiaAboutContact(const particles::ParticleStore& s, std::uint32_t i, double arm) {
  const SphereInverses inverse = s.inverses(i);
  return 1.0 / inverse.inertia + arm * arm / inverse.mass;
}

// What the two spins ωi, ωj add to the velocity of j's material point relative to i's at the contact.
template <class V, class T>
inline V spinAtContact(const V& spinI, const V& spinJ, const BasicPairContact<V, T>& c) {
  return spinJ.cross(V(c.armB * c.normal)) + spinI.cross(V(c.armA * c.normal));
}

// The velocity of j's material point relative to i's at the contact point.
template <class Law>
inline Vec3 pairRelativeVelocity(const particles::ParticleStore& s, std::uint32_t i, std::uint32_t j,
                                 const PairContact& c) {
  Vec3 relative = s.velocity[j] - s.velocity[i];
  if constexpr (Law::needsRotation) relative -= spinAtContact(s.angularVelocity[i], s.angularVelocity[j], c);
  return relative;
}

// The velocity of a wall's contact point relative to particle i's material point there; `normal` points
// from the centre to the wall, `distance` is the centre's distance to it. Walls at rest (movingWalls
// false) add nothing; a moving wall adds its own velocity at the point.
template <class Law, bool movingWalls>
inline Vec3 wallRelativeVelocity(const particles::ParticleStore& s, std::uint32_t i, const Vec3& normal,
                                 double distance, [[maybe_unused]] const geometry::WallVelocity* wall,
                                 [[maybe_unused]] const Vec3& point) {
  Vec3 relative = -s.velocity[i];
  if constexpr (Law::needsRotation) relative -= s.angularVelocity[i].cross(distance * normal);
  if constexpr (movingWalls) relative += wall->at(point);
  return relative;
}

// How a pair's action is kept for the per-particle sum (see PairList): force only, force and lever, or
// force and both torques.
template <class Law>
inline constexpr bool keepsBothTorques = Law::hasRollingHistory;
template <class Law>
inline constexpr bool keepsLever = Law::needsRotation && !Law::hasRollingHistory;
// Of those, the lists that keep levers (PairList::leversKept), not the force alone.
template <class Law, bool leversKept>
inline constexpr bool keepsLeverIn = keepsLever<Law> && leversKept;

// Every candidate pair's action zeroed, when the list is built.
template <class Law>
void clearPairActions(PairList& pairs) {
  if constexpr (keepsBothTorques<Law>) {
    refill(pairs.action, pairs.size(), {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()});
  } else if constexpr (keepsLever<Law>) {
    if (pairs.leversKept()) {
      release(pairs.force);
      refill(pairs.lever, pairs.size(), {Vec3::Zero(), 0.0});
    } else {
      release(pairs.lever);
      refill(pairs.force, pairs.size(), Vec3::Zero());
    }
  } else {
    refill(pairs.force, pairs.size(), Vec3::Zero());
  }
  if constexpr (Law::Rolling::onOwnSpin) refill(pairs.rollingLimit, pairs.size(), 0.0);
}

// Pass 1 one pair at a time (see computePairForces); `leversKept` as pairs.leversKept().
template <class Law, bool leversKept>
void computePairForcesOneByOne(const particles::ParticleStore& s, PairList& pairs, const ParamTable& table,
                               double slipDuration, ForceReport& report, std::size_t first, std::size_t count) {
  std::int64_t contacts = 0;
  for (std::size_t p = first; p < count; ++p) {
    const std::uint32_t i = pairs.a[p], j = pairs.b[p];
    const Vec3 d = s.position[j] - s.position[i];
    const double ri = s.radius[i], rj = s.radius[j];
    const double sumR = ri + rj;
    const double dist2 = d.squaredNorm();
    if (dist2 >= sumR * sumR) {
      if (pairs.touches(p)) {
        if constexpr (keepsBothTorques<Law>)
          pairs.action[p] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
        else if constexpr (keepsLeverIn<Law, leversKept>)
          pairs.lever[p] = {Vec3::Zero(), 0.0};
        else
          pairs.force[p].setZero();
        if constexpr (Law::hasHistory) pairs.spring[p].setZero();  // the contact ended: drop its spring
        if constexpr (Law::hasRollingHistory) pairs.rollingSpring[p].setZero();
        if constexpr (Law::Rolling::onOwnSpin) pairs.rollingLimit[p] = 0.0;
        pairs.touching[p] &= PairList::inActiveParts;
      }
      continue;
    }
    if (pairs.touching[p] == 0) pairs.begunOutside.push_back(static_cast<std::uint32_t>(p));
    pairs.touching[p] |= PairList::touchingNow;
    const PairContact c = pairContact(d, dist2, ri, rj);
    const PairParams& params = table.of(s.material[i], s.material[j]);
    const double reducedRadius = ri * rj / sumR;
    const double kn = Law::Normal::pairStiffness(params, reducedRadius);
    const ContactForce f = evaluateContact<Law>(params, kn, c.normal, c.overlap, pairRelativeVelocity<Law>(s, i, j, c),
                                                slipDuration, Law::hasHistory ? &pairs.spring[p] : nullptr);
    if constexpr (Law::hasRollingHistory) {
      const double inertia = 1.0 / (1.0 / inertiaAboutContact(s, i, ri) + 1.0 / inertiaAboutContact(s, j, rj));
      const Vec3 rolling = Law::Rolling::torque(params, c.normal, s.angularVelocity[i] - s.angularVelocity[j],
                                                Law::Normal::tangentStiffness(kn, c.overlap), reducedRadius, f.normal,
                                                inertia, slipDuration, pairs.rollingSpring[p]);
      pairs.action[p] = {f.onA, c.armA * f.turning + rolling, c.armB * f.turning - rolling};
    } else {
      if constexpr (keepsLeverIn<Law, leversKept>)
        pairs.lever[p] = {f.onA, c.lopsided};
      else
        pairs.force[p] = f.onA;
      if constexpr (Law::Rolling::onOwnSpin)
        pairs.rollingLimit[p] = Law::Rolling::capacity(params, reducedRadius, f.normal);
    }
    contacts += i < s.owned;  // a pair across ranks is counted by the owner of its lower id
    if (c.overlap > std::min(ri, rj)) [[unlikely]]
      report.noteOverlap(c.overlap / std::min(ri, rj), i, ForceReport::Partner::Particle, j);
  }
  report.pairContacts += contacts;
}

#if defined(SILODEM_WIDE)
// Eight pairs at a time: every law but rolling between bodies (which stays one by one).
template <class Law>
inline constexpr bool evaluatesEightAtOnce = !Law::hasRollingHistory;

namespace wide {
static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(PairParams) == 7 * sizeof(double));

// The fields of PairParams the eight-lane laws read, lane by lane.
struct Params {
  Wide stiffness, normalDamping, tangentialStiffness, tangentialDamping, friction, rollingFriction;
};

inline Wide gather(const double* base, __m256i index, __mmask8 lanes) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), lanes, index, base, 8);
}

}  // namespace wide

// Pass 1 eight pairs at a time, in blocks: first the distance test of every candidate, which gathers
// the pairs that touch into a dense list (a dense bed's candidates touch about half of the time), then
// the contact law over that list, eight touching pairs at once. Each lane runs the same instructions as
// every other, so a pair's force does not depend on which pairs share its lanes (there is no one-by-one
// remainder; the last pass masks its unused lanes): the same bits on any rank count.
// With `oneRadius` every particle has the radius pairs.oneRadius: the distance test reads no radii and
// the pairs' R* and kn come from one division and square root, the same bits as each pair's own;
// `leversKept` as pairs.leversKept().
template <class Law, bool oneRadius, bool leversKept>
void computePairForcesWide(const particles::ParticleStore& s, PairList& pairs, const ParamTable& table,
                           double slipDuration, ForceReport& report, std::size_t first, std::size_t count) {
  using namespace wide;
  const double radius0 = oneRadius ? pairs.oneRadius : 1.0, reducedRadius0 = radius0 * radius0 / (radius0 + radius0);
  const double rootReducedRadius0 = std::sqrt(reducedRadius0);
  constexpr std::size_t block = 256;
  // The touching pairs of a block: pair, slots, d = x_j − x_i, |d|² and radii (8 lanes of slack, as
  // each pass stores all eight).
  alignas(64) std::uint32_t touchingPair[block + 8], slotA[block + 8], slotB[block + 8];
  alignas(64) double dx[block + 8], dy[block + 8], dz[block + 8], distance2[block + 8], radiusA[block + 8],
      radiusB[block + 8];
  constexpr std::int32_t paramFields = sizeof(PairParams) / sizeof(double);  // an entry's doubles
  const __m256i columns = _mm256_set1_epi32(table.columns), paramStride = _mm256_set1_epi32(paramFields),
                owned = _mm256_set1_epi32(static_cast<std::int32_t>(s.owned)),
                laneNumber = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const PairParams* params0 = table.entries.data();
  const bool oneMaterial = pairs.oneMaterial >= 0;
  const std::int32_t oneMaterialEntry =
      oneMaterial ? (pairs.oneMaterial * table.columns + pairs.oneMaterial) * paramFields : 0;
  // Plain pointers: the stores through `touching` (bytes) may alias anything, so the vectors' data
  // pointers would be loaded again after each.
  const std::uint32_t *const firstSlot = pairs.a.data(), *const secondSlot = pairs.b.data();
  std::uint8_t* const touching = pairs.touching.data();
  const double* const radius = s.radius.data();
  std::int64_t contacts = 0;
  for (std::size_t start = first; start < count; start += block) {
    const std::size_t end = std::min(start + block, count);
    std::size_t touchingCount = 0;
    for (std::size_t p = start; p < end; p += 8) {
      const __mmask8 lanes = end - p >= 8 ? 0xff : static_cast<__mmask8>((1u << (end - p)) - 1);
      const __m256i i = _mm256_maskz_loadu_epi32(lanes, firstSlot + p), j = _mm256_maskz_loadu_epi32(lanes, secondSlot + p);
      const WideVec3 d = loadEach(s.position, j) - loadEach(s.position, i);
      const Wide ri = oneRadius ? Wide(radius0) : gather(radius, i, lanes);
      const Wide rj = oneRadius ? Wide(radius0) : gather(radius, j, lanes);
      const Wide sumR = ri + rj;
      const Wide dist2 = d.squaredNorm();
      const __m128i before = _mm_maskz_loadu_epi8(lanes, touching + p);
      const __m128i nowBit = _mm_set1_epi8(PairList::touchingNow), activeBit = _mm_set1_epi8(PairList::inActiveParts);
      const __mmask8 wasTouching = static_cast<__mmask8>(_mm_test_epi8_mask(before, nowBit));
      const __mmask8 touch = (dist2 < sumR * sumR).bits & lanes;
      if ((touch | wasTouching) == 0) continue;  // a pair apart stays zeroed without being rewritten
      _mm_mask_storeu_epi8(touching + p, lanes, _mm_or_si128(_mm_and_si128(before, activeBit), _mm_maskz_mov_epi8(touch, nowBit)));
      for (unsigned begun = touch & ~static_cast<unsigned>(_mm_test_epi8_mask(before, _mm_set1_epi8(3))) & 0xffu; begun != 0;
           begun &= begun - 1)
        pairs.begunOutside.push_back(static_cast<std::uint32_t>(p + std::countr_zero(begun)));
      for (unsigned ended = wasTouching & ~touch & 0xffu; ended != 0; ended &= ended - 1) {
        const std::size_t q = p + std::countr_zero(ended);  // the contact ended: zero it, drop its spring
        if constexpr (keepsLeverIn<Law, leversKept>)
          pairs.lever[q] = {Vec3::Zero(), 0.0};
        else
          pairs.force[q].setZero();
        if constexpr (Law::hasHistory) pairs.spring[q].setZero();
        if constexpr (Law::Rolling::onOwnSpin) pairs.rollingLimit[q] = 0.0;
      }
      const std::size_t at = touchingCount;
      _mm256_storeu_epi32(touchingPair + at, _mm256_maskz_compress_epi32(
          touch, _mm256_add_epi32(_mm256_set1_epi32(static_cast<std::int32_t>(p)), laneNumber)));
      _mm256_storeu_epi32(slotA + at, _mm256_maskz_compress_epi32(touch, i));
      _mm256_storeu_epi32(slotB + at, _mm256_maskz_compress_epi32(touch, j));
      _mm512_storeu_pd(dx + at, _mm512_maskz_compress_pd(touch, d.x.v));
      _mm512_storeu_pd(dy + at, _mm512_maskz_compress_pd(touch, d.y.v));
      _mm512_storeu_pd(dz + at, _mm512_maskz_compress_pd(touch, d.z.v));
      _mm512_storeu_pd(distance2 + at, _mm512_maskz_compress_pd(touch, dist2.v));
      if constexpr (!oneRadius) {
        _mm512_storeu_pd(radiusA + at, _mm512_maskz_compress_pd(touch, ri.v));
        _mm512_storeu_pd(radiusB + at, _mm512_maskz_compress_pd(touch, rj.v));
      }
      touchingCount += std::popcount(static_cast<unsigned>(touch));
    }
    for (std::size_t k = 0; k < touchingCount; k += 8) {
      const __mmask8 lanes = touchingCount - k >= 8 ? 0xff : static_cast<__mmask8>((1u << (touchingCount - k)) - 1);
      const __m256i pair = _mm256_maskz_loadu_epi32(lanes, touchingPair + k);
      const __m256i i = _mm256_maskz_loadu_epi32(lanes, slotA + k), j = _mm256_maskz_loadu_epi32(lanes, slotB + k);
      const WideVec3 d{_mm512_maskz_loadu_pd(lanes, dx + k), _mm512_maskz_loadu_pd(lanes, dy + k),
                       _mm512_maskz_loadu_pd(lanes, dz + k)};
      const Wide ri = oneRadius ? Wide(radius0) : Wide(_mm512_maskz_loadu_pd(lanes, radiusA + k));
      const Wide rj = oneRadius ? Wide(radius0) : Wide(_mm512_maskz_loadu_pd(lanes, radiusB + k));
      const auto c = pairContact(d, Wide(_mm512_maskz_loadu_pd(lanes, distance2 + k)), ri, rj);
      WideVec3 relative = loadEach(s.velocity, j) - loadEach(s.velocity, i);
      if constexpr (Law::needsRotation)
        relative -= spinAtContact(loadEach(s.angularVelocity, i), loadEach(s.angularVelocity, j), c);
      // One pair of materials in all lanes (particles of one material: always) reads its parameters once.
      __m256i entry = _mm256_set1_epi32(oneMaterialEntry);
      if (!oneMaterial) {
        const __m256i materialI = _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), lanes, i, s.material.data(), 4);
        const __m256i materialJ = _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), lanes, j, s.material.data(), 4);
        entry = _mm256_mullo_epi32(_mm256_add_epi32(_mm256_mullo_epi32(materialI, columns), materialJ), paramStride);
      }
      const std::int32_t firstEntry = _mm_cvtsi128_si32(_mm256_castsi256_si128(entry));
      const bool oneEntry =
          oneMaterial || _mm256_mask_cmpeq_epi32_mask(lanes, entry, _mm256_set1_epi32(firstEntry)) == lanes;
      auto field = [&](const double& member) {
        return oneEntry ? Wide((&member)[firstEntry]) : gather(&member, entry, lanes);
      };
      Params params;
      params.stiffness = field(params0->stiffness);
      params.normalDamping = field(params0->normalDamping);
      if constexpr (Law::hasHistory) {
        params.tangentialStiffness = field(params0->tangentialStiffness);
        params.tangentialDamping = field(params0->tangentialDamping);
        params.friction = field(params0->friction);
      }
      if constexpr (Law::Rolling::onOwnSpin) params.rollingFriction = field(params0->rollingFriction);
      WideVec3 spring = WideVec3::Zero();
      if constexpr (Law::hasHistory) spring = loadEach(pairs.spring, pair);
      const Wide reducedRadius = oneRadius ? Wide(reducedRadius0) : ri * rj / (ri + rj);
      const Wide stiffness = oneRadius ? Law::Normal::stiffnessOfRoot(params, Wide(rootReducedRadius0))
                                       : Law::Normal::pairStiffness(params, reducedRadius);
      const auto f = evaluateContact<Law>(params, stiffness, c.normal, c.overlap, relative, slipDuration, &spring);
      // Each lane's results to its pair, one by one (AMD's scatters are slow).
      alignas(64) double out[8][8];
      Wide rollingLimit = 0.0;
      if constexpr (Law::Rolling::onOwnSpin)
        rollingLimit = Law::Rolling::capacity(params, reducedRadius, f.normal);
      const Wide values[8] = {f.onA.x, f.onA.y, f.onA.z, c.lopsided, spring.x, spring.y, spring.z, rollingLimit};
      for (int v = 0; v < 8; ++v) _mm512_store_pd(out[v], values[v].v);
      for (unsigned m = lanes; m != 0; m &= m - 1) {
        const int lane = std::countr_zero(m);
        const std::uint32_t q = touchingPair[k + lane];
        if constexpr (keepsLeverIn<Law, leversKept>)
          pairs.lever[q] = {{out[0][lane], out[1][lane], out[2][lane]}, out[3][lane]};
        else
          pairs.force[q] = {out[0][lane], out[1][lane], out[2][lane]};
        if constexpr (Law::hasHistory) pairs.spring[q] = {out[4][lane], out[5][lane], out[6][lane]};
        if constexpr (Law::Rolling::onOwnSpin) pairs.rollingLimit[q] = out[7][lane];
      }
      // a pair across ranks is counted by the owner of its lower id
      contacts += std::popcount(static_cast<unsigned>(lanes & _mm256_cmplt_epu32_mask(i, owned)));
      const Wide smaller = min(ri, rj);
      if (const __mmask8 deep = (c.overlap > smaller).bits & lanes; deep != 0) [[unlikely]] {
        alignas(64) double overlap[8], radius[8];
        _mm512_store_pd(overlap, c.overlap.v);
        _mm512_store_pd(radius, smaller.v);
        for (unsigned m = deep; m != 0; m &= m - 1) {
          const int lane = std::countr_zero(m);
          report.noteOverlap(overlap[lane] / radius[lane], slotA[k + lane], ForceReport::Partner::Particle,
                             slotB[k + lane]);
        }
      }
    }
  }
  report.pairContacts += contacts;
}
#endif

// Pass 1: each candidate pair's force on its lower-id particle (and torques); the springs advanced over
// slipDuration (see evaluateContact); pairs [first, last) only, so that interior pairs can go while the
// ghosts are on their way.
template <class Law>
void computePairForces(const particles::ParticleStore& s, PairList& pairs, const ParamTable& table, double slipDuration,
                       ForceReport& report, std::size_t first = 0, std::size_t last = static_cast<std::size_t>(-1)) {
  const std::size_t count = std::min(last, pairs.size());
#if defined(SILODEM_WIDE)
  if constexpr (evaluatesEightAtOnce<Law>) {
    if (pairs.oneRadius == 0.0)
      computePairForcesWide<Law, false, true>(s, pairs, table, slipDuration, report, first, count);
    else if (pairs.leversKept())
      computePairForcesWide<Law, true, true>(s, pairs, table, slipDuration, report, first, count);
    else
      computePairForcesWide<Law, true, false>(s, pairs, table, slipDuration, report, first, count);
    return;
  }
#endif
  if (pairs.leversKept())
    computePairForcesOneByOne<Law, true>(s, pairs, table, slipDuration, report, first, count);
  else
    computePairForcesOneByOne<Law, false>(s, pairs, table, slipDuration, report, first, count);
}

// A particle's wall contacts: the candidates [begin, end) it touches, less the duplicates, so that a
// sphere on an edge or vertex several walls share gets one contact. A touch is a duplicate when its
// point lies on another touching wall that is nearer or as near (see the tie below) and that wall does
// not rise above its plane: on a flat seam or a convex
// edge the two are one contact; at a concave kink (the other wall rising above this one's plane) the
// sphere presses into both, and both stay, so the force stays continuous there. Points on walls, and
// distances, are compared within a tolerance of 1e-6 of the walls' size (hand-typed shared vertices a
// little apart are still shared) and 1e-9 of the radius. Fills `touches` in candidate order and returns
// how many; calls `apart(slot)` for each candidate that is not a contact (its spring goes) and
// `merge(from, into)` for each duplicate with the kept contact it is one with (its spring moves there:
// a contact passing over a seam keeps its spring).
constexpr int maxWallContacts = 32;
constexpr double wallPassThrough = 0.9;  // overlap / radius at which a wall contact is reported as trouble
constexpr double sharedVertexTolerance = 1e-6;  // of a wall's size
struct WallTouch {
  std::uint32_t slot;
  geometry::ClosestPoint closest;
  double distance;
};
template <class Apart, class Merge>
inline int findWallTouches(const Vec3& x, double r, const WallList& walls, std::uint32_t begin, std::uint32_t end,
                           const std::vector<geometry::Wall>& geometry, WallTouch* touches, Apart&& apart,
                           Merge&& merge) {
  int touching = 0;
  for (std::uint32_t k = begin; k < end && touching < maxWallContacts; ++k) {
    const auto closest = geometry[walls.wall[k]].closestPoint(x);
    const double d2 = (closest.point - x).squaredNorm();
    if (closest.signedHeight > 0.0 && d2 < r * r)
      touches[touching++] = {k, closest, std::sqrt(d2)};
    else
      apart(k);
  }
  if (touching < 2) [[likely]]
    return touching;
  auto wallOf = [&](const WallTouch& t) -> const geometry::Wall& { return geometry[walls.wall[t.slot]]; };
  auto tolerance = [&](const WallTouch& a, const WallTouch& b) {
    return 1e-9 * r + sharedVertexTolerance * std::max(wallOf(a).size(), wallOf(b).size());
  };
  // c is one contact with o: c's point lies on o, and o is flat with c's wall or bends away from it.
  auto sameContact = [&](const WallTouch& c, const WallTouch& o, double tol) {
    return wallOf(o).contains(c.closest.point, tol) && !(wallOf(c).heightAbove(wallOf(o).centroid()) > tol);
  };
  bool duplicate[maxWallContacts];
  for (int t = 0; t < touching; ++t) {
    const WallTouch& c = touches[t];
    duplicate[t] = false;
    for (int u = 0; u < touching && !duplicate[t]; ++u) {
      if (u == t) continue;
      const WallTouch& o = touches[u];
      const double tol = tolerance(c, o);
      if (!sameContact(c, o, tol)) continue;
      // As near (within the tolerance): c goes when o is not one contact with c's wall (c is the edge of
      // o's face); when each is one with the other, the nearer stays, and of two exactly as near (the
      // same edge point seen from both) the earlier.
      const bool tie = o.distance <= c.distance + tol && o.distance >= c.distance - tol;
      duplicate[t] = o.distance < c.distance - tol ||
                     (tie && (!sameContact(o, c, tol) || o.distance < c.distance || (o.distance == c.distance && u < t)));
    }
  }
  WallTouch dropped[maxWallContacts];
  int kept = 0, droppedCount = 0;
  for (int t = 0; t < touching; ++t) {
    if (duplicate[t])
      dropped[droppedCount++] = touches[t];
    else
      touches[kept++] = touches[t];
  }
  // A duplicate is one contact with the nearest kept touch it is one with.
  for (int d = 0; d < droppedCount; ++d) {
    const WallTouch& c = dropped[d];
    int into = -1;
    for (int k = 0; k < kept; ++k)
      if (sameContact(c, touches[k], tolerance(c, touches[k])) &&
          (into < 0 || touches[k].distance < touches[into].distance))
        into = k;
    if (into >= 0)
      merge(c.slot, touches[into].slot);
    else
      apart(c.slot);
  }
  return kept;
}

#if defined(SILODEM_WIDE)
// The pair part of a particle's sum for a law that keeps levers, one entry per 256-bit register: the
// lever (force and lopsidedness) is one load, the partner's centre a masked one, the cross product three
// permutes; the sums run in the same order as one component at a time. With `rolling`, the pairs'
// rolling limits are summed into `rollingCapacity` too. With `forceAlone` the pairs keep the force alone
// (PairList::leversKept: one radius) and each share is 1/2, the same bits as a lopsidedness of 0.
template <bool rolling, bool forceAlone>
inline void sumLeversWide(const PairList& pairs, std::uint32_t begin, std::uint32_t end, const Vec3& centre,
                          const std::uint32_t* const partnerOf[2], const double* position, Vec3& force,
                          Vec3& torque, double& rollingCapacity) {
  const __m256d x = _mm256_maskz_loadu_pd(0x7, centre.data());
  const __m256d half = _mm256_set1_pd(0.5);
  __m256d f = _mm256_setzero_pd(), tRotated = _mm256_setzero_pd();  // the torque's (y, z, x)
  for (std::uint32_t k = begin; k < end; ++k) {
    const PairSide side = pairs.entries[k];
    const std::uint32_t p = side.pair();
    if constexpr (rolling) rollingCapacity += pairs.rollingLimit[p];
    const __m256d kept = forceAlone ? _mm256_maskz_loadu_pd(0x7, pairs.force[p].data())
                                   : _mm256_loadu_pd(pairs.lever[p].force.data());
    // ± the kept force: its sign bits flipped for the second side (exactly sign() times it)
    const __m256d onThis =
        _mm256_xor_pd(kept, _mm256_castsi256_pd(_mm256_set1_epi64x(static_cast<long long>(side.signBit()))));
    f = _mm256_add_pd(f, onThis);  // lane 3 gathers ± lopsidedness, unread
    const __m256d toPartner =
        _mm256_sub_pd(_mm256_maskz_loadu_pd(0x7, position + 3 * std::size_t{partnerOf[side.isSecond()][p]}), x);
    // a × b = (a b_yzx − a_yzx b)_yzx
    const __m256d aRotated = _mm256_permute4x64_pd(toPartner, _MM_SHUFFLE(3, 0, 2, 1));
    const __m256d bRotated = _mm256_permute4x64_pd(onThis, _MM_SHUFFLE(3, 0, 2, 1));
    const __m256d crossRotated = _mm256_fmsub_pd(toPartner, bRotated, _mm256_mul_pd(aRotated, onThis));
    // the side's share of the lever arm: (1 ± s)/2, ± s in lane 3 of onThis
    const __m256d share =
        forceAlone ? half : _mm256_fmadd_pd(half, _mm256_permute4x64_pd(onThis, _MM_SHUFFLE(3, 3, 3, 3)), half);
    // the sum of the rotated is the rotated sum, lane by lane
    tRotated = _mm256_fmadd_pd(share, crossRotated, tRotated);
  }
  const __m256d t = _mm256_permute4x64_pd(tRotated, _MM_SHUFFLE(3, 0, 2, 1));
  alignas(32) double out[8];
  _mm256_store_pd(out, f);
  _mm256_store_pd(out + 4, t);
  force = Vec3(out[0], out[1], out[2]);
  torque = Vec3(out[4], out[5], out[6]);
}
#endif

// Pass 2, per particle: the sum of its pair forces (the active parts of its entries, settleActiveParts),
// then its wall contacts, in the canonical order (summation_order.hpp), wall contacts as findWallTouches
// keeps them. With `sampleStress`, each wall contact's force is also binned by height (a step of the
// wall-stress average); with `movingWalls`, the walls' velocities (by wall) enter the relative velocity.
// Each a separate instantiation, so the loop without them stays as lean. `dt` bounds the rolling torque
// (what stops a spin within one step). The step's closing half-kick follows in the next kick-drift pass
// (integrate::halfKick). The force on each wall is summed into `wallForce` (exactly: three exact sums a
// contact) only when it is given: at the steps whose wall forces someone reads, not at every step.
template <class Law, bool sampleStress = false, bool movingWalls = false>
void gatherForces(particles::ParticleStore& s, PairList& pairs, WallList& walls,
                  const std::vector<geometry::Wall>& geometry, const ParamTable& table, double slipDuration, double dt,
                  std::vector<std::array<ExactSum, 3>>* wallForce, ForceReport& report,
                  WallStressSums* stress = nullptr, std::span<const geometry::WallVelocity> wallVelocity = {}) {
  using Normal = typename Law::Normal;
  WallTouch touches[maxWallContacts];
  if (wallForce)
    for (auto& w : *wallForce) w = {};
  const std::size_t count = s.owned;  // ghosts' forces are their owners' business
  const bool firstSinceBuild = !pairs.activePartsSettled;
  settleActiveParts(s, pairs);
  refill(pairs.inFlightBlocks, ((count + 7) / 8 + 63) / 64, std::uint64_t{0});  // a bit a block of eight
  const std::uint32_t* const partnerOf[2] = {pairs.b.data(), pairs.a.data()};  // by side: the first's is b
  // No pair touched since the lists' first evaluation and no wall candidate (grains in flight, rattlers):
  // the zeros the sums below would give. In flight now, in flight since the build: their zeros stand.
  auto inFlight = [&](std::size_t k) { return pairs.start[k] == pairs.activeEnd[k] && walls.start[k] == walls.start[k + 1]; };
  // Of the particles [from, from + 8) within `lanes`, those in flight, eight at once (a stream's grains lie
  // side by side in cell order, and a test each would mispredict at the stream's edges).
  auto inFlightLanes = [&](std::size_t from, unsigned lanes) {
#if defined(SILODEM_WIDE)
    const auto mask = static_cast<__mmask8>(lanes);
    const __m256i start = _mm256_maskz_loadu_epi32(mask, pairs.start.data() + from);
    const __m256i activeEnd = _mm256_maskz_loadu_epi32(mask, pairs.activeEnd.data() + from);
    const __m256i wallsFrom = _mm256_maskz_loadu_epi32(mask, walls.start.data() + from);
    const __m256i wallsTo = _mm256_maskz_loadu_epi32(mask, walls.start.data() + from + 1);
    return static_cast<unsigned>(
        _mm256_mask_cmpeq_epu32_mask(_mm256_mask_cmpeq_epu32_mask(mask, start, activeEnd), wallsFrom, wallsTo));
#else
    unsigned found = 0;
    for (unsigned lane = 0; lane < 8; ++lane)
      if ((lanes >> lane & 1) && inFlight(from + lane)) found |= 1u << lane;
    return found;
#endif
  };
  const bool leversKept = pairs.leversKept();
  for (std::size_t i = 0; i < count; ++i) {
    if (i % 8 == 0) {
      // a block of eight all in flight is flagged (the last owned block counts whole: its other lanes are
      // masked in the kick)
      const unsigned lanes = count - i >= 8 ? 0xffu : (1u << (count - i)) - 1;
      if (inFlightLanes(i, lanes) == lanes) {
        const std::size_t end = std::min(i + 8, count);
        if (firstSinceBuild) integrate::clearInFlight<Law::needsRotation>(s, i, end);
        const std::size_t block = i / 8;
        pairs.inFlightBlocks[block / 64] |= std::uint64_t{1} << (block % 64);
        i = end - 1;
        continue;
      }
    }
    if (inFlight(i)) {
      if (firstSinceBuild) integrate::clearInFlight<Law::needsRotation>(s, i, i + 1);
      continue;
    }
    Vec3 f = Vec3::Zero();
    Vec3 torque = Vec3::Zero();
    double rollingCapacity = 0.0;
    const double r = s.radius[i];
    const Vec3& x = s.position[i];
#if defined(SILODEM_WIDE)
    if constexpr (keepsLever<Law>) {
      if (leversKept)
        sumLeversWide<Law::Rolling::onOwnSpin, false>(pairs, pairs.start[i], pairs.activeEnd[i], x, partnerOf,
                                                      s.position.data()->data(), f, torque, rollingCapacity);
      else
        sumLeversWide<Law::Rolling::onOwnSpin, true>(pairs, pairs.start[i], pairs.activeEnd[i], x, partnerOf,
                                                     s.position.data()->data(), f, torque, rollingCapacity);
    } else  // the loop below
#endif
    for (std::uint32_t k = pairs.start[i]; k < pairs.activeEnd[i]; ++k) {
      const PairSide side = pairs.entries[k];
      const std::uint32_t p = side.pair();
      if constexpr (Law::Rolling::onOwnSpin) rollingCapacity += pairs.rollingLimit[p];
      if constexpr (keepsLever<Law>) {
        const double sign = side.sign();  // ± exactly, without a branch the sides would mispredict
        const Vec3 onThis = sign * (leversKept ? pairs.lever[p].force : pairs.force[p]);
        f += onThis;
        torque += pairTorque(s.position[partnerOf[side.isSecond()][p]] - x, onThis, sign,
                             leversKept ? pairs.lever[p].lopsided : 0.0);
      } else if constexpr (keepsBothTorques<Law>) {
        const auto& action = pairs.action[p];
        if (side.isSecond()) {
          f -= action.force;
          torque += action.torqueB;
        } else {
          f += action.force;
          torque += action.torqueA;
        }
      } else {
        f += side.sign() * pairs.force[p];
      }
    }
    if (walls.start[i] != walls.start[i + 1]) {
      const int touching =
          findWallTouches(
              x, r, walls, walls.start[i], walls.start[i + 1], geometry, touches,
              [&](std::uint32_t slot) {
                if constexpr (Law::hasHistory) walls.spring[slot].setZero();
                if constexpr (Law::hasRollingHistory) walls.rollingSpring[slot].setZero();
              },
              [&](std::uint32_t from, std::uint32_t into) {
                if constexpr (Law::hasHistory) {
                  if (walls.spring[into].isZero(0.0)) walls.spring[into] = walls.spring[from];
                  walls.spring[from].setZero();
                }
                if constexpr (Law::hasRollingHistory) {
                  if (walls.rollingSpring[into].isZero(0.0)) walls.rollingSpring[into] = walls.rollingSpring[from];
                  walls.rollingSpring[from].setZero();
                }
              });
      for (int t = 0; t < touching; ++t) {
        const WallTouch& c = touches[t];
        const std::uint32_t w = walls.wall[c.slot];
        const Vec3 n = (c.closest.point - x) / c.distance;  // from the centre towards the wall
        const double overlap = r - c.distance;
        const PairParams& params = table.of(s.material[i], geometry[w].material());
        const ContactForce fw =
            evaluateContact<Law>(params, Normal::pairStiffness(params, r), n, overlap,
                                 wallRelativeVelocity<Law, movingWalls>(s, static_cast<std::uint32_t>(i), n, c.distance,
                                                                        movingWalls ? &wallVelocity[w] : nullptr,
                                                                        c.closest.point),
                                 slipDuration, Law::hasHistory ? &walls.spring[c.slot] : nullptr);
        if constexpr (Law::needsRotation) torque += c.distance * fw.turning;
        if constexpr (Law::hasRollingHistory)
          torque += Law::Rolling::torque(params, n,
                                         movingWalls ? Vec3(s.angularVelocity[i] - wallVelocity[w].angular)
                                                     : Vec3(s.angularVelocity[i]),
                                         Normal::tangentStiffness(Normal::pairStiffness(params, r), overlap),
                                         r, fw.normal, inertiaAboutContact(s, static_cast<std::uint32_t>(i), r), slipDuration,
                                         walls.rollingSpring[c.slot]);
        if constexpr (Law::Rolling::onOwnSpin) rollingCapacity += Law::Rolling::capacity(params, r, fw.normal);
        f += fw.onA;
        if (wallForce)
          for (int axis = 0; axis < 3; ++axis) (*wallForce)[w][axis].add(-fw.onA[axis]);
        if constexpr (sampleStress) stress->add(w, geometry[w], c.closest.point, -fw.onA, params.friction);
        ++report.wallContacts;
        // A wall contact ends once the centre is behind the wall, at an overlap of one radius, so a sphere
        // pressed through a wall slowly would never show a deeper one: it counts as trouble within a
        // tenth of a radius of that (the ratio 1 at overlap = wallPassThrough r).
        if (overlap > wallPassThrough * r) [[unlikely]]
          report.noteOverlap(overlap / (wallPassThrough * r), static_cast<std::uint32_t>(i), ForceReport::Partner::Wall,
                             w);
      }
    }
    s.force[i] = f;
    if constexpr (Law::Rolling::onOwnSpin)
      torque += Law::Rolling::torque(s.angularVelocity[i], torque, rollingCapacity, dt * s.inverseInertia(i));
    if constexpr (Law::needsRotation) s.torque[i] = torque;
  }
}

// The contacts of the last force evaluation, for snapshots and pictures: each touching pair whose
// lower-id particle is owned here (each pair once over all ranks) and each owned particle's wall
// contacts, with their normal force; and every owned particle's contact count (pairs and walls).
struct ContactRecords {
  struct Pair {
    std::uint32_t a, b;  // slots, a the lower id
    double normalForce;  // N, pressing the two apart
  };
  struct Wall {
    std::uint32_t particle, wall;
    Vec3 point;          // the contact point on the wall
    double normalForce;  // N, pressing into the wall
  };
  std::vector<Pair> pairs;
  std::vector<Wall> walls;
  std::vector<std::int32_t> count;  // per owned particle
};

// Evaluated as the force passes evaluate them, on copies of the springs (nothing changes);
// `wallVelocity` by wall, empty when the walls are at rest.
template <class Law>
void recordContacts(const particles::ParticleStore& s, const PairList& pairs, const WallList& walls,
                    const std::vector<geometry::Wall>& geometry, const ParamTable& table, ContactRecords& out,
                    std::span<const geometry::WallVelocity> wallVelocity = {}) {
  using Normal = typename Law::Normal;
  out.pairs.clear();
  out.walls.clear();
  out.count.assign(s.owned, 0);
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    if (!pairs.touches(p)) continue;
    const std::uint32_t i = pairs.a[p], j = pairs.b[p];
    if (j < s.owned) ++out.count[j];
    if (i >= s.owned) continue;
    ++out.count[i];
    const Vec3 d = s.position[j] - s.position[i];
    const PairContact c = pairContact(d, d.squaredNorm(), s.radius[i], s.radius[j]);
    Vec3 spring = Law::hasHistory ? pairs.spring[p] : Vec3::Zero();
    const PairParams& params = table.of(s.material[i], s.material[j]);
    const double kn = Law::Normal::pairStiffness(params, s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]));
    const ContactForce f =
        evaluateContact<Law>(params, kn, c.normal, c.overlap, pairRelativeVelocity<Law>(s, i, j, c), 0.0, &spring);
    out.pairs.push_back({i, j, f.normal});
  }
  WallTouch touches[maxWallContacts];
  for (std::uint32_t i = 0; i < s.owned; ++i) {
    const Vec3& x = s.position[i];
    const double r = s.radius[i];
    const int touching =
        findWallTouches(x, r, walls, walls.start[i], walls.start[i + 1], geometry, touches, [](std::uint32_t) {},
                        [](std::uint32_t, std::uint32_t) {});
    for (int t = 0; t < touching; ++t) {
      const WallTouch& c = touches[t];
      const std::uint32_t w = walls.wall[c.slot];
      const Vec3 n = (c.closest.point - x) / c.distance;
      const PairParams& params = table.of(s.material[i], geometry[w].material());
      Vec3 spring = Law::hasHistory ? walls.spring[c.slot] : Vec3::Zero();
      const Vec3 relative = wallVelocity.empty()
                                ? wallRelativeVelocity<Law, false>(s, i, n, c.distance, nullptr, c.closest.point)
                                : wallRelativeVelocity<Law, true>(s, i, n, c.distance, &wallVelocity[w], c.closest.point);
      const ContactForce f =
          evaluateContact<Law>(params, Normal::pairStiffness(params, r), n, r - c.distance, relative, 0.0, &spring);
      out.walls.push_back({i, w, c.closest.point, f.normal});
      ++out.count[i];
    }
  }
}

}  // namespace silodem::contact
