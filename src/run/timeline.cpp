// The timeline: the stages in order, run stages advanced in chunks between the samples, pours and
// checkpoints.
#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>

#include "output_schedule.hpp"
#include "particle_factory.hpp"
#include "progress_report.hpp"
#include "silodem/run/simulation.hpp"
#include "sources.hpp"

namespace silodem::run {

void Simulation::executeStage(std::size_t index) {
  const scene::Stage& stage = scene_.stages[index];
  std::visit(
      [&](const auto& action) {
        using A = std::decay_t<decltype(action)>;
        if constexpr (std::is_same_v<A, scene::CreateAction>) {
          factory_->create(action, index);
        } else if constexpr (std::is_same_v<A, scene::RemoveAction>) {
          world_.removeIf([&](std::uint32_t i) { return action.region.contains(world_.store.position[i]); });
        } else if constexpr (std::is_same_v<A, scene::SwitchWallsAction>) {
          world_.saveSpringsAndDropGhosts();
          for (int w : action.walls) world_.walls[w].setActive(action.activate);
        } else if constexpr (std::is_same_v<A, scene::RunAction>) {
          runFor(action, index);
        } else if constexpr (std::is_same_v<A, scene::SourceAction>) {
          sources_->start(action, index);
        } else if constexpr (std::is_same_v<A, scene::MoveAction>) {
          for (int m : action.motions) world_.motions.start(m, world_.time());
        } else if constexpr (std::is_same_v<A, scene::RenderAction>) {
          renderPicture(action.view, action.file, stage.where, "render stage");
        }
      },
      stage.action);
}

// Settled: every source done, and the kinetic energy per particle below the threshold and not rising
// since the previous check of this stage (particles created at rest and starting to fall have little
// energy, but more at each check).
bool Simulation::settled(double threshold) {
  const std::int64_t particles = globalParticleCount();
  const double perParticle = particles > 0 ? globalKineticEnergy() / static_cast<double>(particles) : 0.0;
  const double previous = previousCheckEnergy_;
  previousCheckEnergy_ = perParticle;
  return sources_->done() && particles > 0 && perParticle < threshold && perParticle <= previous;
}

void Simulation::runFor(const scene::RunAction& run, std::size_t stageIndex) {
  const std::int64_t steps = std::max<std::int64_t>(1, std::llround(run.duration / world_.dt));
  if (stageTarget_ < 0) {  // a restart resumes with the saved target and check
    stageTarget_ = world_.step + steps;
    previousCheckEnergy_ = std::numeric_limits<double>::quiet_NaN();  // the first check cannot pass
  }
  const std::int64_t target = stageTarget_;
  ProgressReport::StageTimer timer(world_);
  bool settledEarly = false;
  while (world_.step < target) {
    sampleIfDue(false);
    checkpointIfDue();
    // The settling test runs at whole chunks of simulated time, the same steps on any rank count.
    if (run.settledEnergy > 0.0 && world_.step % chunkSteps == 0 && settled(run.settledEnergy)) {
      settledEarly = true;
      break;
    }
    const auto pourBegin = std::chrono::steady_clock::now();
    sources_->pourDue();
    world_.times.pour += std::chrono::duration<double>(std::chrono::steady_clock::now() - pourBegin).count();
    // Chunks end at multiples of chunkSteps and at the sampling, pouring and checkpoint steps: the
    // same boundaries in an uninterrupted run and in one restarted from a checkpoint.
    const std::int64_t step = world_.step;
    std::int64_t end = std::min<std::int64_t>(target, step + chunkSteps - step % chunkSteps);
    end = schedule_->chunkEnd(step, end);
    if (checkpointInterval_ > 0) end = std::min(end, step + checkpointInterval_ - step % checkpointInterval_);
    end = sources_->nextPour(end);
    const std::int64_t chunk = std::max<std::int64_t>(end - step, 1);
    timer.stepped(world_, chunk);
    stepper_->advance(world_, chunk);
    progress_->stepped(chunk);
    progress_->line(false, world_);
  }
  stageTarget_ = -1;
  if (run.settledEnergy > 0.0 && !options_.quiet && context_.isRoot()) {
    if (settledEarly)
      std::printf("stage %zu: settled at t = %.6g s (kinetic energy per particle below %.3g J)\n", stageIndex + 1,
                  world_.time(), run.settledEnergy);
    else
      std::fprintf(stderr,
                   "silodem: warning: stage %zu: not settled after max_time = %.6g s (kinetic energy per particle "
                   "still above %.3g J); the timeline goes on\n",
                   stageIndex + 1, run.duration, run.settledEnergy);
  }
  if (options_.timings) timer.print(world_, context_, stageIndex);
}

}  // namespace silodem::run
