#include "silodem/run/world.hpp"

#include <cmath>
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

void World::rebuild() {
  const auto begin = std::chrono::steady_clock::now();
  contact::SavedSprings saved;
  if (hasHistory) saved = haveSaved_ ? std::move(savedSprings_) : contact::saveSprings(store, pairs, wallContacts);
  haveSaved_ = false;
  savedSprings_ = {};

  // Leaving the domain ends a particle's life; sorting by cell puts neighbours next to each other in memory.
  const double cutoff = 2.0 * largestRadius + skin;
  if (cutoff != gridCutoff_) {
    grid = geometry::CellGrid(domainMin, domainMax, cutoff);
    gridCutoff_ = cutoff;
  }
  grid.bin(store.position);
  std::vector<std::uint32_t> order;
  order.reserve(store.size());
  for (std::uint32_t i : grid.order()) {
    const Vec3& x = store.position[i];
    if ((x.array() >= domainMin.array()).all() && (x.array() <= domainMax.array()).all()) order.push_back(i);
  }
  removedCount += static_cast<std::int64_t>(store.size() - order.size());
  store.permute(order);
  grid.bin(store.position);
  store.positionAtRebuild = store.position;

  contact::buildPairList(store, grid, skin, pairs);
  contact::buildWallList(store, grid, walls, skin, wallContacts);
  if (hasHistory) contact::restoreSprings(store, saved, pairs, wallContacts);
  if (preparePairs) preparePairs(*this);
  ++rebuildCount;
  needsRebuild = false;
  times.neighbour += std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
}

ExactSum World::kineticEnergySum() const {
  ExactSum energy;
  for (std::size_t i = 0; i < store.size(); ++i) {
    energy.add(0.5 * store.velocity[i].squaredNorm() / store.inverseMass[i]);
    if (store.rotates) energy.add(0.5 * store.angularVelocity[i].squaredNorm() / store.inverseInertia[i]);
  }
  return energy;
}

void World::failFastParticle(std::uint32_t i, double step) const {
  std::ostringstream out;
  out.precision(6);
  out << "t = " << time() << " s (step " << this->step << "): particle " << store.id[i] << " at "
      << formatVector(store.position[i]);
  if (!std::isfinite(step) || !store.position[i].allFinite() || !store.velocity[i].allFinite()) {
    out << " has a non-finite position or velocity (NaN or infinity). Likely cause: dt = " << dt
        << " s is too large for the contact stiffness (run `silodem check` for the stable step), or particles "
           "were created overlapping; reduce dt or soften the contacts.";
  } else {
    out << " moved " << step << " m in one step at " << store.velocity[i].norm()
        << " m/s, more than a link cell (" << grid.smallestEdge()
        << " m). Likely cause: an explosive contact (dt too large, particles created overlapping) or an "
           "initial velocity too high for dt = "
        << dt << " s; reduce dt or check the create stages.";
  }
  throw RunError(out.str());
}

void World::failDeepOverlap(const contact::ForceReport& report) const {
  const std::uint32_t i = report.deepestParticle;
  std::ostringstream out;
  out.precision(6);
  out << "t = " << time() << " s (step " << step << "): particle " << store.id[i] << " at "
      << formatVector(store.position[i]) << " overlaps ";
  if (report.deepestPartner >= 0)
    out << "particle " << store.id[static_cast<std::size_t>(report.deepestPartner)] << " at "
        << formatVector(store.position[static_cast<std::size_t>(report.deepestPartner)]);
  else
    out << "wall '" << wallNames[static_cast<std::size_t>(-report.deepestPartner - 2)] << "'";
  out << " by " << report.deepestRatio
      << " of its radius (more than a radius deep). Likely cause: contacts too soft for the load or the impact "
         "speed, or dt = "
      << dt << " s too large; raise youngs_modulus / normal_stiffness or reduce dt.";
  throw RunError(out.str());
}

}  // namespace silodem::run
