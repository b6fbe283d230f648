#pragma once
// Internal to the run module: what a run tells its user as it goes (the progress line or bar, and with
// --timings a line of costs per run stage, which tools/bench reads).
#include <chrono>
#include <cstdint>

#include "silodem/io/checkpoint.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/run/world.hpp"

namespace silodem::run {

class ProgressReport {
 public:
  ProgressReport(const parallel::Context& context, bool quiet, std::int64_t plannedSteps);
  void start();  // the clock of the steps per second
  void stepped(std::int64_t steps) { doneSteps_ += steps; }
  // Collective: a progress line when due (every 3 s, or 0.5 s on a terminal) or `final`.
  void line(bool final, const World& world);
  bool onTerminal() const { return onTerminal_; }

  // A run stage's costs: started at its start, printed at its end.
  class StageTimer {
   public:
    explicit StageTimer(const World& world);
    void stepped(const World& world, std::int64_t steps) {
      particleSteps_ += static_cast<double>(world.store.owned) * steps;
    }
    // Collective: the `timing` line (on rank 0).
    void print(const World& world, const parallel::Context& context, std::size_t stageIndex) const;

   private:
    using Clock = std::chrono::steady_clock;
    Clock::time_point begin_;
    PhaseTimes before_;
    WorkCounts workBefore_;
    std::int64_t messagesBefore_;
    std::int64_t firstStep_, rebuildsBefore_;
    double particleSteps_ = 0.0;
  };

  void save(io::CheckpointWriter& out) const { out.attribute("done_steps", doneSteps_); }
  void restore(const io::CheckpointReader& in) { doneSteps_ = in.integerAttribute("done_steps"); }

 private:
  using Clock = std::chrono::steady_clock;
  const parallel::Context& context_;
  bool quiet_;
  bool onTerminal_;
  std::int64_t plannedSteps_, doneSteps_ = 0;
  Clock::time_point started_, lastProgress_;
};

}  // namespace silodem::run
