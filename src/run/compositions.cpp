#include "silodem/run/compositions.hpp"

#include <stdexcept>

#include "silodem/contact/kernels.hpp"
#include "silodem/integrate/leapfrog.hpp"

namespace silodem::run {

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point from, Clock::time_point to) { return std::chrono::duration<double>(to - from).count(); }

template <class Law>
class LawStepper final : public Stepper {
 public:
  const char* name() const override { return name_; }

  void attach(World& w) const override {
    w.preparePairs = [](World& world) { contact::computePairStiffness<Law>(world.store, world.pairs, world.pairParams); };
  }

  void computeForces(World& w, double springDt) const override {
    if (w.needsRebuild) w.rebuild();
    forces(w, springDt, false, false);
  }

  void advance(World& w, std::int64_t steps) const override {
    if (w.forcesStale || w.needsRebuild) computeForces(w, 0.0);
    w.reportTrouble();
    const double halfSkin = 0.5 * w.skin;
    for (std::int64_t n = 0; n < steps; ++n) {
      const auto t0 = Clock::now();
      const auto drift = integrate::kickDrift<Law::needsRotation>(w.store, w.gravity, w.dt);
      ++w.step;
      const double cell = w.grid.smallestEdge();
      if (!(drift.largestStep2 <= cell * cell) && !w.trouble)
        w.trouble = w.describeFastParticle(drift.largestStepParticle, std::sqrt(drift.largestStep2));
      const auto t1 = Clock::now();
      // The reduction posted a step ago decides this step's rebuild for every rank alike (the same
      // steps on any rank count) and carries the news of trouble. Deciding a step ahead keeps it off
      // the critical path; the margin of two of the largest steps covers the step in between.
      bool rebuildNow = false;
      if (w.decidedAhead || w.stepReduction->running()) {
        std::array<double, 3> global;
        if (w.decidedAhead) {
          global = *w.decidedAhead;
          w.decidedAhead.reset();
        } else {
          const auto result = w.stepReduction->finish();
          std::copy(result.begin(), result.end(), global.begin());
        }
        if (global[2] > 0.0) w.reportTrouble();
        rebuildNow = std::sqrt(global[0]) + 2.0 * std::sqrt(global[1]) > halfSkin;
      }
      const auto t2 = Clock::now();
      if (rebuildNow) w.rebuild();
      const double local[3] = {rebuildNow ? 0.0 : drift.largestSinceRebuild2, drift.largestStep2, w.trouble ? 1.0 : 0.0};
      w.stepReduction->start(local);
      const auto t3 = Clock::now();
      forces(w, w.dt, w.parallel() && !rebuildNow, true);
      const auto t4 = Clock::now();
      integrate::kick<Law::needsRotation>(w.store, w.gravity, w.dt);
      const auto t5 = Clock::now();
      w.times.integrate += seconds(t0, t1) + seconds(t4, t5);
      w.times.communication += seconds(t1, t2);
      w.times.force += seconds(t3, t4);
    }
    w.reportTrouble();
  }

  void recordContacts(const World& w, contact::ContactRecords& out) const override {
    contact::recordContacts<Law>(w.store, w.pairs, w.wallContacts, w.walls, w.wallParams, out);
  }

 private:
  // The force passes. With `overlapHalo` the ghosts' new states are sent for while the interior pairs
  // (two owned particles) are computed, and the pairs with a ghost follow once they have arrived. A
  // step (not a refresh of the forces) adds to the wall-stress average.
  static void forces(World& w, double springDt, bool overlapHalo, bool isStep) {
    contact::ForceReport report;
    if (overlapHalo) {
      w.halo.start(w.store);
      contact::computePairForces<Law>(w.store, w.pairs, w.pairParams, springDt, report, 0, w.pairs.interior);
      const auto waitBegin = Clock::now();
      w.halo.finish(w.store);
      w.times.communication += seconds(waitBegin, Clock::now());
      contact::computePairForces<Law>(w.store, w.pairs, w.pairParams, springDt, report, w.pairs.interior);
    } else {
      contact::computePairForces<Law>(w.store, w.pairs, w.pairParams, springDt, report);
    }
    if (isStep && w.wallStress.bins > 0) {
      contact::gatherForces<Law, true>(w.store, w.pairs, w.wallContacts, w.walls, w.wallParams, springDt,
                                       w.wallForceSums, report, &w.wallStress);
      ++w.wallStress.steps;
    } else {
      contact::gatherForces<Law>(w.store, w.pairs, w.wallContacts, w.walls, w.wallParams, springDt, w.wallForceSums,
                                 report);
    }
    w.contactCount = report.pairContacts + report.wallContacts;
    w.pairContactCount = report.pairContacts;
    w.forcesStale = false;
    if (report.deepestRatio > 1.0 && !w.trouble) w.trouble = w.describeDeepOverlap(report);
  }

  static inline const std::string nameString_ =
      std::string(Law::Normal::name) + "+" + Law::Tangential::name + Law::Rolling::name;
  const char* name_ = nameString_.c_str();
};

}  // namespace

std::unique_ptr<Stepper> makeStepper(scene::NormalLaw normal, scene::TangentialLaw tangential, bool rolling) {
  using namespace contact;
  using N = scene::NormalLaw;
  using T = scene::TangentialLaw;
  const bool friction = tangential == T::Cundall;
  // Each normal law without friction, with friction, and with friction and rolling resistance.
  auto pick = [&]<class Normal>() -> std::unique_ptr<Stepper> {
    if (!friction) return std::make_unique<LawStepper<Law<Normal, NoTangential>>>();
    if (!rolling) return std::make_unique<LawStepper<Law<Normal, CundallTangential>>>();
    return std::make_unique<LawStepper<Law<Normal, CundallTangential, SpinFrictionRolling>>>();
  };
  switch (normal) {
    case N::Hkk:
      return pick.template operator()<HkkNormal>();
    case N::Hertz:
      return pick.template operator()<HertzNormal>();
    case N::Linear:
      return pick.template operator()<LinearNormal>();
  }
  throw std::logic_error("unknown contact law composition");
}

}  // namespace silodem::run
