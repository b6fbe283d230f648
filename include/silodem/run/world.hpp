#pragma once
// Everything a step works on, on this rank. The Stepper for the scene's law advances it (stepper.hpp).
#include <array>
#include <chrono>
#include <limits>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "silodem/contact/contact_lists.hpp"
#include "silodem/contact/kernels.hpp"
#include "silodem/core/exact_sum.hpp"
#include "silodem/geometry/cell_grid.hpp"
#include "silodem/geometry/wall.hpp"
#include "silodem/io/checkpoint.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/parallel/decomposition.hpp"
#include "silodem/parallel/halo.hpp"
#include "silodem/particles/store.hpp"
#include "silodem/run/flow_sensors.hpp"
#include "silodem/run/wall_motions.hpp"
#include "silodem/scene/composition.hpp"
#include "silodem/scene/scene.hpp"

namespace silodem::run {

struct PhaseTimes {
  double force = 0.0, integrate = 0.0, neighbour = 0.0, communication = 0.0;  // s
  double pour = 0.0;  // s placing the particles sources pour (the rebuilds they cause count as neighbour)
};

// This rank's work so far, in counts that do not depend on the machine's speed (the scaling check).
struct WorkCounts {
  std::int64_t pairEvaluations = 0;  // pairs in the list, summed over steps
  std::int64_t ghostSteps = 0;       // ghosts held, summed over steps
};

struct World {
  double dt = 0.0;
  Vec3 gravity = Vec3::Zero();
  Vec3 domainMin = Vec3::Zero(), domainMax = Vec3::Zero();
  double skin = 0.0;                 // m
  double largestRadius = 0.0;        // m, sets the cell edge
  double rebalanceThreshold = 1.10;  // repartition when max/mean work per rank exceeds this

  const parallel::Context* context = nullptr;
  particles::ParticleStore store;
  std::vector<geometry::Wall> walls;
  std::vector<std::string> wallNames;
  WallMotions motions;  // none: the walls are at rest
  FlowSensors sensors;  // none: no [[sensor]]
  geometry::CellGrid grid;
  std::unique_ptr<parallel::Decomposition> domains;  // on one rank too: all blocks its own
  parallel::Halo halo;
  contact::PairList pairs;
  contact::WallList wallContacts;
  contact::ParamTable params;  // by (particle material, particle or wall material)
  bool hasHistory = false;
  bool hasRollingHistory = false;  // rolling springs between bodies (epsd)

  // N, on each wall by this rank's particles at the last step of the last advance (and at every step
  // with servo walls) or refresh of the forces: exact sums (the same bits in any order); wallForces()
  // gives their values.
  std::vector<std::array<ExactSum, 3>> wallForceSums;
  contact::WallStressSums wallStress;  // only when the scene asks for wall stress
  std::int64_t contactCount = 0;       // pair + wall contacts at the last force evaluation (this rank's)
  std::int64_t pairContactCount = 0;
  std::int64_t step = 0;
  std::int64_t removedCount = 0;  // this rank's
  ExactSum removedMass;           // kg, this rank's
  // Particles leaving the domain: by the face they cross (x min, x max, y min, ..., this rank's), which
  // faces an outlet or the fall under gravity leads to, and the speed above which a leaving particle
  // can only have been thrown out by a numerical instability (m/s).
  std::array<std::int64_t, 6> leftThroughFace{};
  std::array<bool, 6> expectedExit{};
  double ejectionSpeed = std::numeric_limits<double>::infinity();
  std::int64_t rebuildCount = 0;
  std::int64_t rebalanceCount = 0;
  double imbalance = 1.0;              // max/mean work per rank after the last rebuild (and rebalancing)
  double peakImbalance = 1.0;          // the largest imbalance measured before any rebalancing
  std::int64_t migratedCount = 0;      // particles that left this rank for another
  bool needsRebuild = true;            // particles or walls changed: lists are stale
  bool forcesStale = true;             // forces do not match the current state
  std::optional<std::string> trouble;  // numerical trouble seen on this rank, not yet reported
  PhaseTimes times;
  WorkCounts work;

  double time() const { return static_cast<double>(step) * dt; }
  // The neighbour skin: the scene's (>= 0), or a tenth of the largest diameter, but at most the smallest
  // diameter, so that wide size ratios do not give the small spheres huge candidate lists.
  static double skinFor(double sceneSkin, double smallestRadius, double largestRadius) {
    return sceneSkin >= 0.0 ? sceneSkin : std::min(0.2 * largestRadius, 2.0 * smallestRadius);
  }
  // The skin the rebuild schedule lets particles move through: less twice what a reference position,
  // kept in single precision, may be off by (a rebuild keeps only particles inside the domain).
  double scheduledSkin() const {
    const double extent = std::max(domainMin.cwiseAbs().maxCoeff(), domainMax.cwiseAbs().maxCoeff());
    return skin - 2.0 * particles::referenceRounding(extent);
  }
  // Sets up the global cell grid and the domains once the radii are known.
  void setUpGrid();
  // Everything from the scene but the particles (world_setup.cpp).
  void setUp(const scene::Scene& scene, const scene::Composition& composition, const parallel::Context& context);
  bool owns(const Vec3& p) const { return domains->rankOf(p) == domains->rank(); }
  // Before the timeline changes particles or walls: keeps the springs by particle id for the next
  // rebuild and drops the ghosts (the lists are stale until then).
  void saveSpringsAndDropGhosts();
  // Before particles are created at once (after saveSpringsAndDropGhosts): repartitions for the work
  // with them, `incoming` new particles by block (the same on every rank), so that each is created on
  // the rank that keeps it instead of migrating at the next rebuild.
  void balanceBeforeCreating(std::span<const std::int64_t> incoming);
  // Removes out-of-domain particles, migrates particles to their owners (repartitioning when the work
  // is out of balance), sorts them by cell for locality, refreshes the ghosts, rebuilds the cell grid
  // and the law-independent contact lists, and carries the tangential springs over by particle id
  // (Stepper::rebuild adds the law's per-pair constants).
  enum class Rebuild {
    Now,
    // After a restart: the particles (owned by position at their last rebuild), their forces and
    // reference positions are in the store, the springs given to keepSprings(); the lists are built as
    // they were then, and no one is removed, so that the next rebuild falls on the same step as in the
    // uninterrupted run.
    AsAtCheckpoint,
  };
  void rebuild(Rebuild mode = Rebuild::Now);
  void keepSprings(contact::SavedSprings springs) { springsForRebuild_ = std::move(springs); }
  // Collective (world_checkpoint.cpp). After restore() the lists are built with Rebuild::AsAtCheckpoint.
  void save(io::CheckpointWriter& out) const;
  void restore(const io::CheckpointReader& in, const std::vector<double>& materialDensity);
  void noteRadius(double radius);
  // Counts the owned particles not in `keep` (increasing slots) as removed, with their mass.
  void noteRemoved(const std::vector<std::uint32_t>& keep);
  // Removes the owned particles for which `doomed` is true; returns how many.
  template <class Predicate>
  std::int64_t removeIf(Predicate doomed) {
    saveSpringsAndDropGhosts();
    std::vector<std::uint32_t> keep;
    keep.reserve(store.owned);
    for (std::uint32_t i = 0; i < store.owned; ++i)
      if (!doomed(i)) keep.push_back(i);
    const auto removed = static_cast<std::int64_t>(store.owned - keep.size());
    if (removed > 0) {
      noteRemoved(keep);
      store.permute(keep);
    }
    return removed;
  }
  std::vector<Vec3> wallForces() const;  // the values of wallForceSums, N
  // Collective: the force on each wall over all ranks, exact; only the listed walls (the others zero),
  // or all. The first keeps its buffers (a servo sums its walls every step).
  const std::vector<Vec3>& globalWallForces(std::span<const int> which) const;
  std::vector<Vec3> globalWallForces() const;
  ExactSum kineticEnergySum() const;     // translational + rotational, this rank's particles
  double kineticEnergy() const { return kineticEnergySum().value(); }
  // Collective: over all ranks.
  double globalKineticEnergy() const;
  std::int64_t globalParticleCount() const;
  std::string describeFastParticle(std::uint32_t i, double step) const;
  std::string describeEjected(std::uint32_t i, int face) const;
  static const char* faceName(int face);  // "x min", ..., "z max"
  std::string describeDeepOverlap(const contact::ForceReport& report) const;
  // Collective: when any rank has seen trouble, every rank throws the lowest such rank's message.
  void reportTrouble();

 private:
  void rebalanceIfNeeded(std::span<const std::int64_t> incoming = {});
  void setUpExits(const scene::Scene& scene, double fastest);
  int exitFace(const Vec3& x) const;  // the domain face a particle outside it crossed
  // Saved before the timeline changed particles or walls (or read from a checkpoint), by particle id;
  // none: the next rebuild takes the springs from the current lists.
  std::optional<contact::SavedSprings> springsForRebuild_;
  // Rebuilds to wait before the next attempt to rebalance, after attempts that found nothing better
  // (the same on every rank; not checkpointed: the partition changes no result).
  int rebalanceWait_ = 0, rebalanceBackoff_ = 0;
  mutable std::vector<ExactSum> wallSumBuffer_;
  mutable std::vector<Vec3> wallForceBuffer_;
};

}  // namespace silodem::run
