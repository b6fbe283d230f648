#pragma once
// Advances a World with the scene's contact law. One StepLoop<Law> per compiled composition
// (src/run/step_loop.hpp, one translation unit each in src/run/compositions/), picked once per run by
// makeStepper (compositions.hpp); a virtual call per chunk of steps, none per contact.
#include <cstdint>

#include "silodem/contact/kernels.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/run/rebuild_schedule.hpp"
#include "silodem/run/world.hpp"

namespace silodem::run {

class Stepper {
 public:
  explicit Stepper(const parallel::Context& context) : schedule_(context) {}
  virtual ~Stepper() = default;
  virtual const char* name() const = 0;
  // World::rebuild and the law's per-pair constants.
  virtual void rebuild(World& world, World::Rebuild mode = World::Rebuild::Now) = 0;
  // The forces of the current state (rebuilding first when the lists are stale), the springs not
  // advanced: after the timeline changed particles or walls, before a sample.
  virtual void refreshForces(World& world) = 0;
  virtual void advance(World& world, std::int64_t steps) = 0;
  // The contacts as the current state gives them (the lists must be current), evaluated as the force
  // passes evaluate them from the positions and velocities at this instant; the ghosts are refreshed
  // first, so the forces do not depend on the rank count.
  virtual void recordContacts(World& world, contact::ContactRecords& out) = 0;
  RebuildSchedule& schedule() { return schedule_; }

 protected:
  RebuildSchedule schedule_;
};

}  // namespace silodem::run
