#include "silodem/run/world.hpp"

#include <cmath>
#include <sstream>

#include "silodem/core/error.hpp"

namespace silodem::run {

namespace {

using Clock = std::chrono::steady_clock;

std::string formatVector(const Vec3& v) {
  std::ostringstream out;
  out.precision(6);
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ") m";
  return out.str();
}

// Blocks of this many cells a side: small enough to balance silos, large enough for METIS to be quick.
constexpr int blockEdgeCells = 4;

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

void World::setUpGrid() {
  grid = geometry::CellGrid(domainMin, domainMax, 2.0 * largestRadius + skin);
  if (context && context->size() > 1) domains = std::make_unique<parallel::Decomposition>(*context, grid, blockEdgeCells);
  if (context) stepReduction = std::make_unique<parallel::BackgroundMax>(*context);
}

void World::beginChange() {
  if (!haveSaved_) {
    if (hasHistory) savedSprings_ = contact::saveSprings(store, pairs, wallContacts);
    haveSaved_ = true;
  }
  store.dropGhosts();
  needsRebuild = true;
  forcesStale = true;
}

void World::rebalanceIfNeeded() {
  // Work per block: each particle and each of its candidate pairs from the last build.
  std::vector<std::int64_t> work(domains->blockCount(), 0);
  for (std::uint32_t i = 0; i < store.owned; ++i) {
    const std::int64_t pairsOfParticle =
        i + 1 < pairs.start.size() ? static_cast<std::int64_t>(pairs.start[i + 1] - pairs.start[i]) : 0;
    work[domains->blockOfCell(grid.cellOf(store.position[i]))] += 1 + pairsOfParticle;
  }
  context->sumInPlace(work);
  auto measure = [&] {
    std::vector<std::int64_t> perRank(domains->ranks(), 0);
    for (std::size_t b = 0; b < work.size(); ++b) perRank[domains->rankOfBlock()[b]] += work[b];
    std::int64_t total = 0, most = 0;
    for (auto w : perRank) {
      total += w;
      most = std::max(most, w);
    }
    return total > 0 ? static_cast<double>(most) * domains->ranks() / static_cast<double>(total) : 1.0;
  };
  imbalance = measure();
  peakImbalance = std::max(peakImbalance, imbalance);
  if (imbalance > rebalanceThreshold) {
    // Blocks are coarse: when a new partition would not do clearly better, keep the old one rather
    // than migrate for nothing at every rebuild.
    const std::vector<int> previous = domains->rankOfBlock();
    domains->partition(work);
    const double balanced = measure();
    if (balanced < 0.98 * imbalance) {
      imbalance = balanced;
      ++rebalanceCount;
    } else {
      domains->assign(previous);
    }
  }
}

void World::rebuild() { rebuild(false); }

// A restored World's lists are built as they were at its last rebuild: at the positions of then (the
// same candidates, the same ghosts), and without removing anyone or moving the reference positions, so
// the next rebuild falls on the same step as in the uninterrupted run.
void World::rebuildAfterRestore(contact::SavedSprings springs) {
  savedSprings_ = std::move(springs);
  haveSaved_ = true;
  std::swap(store.position, store.positionAtRebuild);
  rebuild(true);
  std::swap(store.position, store.positionAtRebuild);
  // The ghosts were copied at the old positions.
  if (domains) {
    halo.start(store);
    halo.finish(store);
  }
  forcesStale = false;
}

void World::rebuild(bool restoring) {
  const auto begin = Clock::now();
  contact::SavedSprings saved;
  if (haveSaved_)
    saved = std::move(savedSprings_);
  else if (hasHistory)
    saved = contact::saveSprings(store, pairs, wallContacts);
  haveSaved_ = false;
  savedSprings_ = {};
  store.dropGhosts();

  // Leaving the domain ends a particle's life.
  std::vector<std::uint32_t> inside;
  inside.reserve(store.owned);
  for (std::uint32_t i = 0; i < store.owned; ++i) {
    const Vec3& x = store.position[i];
    if (restoring || ((x.array() >= domainMin.array()).all() && (x.array() <= domainMax.array()).all())) inside.push_back(i);
  }
  if (inside.size() != store.owned) {
    noteRemoved(inside);
    store.permute(inside);
  }

  const auto communicationBegin = Clock::now();
  if (domains) {
    if (!restoring) rebalanceIfNeeded();
    migratedCount += parallel::migrate(store, saved, *domains);
  }
  const auto communicationEnd = Clock::now();

  // Sorting by cell puts neighbours next to each other in memory.
  grid.bin(std::span<const Vec3>(store.position.data(), store.owned));
  store.permute(grid.order());
  if (domains) halo.build(store, *domains, grid);
  grid.bin(store.position);
  if (!restoring) store.positionAtRebuild = store.position;

  contact::buildPairList(store, grid, skin, pairs);
  contact::buildWallList(store, grid, walls, skin, wallContacts);
  if (hasHistory) contact::restoreSprings(store, saved, pairs, wallContacts);
  if (preparePairs) preparePairs(*this);
  ++rebuildCount;
  needsRebuild = false;
  const double communication = std::chrono::duration<double>(communicationEnd - communicationBegin).count();
  times.communication += communication;
  times.neighbour += std::chrono::duration<double>(Clock::now() - begin).count() - communication;
}

std::vector<Vec3> World::wallForces() const {
  std::vector<Vec3> forces;
  for (auto sums : wallForceSums) forces.emplace_back(sums[0].value(), sums[1].value(), sums[2].value());
  return forces;
}

ExactSum World::kineticEnergySum() const {
  ExactSum energy;
  for (std::size_t i = 0; i < store.owned; ++i) {
    energy.add(0.5 * store.velocity[i].squaredNorm() / store.inverseMass[i]);
    if (store.rotates) energy.add(0.5 * store.angularVelocity[i].squaredNorm() / store.inverseInertia[i]);
  }
  return energy;
}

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
    out << " moved " << step << " m in one step at " << store.velocity[i].norm()
        << " m/s, more than a link cell (" << grid.smallestEdge()
        << " m). Likely cause: an explosive contact (dt too large, particles created overlapping) or an "
           "initial velocity too high for dt = "
        << dt << " s; reduce dt or check the create stages.";
  }
  return out.str();
}

std::string World::describeDeepOverlap(const contact::ForceReport& report) const {
  const std::uint32_t i = report.deepestParticle;
  std::ostringstream out;
  out.precision(6);
  out << "t = " << time() << " s (step " << step << "): particle " << store.id[i] << " at "
      << formatVector(store.position[i]) << " overlaps ";
  if (report.deepestPartner >= 0)
    out << "particle " << store.id[static_cast<std::size_t>(report.deepestPartner)] << " at "
        << formatVector(store.position[static_cast<std::size_t>(report.deepestPartner)]) << " by "
        << report.deepestRatio << " of its radius (more than a radius deep).";
  else
    out << "wall '" << wallNames[static_cast<std::size_t>(-report.deepestPartner - 2)] << "' by "
        << report.deepestRatio * contact::wallPassThrough
        << " of its radius (about to pass through the wall).";
  out << " Likely cause: contacts too soft for the load or the impact speed, or dt = "
      << dt << " s too large; raise youngs_modulus / normal_stiffness or reduce dt.";
  return out.str();
}

}  // namespace silodem::run
