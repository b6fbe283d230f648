#pragma once
// Force kernels, instantiated per contact law. They take the particle store and contact lists and know
// nothing of ranks or files.
#include <cstdint>
#include <vector>

#include "silodem/contact/contact_lists.hpp"
#include "silodem/core/exact_sum.hpp"
#include "silodem/contact/laws.hpp"
#include "silodem/contact/wall_stress.hpp"
#include "silodem/geometry/wall.hpp"
#include "silodem/particles/store.hpp"

namespace silodem::contact {

// Parameters by material pair; rows: first material, columns: second.
struct ParamTable {
  int columns = 0;
  std::vector<PairParams> entries;
  double timeStep = 0.0;  // s: the rolling torque is cut to what stops a spin within one step
  const PairParams& of(std::int32_t first, std::int32_t second) const {
    return entries[static_cast<std::size_t>(first) * columns + second];
  }
};

// What a force pass saw: contact count and the deepest overlap relative to the smaller radius, with
// where it was, so that trouble can be reported by particle.
struct ForceReport {
  std::int64_t pairContacts = 0;
  std::int64_t wallContacts = 0;
  double deepestRatio = 0.0;
  std::uint32_t deepestParticle = 0;
  std::int64_t deepestPartner = -1;  // particle slot, or -(wall + 2) for a wall
};

// kn of every candidate pair, when the list is built.
template <class Law>
void computePairStiffness(const particles::ParticleStore& s, PairList& pairs, const ParamTable& table) {
  pairs.stiffness.resize(pairs.size());
  if constexpr (Law::Rolling::active) pairs.rollingLimit.assign(pairs.size(), 0.0);
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const std::uint32_t i = pairs.a[p], j = pairs.b[p];
    const double ri = s.radius[i], rj = s.radius[j];
    pairs.stiffness[p] = Law::Normal::pairStiffness(table.of(s.material[i], s.material[j]), ri * rj / (ri + rj));
  }
}

// Pass 1: each candidate pair's force on its lower-id particle (and torques), spring advanced by
// springDt (0 re-evaluates forces without advancing the history, e.g. after a stage action); pairs
// [first, last) only, so that interior pairs can go while the ghosts are on their way.
// Flattened: the contact law and the vector algebra inline into the loop whatever the compiler's
// per-file inlining budget, which the nine compositions in one file would otherwise exhaust.
template <class Law>
[[gnu::flatten]] void computePairForces(const particles::ParticleStore& s, PairList& pairs, const ParamTable& table,
                       double springDt, ForceReport& report, std::size_t first = 0,
                       std::size_t last = static_cast<std::size_t>(-1)) {
  using Normal = typename Law::Normal;
  using Tangential = typename Law::Tangential;
  const std::size_t count = std::min(last, pairs.size());
  std::int64_t contacts = 0;
  for (std::size_t p = first; p < count; ++p) {
    const std::uint32_t i = pairs.a[p], j = pairs.b[p];
    const Vec3 d = s.position[j] - s.position[i];
    const double ri = s.radius[i], rj = s.radius[j];
    const double sumR = ri + rj;
    const double dist2 = d.squaredNorm();
    if (dist2 >= sumR * sumR) {
      if (pairs.touching[p]) {
        if constexpr (Law::needsRotation) {
          pairs.action[p] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
        } else {
          pairs.force[p].setZero();
        }
        if constexpr (Law::hasHistory) pairs.spring[p].setZero();  // the contact ended: drop its spring
        if constexpr (Law::Rolling::active) pairs.rollingLimit[p] = 0.0;
        pairs.touching[p] = 0;
      }
      continue;
    }
    pairs.touching[p] = 1;
    const double dist = std::sqrt(dist2);
    const Vec3 n = d * (1.0 / dist);  // from i to j
    const double overlap = sumR - dist;
    const PairParams& params = table.of(s.material[i], s.material[j]);
    Vec3 relative = s.velocity[j] - s.velocity[i];
    // Lever arms to the contact point, la + lb = dist, so angular momentum is conserved exactly.
    const double la = ri - 0.5 * overlap, lb = rj - 0.5 * overlap;
    if constexpr (Law::needsRotation)
      relative -= s.angularVelocity[j].cross(lb * n) + s.angularVelocity[i].cross(la * n);
    const double normalSpeed = relative.dot(n);
    const double normalForce = Normal::force(params, pairs.stiffness[p], overlap, -normalSpeed);
    if constexpr (Law::hasHistory) {
      const Vec3 slip = relative - normalSpeed * n;
      const Vec3 ft = Tangential::force(params, n, slip, normalForce, springDt, pairs.spring[p]);
      const Vec3 arm = n.cross(ft);
      pairs.action[p] = {ft - normalForce * n, la * arm, lb * arm};
      if constexpr (Law::Rolling::active) pairs.rollingLimit[p] = Law::Rolling::capacity(params, ri * rj / sumR, normalForce);
    } else {
      pairs.force[p] = -normalForce * n;
    }
    contacts += i < s.owned;  // a pair across ranks is counted by the owner of its lower id
    if (overlap > std::min(ri, rj)) [[unlikely]] {
      const double ratio = overlap / std::min(ri, rj);
      if (ratio > report.deepestRatio) {
        report.deepestRatio = ratio;
        report.deepestParticle = i;
        report.deepestPartner = j;
      }
    }
  }
  report.pairContacts += contacts;
}


// A particle's wall contacts: the candidates [begin, end) it touches, less those whose contact point lies
// on another touching wall that is nearer or as near (of two as near, each with its point on the other,
// the earlier stays), so that a sphere on an edge or vertex several walls share gets one contact. Fills
// `touches` in candidate order and returns how many; `apart(slot)` is called for each candidate that is
// not a contact (its spring goes).
constexpr int maxWallContacts = 32;
constexpr double wallPassThrough = 0.9;  // overlap / radius at which a wall contact is reported as trouble
struct WallTouch {
  std::uint32_t slot;
  geometry::ClosestPoint closest;
  double distance;
};
template <class Apart>
inline int findWallTouches(const Vec3& x, double r, const WallList& walls, std::uint32_t begin, std::uint32_t end,
                           const std::vector<geometry::Wall>& geometry, WallTouch* touches, Apart&& apart) {
  int touching = 0;
  for (std::uint32_t k = begin; k < end && touching < maxWallContacts; ++k) {
    const auto closest = geometry[walls.wall[k]].closestPoint(x);
    const double d2 = (closest.point - x).squaredNorm();
    if (closest.signedHeight > 0.0 && d2 < r * r)
      touches[touching++] = {k, closest, std::sqrt(d2)};
    else
      apart(k);
  }
  if (touching < 2) return touching;
  const double tolerance = 1e-9 * r;
  bool duplicate[maxWallContacts];
  for (int t = 0; t < touching; ++t) {
    const WallTouch& c = touches[t];
    duplicate[t] = false;
    for (int u = 0; u < touching && !duplicate[t]; ++u) {
      if (u == t) continue;
      const WallTouch& o = touches[u];
      if (!geometry[walls.wall[o.slot]].contains(c.closest.point, tolerance)) continue;
      // c's point lies on o. As near (within the tolerance): c goes unless o's point lies on c's wall as
      // well (the same edge point seen from both), where the earlier of the two stays.
      const bool tie = o.distance <= c.distance + tolerance && o.distance >= c.distance - tolerance;
      duplicate[t] = o.distance < c.distance - tolerance ||
                     (tie && (u < t || !geometry[walls.wall[c.slot]].contains(o.closest.point, tolerance)));
    }
  }
  int kept = 0;
  for (int t = 0; t < touching; ++t) {
    if (duplicate[t])
      apart(touches[t].slot);
    else
      touches[kept++] = touches[t];
  }
  return kept;
}

// Pass 2, per particle: the sum of its pair forces in partner-id order, then its wall contacts in wall
// order (the canonical order: the same bits whatever the traversal), as findWallTouches keeps them. With
// `stress`, each wall contact's
// force is also binned by height (a step of the wall-stress average); a separate instantiation, so
// the loop without it stays as lean as before.
template <class Law, bool sampleStress = false>
[[gnu::flatten]] void gatherForces(particles::ParticleStore& s, const PairList& pairs, WallList& walls,
                  const std::vector<geometry::Wall>& geometry, const ParamTable& wallTable, double springDt,
                  std::vector<std::array<ExactSum, 3>>& wallForce, ForceReport& report,
                  WallStressSums* stress = nullptr) {
  using Normal = typename Law::Normal;
  using Tangential = typename Law::Tangential;
  WallTouch touches[maxWallContacts];
  for (auto& w : wallForce) w = {};
  const std::size_t count = s.owned;  // ghosts' forces are their owners' business
  for (std::size_t i = 0; i < count; ++i) {
    Vec3 f = Vec3::Zero();
    Vec3 torque = Vec3::Zero();
    double rollingCapacity = 0.0;
    for (std::uint32_t k = pairs.start[i]; k < pairs.start[i + 1]; ++k) {
      const std::uint32_t e = pairs.entries[k];
      const std::uint32_t p = e >> 1;
      if constexpr (Law::Rolling::active) rollingCapacity += pairs.rollingLimit[p];
      if constexpr (Law::needsRotation) {
        const auto& action = pairs.action[p];
        if (e & 1u) {
          f -= action.force;
          torque += action.torqueB;
        } else {
          f += action.force;
          torque += action.torqueA;
        }
      } else {
        if (e & 1u)
          f -= pairs.force[p];
        else
          f += pairs.force[p];
      }
    }
    if (walls.start[i] != walls.start[i + 1]) {
      const Vec3& x = s.position[i];
      const double r = s.radius[i];
      const int touching = findWallTouches(x, r, walls, walls.start[i], walls.start[i + 1], geometry, touches,
                                           [&](std::uint32_t slot) {
                                             if constexpr (Law::hasHistory) walls.spring[slot].setZero();
                                           });
      for (int t = 0; t < touching; ++t) {
        const WallTouch& c = touches[t];
        const std::uint32_t w = walls.wall[c.slot];
        const Vec3 n = (c.closest.point - x) / c.distance;  // from the centre towards the wall
        const double overlap = r - c.distance;
        const PairParams& params = wallTable.of(s.material[i], geometry[w].material());
        Vec3 relative = -s.velocity[i];  // the wall's contact point relative to the particle's
        if constexpr (Law::needsRotation) relative -= s.angularVelocity[i].cross(c.distance * n);
        const double normalSpeed = relative.dot(n);
        const double normalForce = Normal::force(params, Normal::pairStiffness(params, r), overlap, -normalSpeed);
        Vec3 fw = -normalForce * n;
        if constexpr (Law::hasHistory) {
          const Vec3 slip = relative - normalSpeed * n;
          const Vec3 ft = Tangential::force(params, n, slip, normalForce, springDt, walls.spring[c.slot]);
          fw += ft;
          torque += c.distance * n.cross(ft);
          if constexpr (Law::Rolling::active) rollingCapacity += Law::Rolling::capacity(params, r, normalForce);
        }
        f += fw;
        for (int axis = 0; axis < 3; ++axis) wallForce[w][axis].add(-fw[axis]);
        if constexpr (sampleStress) stress->add(w, c.closest.point.z(), -fw);
        ++report.wallContacts;
        // A wall contact ends once the centre is behind the wall, at an overlap of one radius, so a sphere
        // pressed through a wall slowly would never show a deeper one: it counts as trouble within a
        // tenth of a radius of that (the ratio 1 at overlap = wallPassThrough r).
        if (overlap > wallPassThrough * r) [[unlikely]] {
          const double ratio = overlap / (wallPassThrough * r);
          if (ratio > report.deepestRatio) {
            report.deepestRatio = ratio;
            report.deepestParticle = static_cast<std::uint32_t>(i);
            report.deepestPartner = -static_cast<std::int64_t>(w) - 2;
          }
        }
      }
    }
    s.force[i] = f;
    if constexpr (Law::Rolling::active)
      torque += Law::Rolling::torque(s.angularVelocity[i], torque, rollingCapacity, wallTable.timeStep * s.inverseInertia[i]);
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

template <class Law>
void recordContacts(const particles::ParticleStore& s, const PairList& pairs, const WallList& walls,
                    const std::vector<geometry::Wall>& geometry, const ParamTable& wallTable, ContactRecords& out) {
  out.pairs.clear();
  out.walls.clear();
  out.count.assign(s.owned, 0);
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    if (!pairs.touching[p]) continue;
    const std::uint32_t i = pairs.a[p], j = pairs.b[p];
    const Vec3 n = (s.position[j] - s.position[i]).normalized();
    const Vec3& force = Law::needsRotation ? pairs.action[p].force : pairs.force[p];  // on i
    const double normalForce = -force.dot(n);
    if (i < s.owned) {
      ++out.count[i];
      out.pairs.push_back({i, j, normalForce});
    }
    if (j < s.owned) ++out.count[j];
  }
  WallTouch touches[maxWallContacts];
  for (std::uint32_t i = 0; i < s.owned; ++i) {
    const Vec3& x = s.position[i];
    const double r = s.radius[i];
    const int touching = findWallTouches(x, r, walls, walls.start[i], walls.start[i + 1], geometry, touches,
                                         [](std::uint32_t) {});
    for (int t = 0; t < touching; ++t) {
      const WallTouch& c = touches[t];
      const std::uint32_t w = walls.wall[c.slot];
      const Vec3 n = (c.closest.point - x) / c.distance;
      const PairParams& params = wallTable.of(s.material[i], geometry[w].material());
      const double normalSpeed = -s.velocity[i].dot(n);  // spin does not move the contact point along n
      const double normalForce =
          Law::Normal::force(params, Law::Normal::pairStiffness(params, r), r - c.distance, -normalSpeed);
      out.walls.push_back({i, w, c.closest.point, normalForce});
      ++out.count[i];
    }
  }
}

}  // namespace silodem::contact
