#pragma once
// Everything a step works on, on this rank. The Stepper for the scene's law advances it.
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "silodem/contact/contact_lists.hpp"
#include "silodem/contact/kernels.hpp"
#include "silodem/core/exact_sum.hpp"
#include "silodem/geometry/cell_grid.hpp"
#include "silodem/geometry/wall.hpp"
#include "silodem/particles/store.hpp"

namespace silodem::run {

struct PhaseTimes {
  double force = 0.0, integrate = 0.0, neighbour = 0.0, other = 0.0;  // s
};

struct World {
  double dt = 0.0;
  Vec3 gravity = Vec3::Zero();
  Vec3 domainMin = Vec3::Zero(), domainMax = Vec3::Zero();
  double skin = 0.0;          // m
  double largestRadius = 0.0; // m, sets the cell edge

  particles::ParticleStore store;
  std::vector<geometry::Wall> walls;
  std::vector<std::string> wallNames;
  geometry::CellGrid grid;
  contact::PairList pairs;
  contact::WallList wallContacts;
  contact::ParamTable pairParams;  // by (material, material)
  contact::ParamTable wallParams;  // by (particle material, wall material)
  bool hasHistory = false;

  // N, on each wall by this rank's particles at the last force evaluation: exact sums (the same bits in
  // any order), and their values.
  std::vector<std::array<ExactSum, 3>> wallForceSums;
  std::vector<Vec3> wallForce;
  std::int64_t contactCount = 0;   // pair + wall contacts at the last force evaluation
  std::int64_t pairContactCount = 0;
  // Set by the Stepper: fills the pairs' law-specific constants after a rebuild.
  void (*preparePairs)(World&) = nullptr;
  std::int64_t step = 0;
  std::int64_t removedCount = 0;
  std::int64_t rebuildCount = 0;
  bool needsRebuild = true;        // particles or walls changed: lists are stale
  bool forcesStale = true;         // forces do not match the current state
  PhaseTimes times;

  double time() const { return static_cast<double>(step) * dt; }
  // Removes out-of-domain particles, sorts the rest by cell for locality, rebuilds the cell grid and
  // the contact lists, and carries the tangential springs over by particle id.
  void rebuild();
  // Grows the cell edge when a larger particle arrives.
  void noteRadius(double radius);
  // Removes the particles for which `doomed` is true; returns how many.
  template <class Predicate>
  std::int64_t removeIf(Predicate doomed) {
    std::vector<std::uint32_t> keep;
    keep.reserve(store.size());
    for (std::uint32_t i = 0; i < store.size(); ++i)
      if (!doomed(i)) keep.push_back(i);
    const std::int64_t removed = static_cast<std::int64_t>(store.size() - keep.size());
    if (removed > 0) {
      const auto saved = contact::saveSprings(store, pairs, wallContacts);
      store.permute(keep);
      savedSprings_ = saved;
      haveSaved_ = true;
      needsRebuild = true;
      forcesStale = true;
    }
    return removed;
  }
  ExactSum kineticEnergySum() const;  // translational + rotational, this rank's particles
  double kineticEnergy() const { return kineticEnergySum().value(); }
  // Throws RunError describing the particle, where, when, and what to change.
  [[noreturn]] void failFastParticle(std::uint32_t i, double step) const;
  [[noreturn]] void failDeepOverlap(const contact::ForceReport& report) const;

 private:
  contact::SavedSprings savedSprings_;
  bool haveSaved_ = false;
  double gridCutoff_ = -1.0;
};

// Advances a World with the scene's contact law; one instantiation per composition (compositions.cpp).
class Stepper {
 public:
  virtual ~Stepper() = default;
  virtual const char* name() const = 0;
  virtual void attach(World& world) const = 0;  // once, before the first rebuild
  virtual void computeForces(World& world, double springDt) const = 0;
  virtual void advance(World& world, std::int64_t steps) const = 0;
};

}  // namespace silodem::run
