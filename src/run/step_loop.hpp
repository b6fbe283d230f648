#pragma once
// The step loop for one contact law: leapfrog kick and drift, the rebuild decision, the halo exchange
// overlapped with the interior pairs, the force passes. Internal to the run module: each composition
// instantiates it in its own translation unit (src/run/compositions/), so the compiler inlines the law
// into the loops of that composition alone.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "silodem/contact/kernels.hpp"
#include "silodem/core/kept_blocks.hpp"
#include "silodem/integrate/leapfrog.hpp"
#include "silodem/run/stepper.hpp"

namespace silodem::run {

template <class Law>
class StepLoop final : public Stepper {
 public:
  using Stepper::Stepper;

  const char* name() const override { return name_.c_str(); }

  void rebuild(World& w, World::Rebuild mode) override {
    w.rebuild(mode);
    const auto begin = Clock::now();  // the lists' fresh actions are the rebuild's too
    contact::clearPairActions<Law>(w.pairs);
    w.times.neighbour += seconds(begin, Clock::now());
    if (mode == World::Rebuild::Now) schedule_.noteRebuild();  // a restart keeps the checkpoint's shared move
  }

  void refreshForces(World& w) override {
    if (w.needsRebuild) rebuild(w, World::Rebuild::Now);
    forces(w, 0.0, false, false, true);
  }

  void advance(World& w, std::int64_t steps) override {
    const KeepingFreedBlocks keeping;  // for the lists a rebuild frees and takes again
    if (w.forcesStale || w.needsRebuild) refreshForces(w);
    w.reportTrouble();
    for (std::int64_t n = 0; n < steps; ++n) {
      const auto t0 = Clock::now();
      if (w.sensors.any()) w.sensors.beforeDrift(w.store);
      const Vec3 sharedMove = schedule_.sharedMove();
      // From the second step on, the previous step's closing half-kick comes first (integrate::halfKick).
      const auto drift = n == 0 ? integrate::kickDrift<Law::needsRotation>(w.store, w.gravity, w.dt, sharedMove,
                                                                           sameSpheres(w), w.pairs.inFlightBlocks)
                                : integrate::kickDrift<Law::needsRotation, true>(
                                      w.store, w.gravity, w.dt, sharedMove, sameSpheres(w), w.pairs.inFlightBlocks);
      if (w.sensors.any()) w.sensors.afterDrift(w.store, w.dt);
      ++w.step;
      if (w.motions.any()) w.motions.advance(w.time(), w.dt, w.walls);
      const double cell = w.grid.smallestEdge();
      if (!(drift.largestStep2 <= cell * cell) && !w.trouble)
        w.trouble = w.describeFastParticle(drift.largestStepParticle, std::sqrt(drift.largestStep2));
      const auto t1 = Clock::now();
      RebuildSchedule::Figures figures;
      figures.trouble = w.trouble.has_value();
      figures.relativeMove2 = drift.largestRelativeMove2;
      figures.sharedMove = sharedMove.norm();
      figures.leastMove = drift.leastMove;
      figures.mostMove = drift.mostMove;
      if (w.motions.any()) figures.wallMove2 = w.motions.largestMoveSinceRebuild2(w.walls);
      const RebuildSchedule::Decision decision = schedule_.decide(figures, w.scheduledSkin());
      if (decision.troubleSomewhere) w.reportTrouble();
      const auto t2 = Clock::now();
      if (decision.rebuild) rebuild(w, World::Rebuild::Now);
      const auto t3 = Clock::now();
      // The wall forces are read between advances (output, the settling test, the digest) and by servo
      // walls at every step: summed at the last step, and at each with servos.
      forces(w, w.dt, !decision.rebuild, true, n + 1 == steps || w.motions.steers());
      w.work.pairEvaluations += static_cast<std::int64_t>(w.pairs.size());
      w.work.ghostSteps += static_cast<std::int64_t>(w.store.size() - w.store.owned);
      if (w.motions.steers()) w.motions.steer(w.time(), w.dt, w.globalWallForces(w.motions.servoWalls()));
      const auto t4 = Clock::now();
      w.times.integrate += seconds(t0, t1);
      w.times.communication += seconds(t1, t2);
      w.times.force += seconds(t3, t4);
    }
    if (steps > 0) {
      const auto begin = Clock::now();
      integrate::closingKicks<Law::needsRotation>(w.store, w.gravity, w.dt, sameSpheres(w));
      w.times.integrate += seconds(begin, Clock::now());
    }
    w.reportTrouble();
  }

  void recordContacts(World& w, contact::ContactRecords& out) override {
    // A step leaves the ghosts at the half-step velocities it sent; the next step sends its own.
    w.halo.start(w.store);
    w.halo.finish(w.store);
    contact::recordContacts<Law>(w.store, w.pairs, w.wallContacts, w.walls, w.params, out, w.motions.velocities());
  }

 private:
  using Clock = std::chrono::steady_clock;
  // Every particle of one radius and one material, as the lists found at their last build.
  static bool sameSpheres(const World& w) { return w.pairs.oneRadius != 0.0 && w.pairs.oneMaterial >= 0; }
  static double seconds(Clock::time_point from, Clock::time_point to) {
    return std::chrono::duration<double>(to - from).count();
  }

  // The force passes, the springs advanced over slipDuration. With `overlapHalo` the ghosts' new states
  // are sent for while the interior pairs (two owned particles) are computed, and the pairs with a ghost
  // follow once they have arrived. A step (not a refresh of the forces) adds to the wall-stress average;
  // with `sumWallForces` the forces on the walls are summed (World::wallForceSums).
  static void forces(World& w, double slipDuration, bool overlapHalo, bool isStep, bool sumWallForces) {
    contact::ForceReport report;
    if (overlapHalo) {
      w.halo.start(w.store);
      contact::computePairForces<Law>(w.store, w.pairs, w.params, slipDuration, report, 0, w.pairs.interior);
      const auto waitBegin = Clock::now();
      w.halo.finish(w.store);
      w.times.communication += seconds(waitBegin, Clock::now());
      contact::computePairForces<Law>(w.store, w.pairs, w.params, slipDuration, report, w.pairs.interior);
    } else {
      contact::computePairForces<Law>(w.store, w.pairs, w.params, slipDuration, report);
    }
    const bool sampleStress = isStep && w.wallStress.bins > 0;
    auto gather = [&]<bool stress, bool moving>() {
      contact::gatherForces<Law, stress, moving>(w.store, w.pairs, w.wallContacts, w.walls, w.params, slipDuration,
                                                 w.dt, sumWallForces ? &w.wallForceSums : nullptr, report,
                                                 stress ? &w.wallStress : nullptr, w.motions.velocities());
    };
    if (w.motions.any())
      sampleStress ? gather.template operator()<true, true>() : gather.template operator()<false, true>();
    else
      sampleStress ? gather.template operator()<true, false>() : gather.template operator()<false, false>();
    if (sampleStress) ++w.wallStress.steps;
    w.contactCount = report.pairContacts + report.wallContacts;
    w.pairContactCount = report.pairContacts;
    w.forcesStale = false;
    if (report.deepestRatio > 1.0 && !w.trouble) w.trouble = w.describeDeepOverlap(report);
  }

  inline static const std::string name_ =
      std::string(Law::Normal::name) + "+" + Law::Tangential::name + Law::Rolling::name;
};

// What each composition's translation unit instantiates (src/run/compositions/).
template <class Law>
std::unique_ptr<Stepper> makeStepLoop(const parallel::Context& context) {
  return std::make_unique<StepLoop<Law>>(context);
}

}  // namespace silodem::run
