#pragma once
// Ghost particles and migration between ranks. The plan (who sends which particles to whom) is built
// when the cells are rebuilt and applied every step with non-blocking point-to-point messages to the
// neighbouring ranks only (Cabana's halo: plan apart from application).
#include <cstdint>
#include <memory>
#include <vector>

#include "silodem/contact/contact_lists.hpp"
#include "silodem/geometry/cell_grid.hpp"
#include "silodem/parallel/decomposition.hpp"
#include "silodem/particles/store.hpp"

namespace silodem::parallel {

class Halo {
 public:
  Halo();
  ~Halo();
  // Appends ghost copies of the neighbours' particles in the cells next to this rank's blocks (the store
  // holds owned particles only on entry) and records the plan.
  void build(particles::ParticleStore& store, const Decomposition& domains);
  // Refreshes the ghosts' positions and velocities (and angular velocities when the store rotates):
  // start() sends this rank's boundary particles and posts the receives, finish() waits and unpacks.
  void start(const particles::ParticleStore& store);
  void finish(particles::ParticleStore& store);
  // The ranks the ghosts come from and go to (the domains' neighbours), and the ghost refreshes sent
  // so far (one message per neighbour each): what the scaling check counts.
  std::size_t neighbourCount() const;
  std::int64_t messagesSent() const;

 private:
  struct Plan;
  std::unique_ptr<Plan> plan_;
};

// Sends every owned particle whose cell belongs to another rank there, with the springs of its contacts;
// received particles are appended as owned and their springs added to `springs`. The store must hold
// no ghosts. Returns how many particles left this rank.
std::int64_t migrate(particles::ParticleStore& store, contact::SavedSprings& springs, const Decomposition& domains);

}  // namespace silodem::parallel
