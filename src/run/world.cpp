#include "silodem/run/world.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "silodem/core/error.hpp"

namespace silodem::run {

namespace {

std::string formatVector(const Vec3& v) {
  std::ostringstream out;
  out.precision(6);
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ") m";
  return out.str();
}

}  // namespace

void World::noteRadius(double radius) {
  if (radius > largestRadius) {
    largestRadius = radius;
    needsRebuild = true;
  }
}

void World::noteRemoved(const std::vector<std::uint32_t>& keep) {
  removedCount += static_cast<std::int64_t>(store.owned - keep.size());
  std::size_t next = 0;
  for (std::uint32_t i = 0; i < store.owned; ++i) {
    if (next < keep.size() && keep[next] == i) {
      ++next;
      continue;
    }
    removedMass.add(store.mass(i));
  }
}

std::vector<Vec3> World::wallForces() const {
  std::vector<Vec3> forces;
  for (auto sums : wallForceSums) forces.emplace_back(sums[0].value(), sums[1].value(), sums[2].value());
  return forces;
}

const std::vector<Vec3>& World::globalWallForces(std::span<const int> which) const {
  std::vector<ExactSum>& sums = wallSumBuffer_;
  sums.clear();
  for (int w : which) sums.insert(sums.end(), wallForceSums[w].begin(), wallForceSums[w].end());
  context->sumExact(sums);
  std::vector<Vec3>& forces = wallForceBuffer_;
  forces.assign(walls.size(), Vec3::Zero());
  for (std::size_t k = 0; k < which.size(); ++k)
    forces[which[k]] = Vec3(sums[3 * k].value(), sums[3 * k + 1].value(), sums[3 * k + 2].value());
  return forces;
}

std::vector<Vec3> World::globalWallForces() const {
  std::vector<int> all(walls.size());
  for (std::size_t w = 0; w < all.size(); ++w) all[w] = static_cast<int>(w);
  return globalWallForces(all);
}

ExactSum World::kineticEnergySum() const {
  ExactSum energy;
  for (std::size_t i = 0; i < store.owned; ++i) {
    const SphereInverses inverse = store.inverses(i);
    energy.add(0.5 * store.velocity[i].squaredNorm() / inverse.mass);
    if (store.rotates) energy.add(0.5 * store.angularVelocity[i].squaredNorm() / inverse.inertia);
  }
  return energy;
}

double World::globalKineticEnergy() const {
  ExactSum e = kineticEnergySum();
  context->sumExact({&e, 1});
  return e.value();
}

std::int64_t World::globalParticleCount() const { return context->sum(static_cast<std::int64_t>(store.owned)); }

void World::reportTrouble() {
  if (!context || context->size() == 1) {
    if (trouble) throw RunError(*trouble);
    return;
  }
  if (auto message = context->firstMessage(trouble)) throw RunError(*message);
}

std::string World::describeFastParticle(std::uint32_t i, double step) const {
  std::ostringstream out;
  out.precision(6);
  out << "t = " << time() << " s (step " << this->step << "): particle " << store.id[i] << " at "
      << formatVector(store.position[i]);
  if (!std::isfinite(step) || !store.position[i].allFinite() || !store.velocity[i].allFinite()) {
    out << " has a non-finite position or velocity (NaN or infinity). Likely cause: dt = " << dt
        << " s is too large for the contact stiffness (run `silodem check` for the stable step), or particles "
           "were created overlapping; reduce dt or soften the contacts.";
  } else {
    out << " moved " << step << " m in one step at " << store.velocity[i].norm() << " m/s, more than a link cell ("
        << grid.smallestEdge()
        << " m). Likely cause: an explosive contact (dt too large, particles created overlapping) or an "
           "initial velocity too high for dt = "
        << dt << " s; reduce dt or check the create stages.";
  }
  return out.str();
}

const char* World::faceName(int face) {
  static const char* const names[] = {"x min", "x max", "y min", "y max", "z min", "z max"};
  return names[face];
}

int World::exitFace(const Vec3& x) const {
  // The face it is farthest beyond, relative to the domain's size along that axis.
  int face = 0;
  double farthest = -std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    const double size = domainMax[axis] - domainMin[axis];
    const double below = (domainMin[axis] - x[axis]) / size, above = (x[axis] - domainMax[axis]) / size;
    if (below > farthest) farthest = below, face = 2 * axis;
    if (above > farthest) farthest = above, face = 2 * axis + 1;
  }
  return face;
}

std::string World::describeEjected(std::uint32_t i, int face) const {
  std::ostringstream out;
  out.precision(6);
  out << "t = " << time() << " s (step " << step << "): particle " << store.id[i] << " left the domain through its "
      << faceName(face) << " face at " << formatVector(store.position[i]) << " moving at " << store.velocity[i].norm()
      << " m/s, more than twice the fastest the scene can make a particle (" << 0.5 * ejectionSpeed
      << " m/s: the free fall across the domain plus the fastest created or poured): a numerical instability threw "
         "it out. Likely cause: dt = "
      << dt
      << " s too large for a dense packing (silodem check prints the stable range, and the parser warns above "
         "its dense-packing bound); reduce dt or soften the contacts.";
  return out.str();
}

std::string World::describeDeepOverlap(const contact::ForceReport& report) const {
  const std::uint32_t i = report.deepestParticle;
  std::ostringstream out;
  out.precision(6);
  out << "t = " << time() << " s (step " << step << "): particle " << store.id[i] << " at "
      << formatVector(store.position[i]) << " overlaps ";
  if (report.deepestPartnerKind == contact::ForceReport::Partner::Particle)
    out << "particle " << store.id[report.deepestPartner] << " at "
        << formatVector(store.position[report.deepestPartner]) << " by " << report.deepestRatio
        << " of its radius (more than a radius deep"
        << (store.position[i] == store.position[report.deepestPartner] ? "; their centres coincide" : "") << ").";
  else
    out << "wall '" << wallNames[report.deepestPartner] << "' by " << report.deepestRatio * contact::wallPassThrough
        << " of its radius (about to pass through the wall).";
  if (report.deepestPartnerKind == contact::ForceReport::Partner::Wall &&
      motions.moves(static_cast<int>(report.deepestPartner)))
    out << " The wall moves: it presses the particle against something that does not give way (another wall"
           " or a packed bed), or faster than its contacts can push the particle away; slow its [[motion]] or"
           " lower a servo's target or max_speed.";
  out << " Likely cause: contacts too soft for the load or the impact speed, or dt = " << dt
      << " s too large; raise youngs_modulus / normal_stiffness or reduce dt.";
  return out.str();
}

}  // namespace silodem::run
