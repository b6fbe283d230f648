// Rebuilding the contact lists: removal of particles that left the domain, migration and rebalancing,
// the spatial sort, the ghosts, the link cells and the candidate lists, the springs carried over.
#include <algorithm>
#include <chrono>

#include "silodem/run/world.hpp"

namespace silodem::run {

namespace {

using Clock = std::chrono::steady_clock;

// Blocks of this many cells a side: small enough to balance silos, large enough for METIS to be quick.
constexpr int blockEdgeCells = 4;

}  // namespace

void World::setUpGrid() {
  grid = geometry::CellGrid(domainMin, domainMax, 2.0 * largestRadius + skin);
  // One rank runs the decomposition, the halo and migration like many: with no neighbours to send to.
  domains = std::make_unique<parallel::Decomposition>(*context, grid, blockEdgeCells);
}

void World::saveSpringsAndDropGhosts() {
  if (!springsForRebuild_) {
    contact::releasePairActions(pairs);
    springsForRebuild_ = hasHistory ? contact::saveSprings(store, pairs, wallContacts) : contact::SavedSprings{};
  }
  store.dropGhosts();
  needsRebuild = true;
  forcesStale = true;
}

void World::balanceBeforeCreating(std::span<const std::int64_t> incoming) {
  if (domains->ranks() == 1) return;
  rebalanceWait_ = 0;  // new work: what earlier attempts found says nothing about it
  rebalanceIfNeeded(incoming);
}

void World::rebalanceIfNeeded(std::span<const std::int64_t> incoming) {
  if (domains->ranks() == 1) return;  // balanced as it stands (imbalance and its peak stay 1)
  // Work per block: each particle and each of its candidate pairs from the last build, and each
  // particle about to be created.
  std::vector<std::int64_t> work(domains->blockCount(), 0);
  for (std::uint32_t i = 0; i < store.owned; ++i) {
    const std::int64_t pairsOfParticle =
        i + 1 < pairs.start.size() ? static_cast<std::int64_t>(pairs.start[i + 1] - pairs.start[i]) : 0;
    work[domains->blockOf(store.position[i])] += 1 + pairsOfParticle;
  }
  context->sumInPlace(work);
  for (std::size_t b = 0; b < incoming.size(); ++b) work[b] += incoming[b];
  auto measure = [&](const std::vector<int>& rankOfBlock) {
    std::vector<std::int64_t> perRank(domains->ranks(), 0);
    for (std::size_t b = 0; b < work.size(); ++b) perRank[rankOfBlock[b]] += work[b];
    std::int64_t total = 0, most = 0;
    for (auto w : perRank) {
      total += w;
      most = std::max(most, w);
    }
    return total > 0 ? static_cast<double>(most) * domains->ranks() / static_cast<double>(total) : 1.0;
  };
  imbalance = measure(domains->rankOfBlock());
  peakImbalance = std::max(peakImbalance, imbalance);
  if (imbalance > rebalanceThreshold && rebalanceWait_ > 0) {
    --rebalanceWait_;
  } else if (imbalance > rebalanceThreshold) {
    // Blocks are coarse: when a new partition would not do clearly better, keep the old one rather
    // than migrate for nothing, and try again only after twice as many rebuilds as last time (up to
    // 64): under a pouring source the lists are rebuilt every few steps, and the work may stay
    // where no partition of blocks can spread it.
    const std::vector<int> balancedMap = domains->balancedMap(work);
    const double balanced = measure(balancedMap);
    if (balanced < 0.98 * imbalance) {
      domains->assign(balancedMap);
      imbalance = balanced;
      ++rebalanceCount;
      rebalanceBackoff_ = 0;
    } else {
      rebalanceBackoff_ = std::min(2 * rebalanceBackoff_ + 1, 64);
      rebalanceWait_ = rebalanceBackoff_;
    }
  }
}

void World::rebuild(Rebuild mode) {
  const bool restoring = mode == Rebuild::AsAtCheckpoint;
  // A restored World's lists are built at the reference positions of its last rebuild, without removing
  // anyone or moving the references; its particles go back to where they are afterwards, by id.
  std::vector<std::pair<ParticleId, Vec3>> positionNow;
  if (restoring) {
    positionNow.reserve(store.owned);
    for (std::size_t i = 0; i < store.owned; ++i) {
      positionNow.emplace_back(store.id[i], store.position[i]);
      store.position[i] = store.positionAtRebuild[i].cast<double>();
    }
    std::sort(positionNow.begin(), positionNow.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
    motions.placeAsAtRebuild(walls);
  }
  const auto begin = Clock::now();
  contact::releasePairActions(pairs);
  contact::SavedSprings saved;
  if (springsForRebuild_)
    saved = std::move(*springsForRebuild_);
  else if (hasHistory)
    saved = contact::saveSprings(store, pairs, wallContacts);
  springsForRebuild_.reset();
  contact::releaseSprings(pairs, wallContacts);
  store.dropGhosts();

  // Leaving the domain ends a particle's life; one that leaves faster than the scene can make it was
  // thrown out by an instability, which stops the run.
  auto staysInside = [&](std::uint32_t i) {
    const Vec3& x = store.position[i];
    if (restoring || ((x.array() >= domainMin.array()).all() && (x.array() <= domainMax.array()).all())) return true;
    const int face = exitFace(x);
    ++leftThroughFace[face];
    if (!(store.velocity[i].norm() <= ejectionSpeed) && !trouble) trouble = describeEjected(i, face);
    return false;
  };
  if (const auto inside = particles::slotsStaying(store.owned, staysInside)) {  // freed before the lists
    noteRemoved(*inside);
    store.permute(*inside, restoring);
  }

  const auto communicationBegin = Clock::now();
  if (!restoring) rebalanceIfNeeded();
  migratedCount += parallel::migrate(store, saved, *domains);
  const auto communicationEnd = Clock::now();

  // Sorting by cell puts neighbours next to each other in memory.
  grid.bin(std::span<const Vec3>(store.position.data(), store.owned));
  store.permute(grid.order(), restoring);  // what a particle does not carry is set afresh below and by the force pass
  halo.build(store, *domains);
  if (store.size() == store.owned)
    grid.renumberInOrder();  // no ghosts came
  else
    grid.bin(store.position);
  if (!restoring)
    for (std::size_t i = 0; i < store.size(); ++i) store.positionAtRebuild[i] = store.position[i].cast<float>();

  contact::buildPairList(store, grid, skin, pairs);
  contact::buildWallList(store, grid, walls, skin, wallContacts);
  grid.releaseParticles();
  if (hasHistory) contact::restoreSprings(store, saved, pairs, wallContacts, hasRollingHistory);
  if (restoring)
    motions.place(time(), dt, walls);
  else
    motions.noteRebuild(walls);
  ++rebuildCount;
  needsRebuild = false;
  const double communication = std::chrono::duration<double>(communicationEnd - communicationBegin).count();
  times.communication += communication;
  times.neighbour += std::chrono::duration<double>(Clock::now() - begin).count() - communication;
  if (restoring) {
    for (std::size_t i = 0; i < store.owned; ++i)
      store.position[i] = std::lower_bound(positionNow.begin(), positionNow.end(), store.id[i],
                                           [](const auto& entry, ParticleId id) { return entry.first < id; })
                              ->second;
    // The ghosts were copied at the old positions; the forces came with the checkpoint.
    halo.start(store);
    halo.finish(store);
    forcesStale = false;
  }
}

}  // namespace silodem::run
