#include "progress_report.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace silodem::run {

ProgressReport::ProgressReport(const parallel::Context& context, bool quiet, std::int64_t plannedSteps)
    : context_(context), quiet_(quiet), plannedSteps_(plannedSteps) {
  // Under mpirun stdout is a pseudo-terminal whatever it is forwarded to: lines, not a live bar.
  onTerminal_ = isatty(STDOUT_FILENO) && !std::getenv("OMPI_COMM_WORLD_RANK") && !std::getenv("PMI_RANK");
}

void ProgressReport::start() { started_ = lastProgress_ = Clock::now(); }

void ProgressReport::line(bool final, const World& world) {
  if (quiet_) return;
  // Rank 0 keeps the clock; the others follow its decision, since the figures are collective.
  const auto now = Clock::now();
  const double sinceLast = std::chrono::duration<double>(now - lastProgress_).count();
  if (!context_.broadcastFromRoot(final || sinceLast >= (onTerminal_ ? 0.5 : 3.0))) return;
  lastProgress_ = now;
  const std::int64_t particles = world.globalParticleCount();
  const std::int64_t contacts = context_.sum(world.contactCount);
  const std::int64_t removed = context_.sum(world.removedCount);
  const double energy = world.globalKineticEnergy();
  if (!context_.isRoot()) return;
  const double elapsed = std::chrono::duration<double>(now - started_).count();
  const double rate = elapsed > 0 ? doneSteps_ / elapsed : 0.0;
  const double left = rate > 0 ? (plannedSteps_ - doneSteps_) / rate : 0.0;
  char line[320];
  int length = std::snprintf(
      line, sizeof line, "step %lld  t = %.6g s  particles %lld  removed %lld  contacts %lld  KE %.4g J  %.0f steps/s  left %.0f s",
      static_cast<long long>(world.step), world.time(), static_cast<long long>(particles), static_cast<long long>(removed),
      static_cast<long long>(contacts), energy, rate, left);
  if (context_.size() > 1 && length > 0 && length < static_cast<int>(sizeof line))
    std::snprintf(line + length, sizeof line - length, "  imbalance %.3f", world.imbalance);
  if (onTerminal_) {
    const double fraction = plannedSteps_ > 0 ? static_cast<double>(doneSteps_) / plannedSteps_ : 1.0;
    const int filled = static_cast<int>(20 * fraction);
    std::printf("\r[%.*s%*s] %3.0f%%  %s\033[K", filled, "====================", 20 - filled, "", 100 * fraction, line);
    if (final) std::printf("\n");
  } else {
    std::printf("%s\n", line);
  }
  std::fflush(stdout);
}

ProgressReport::StageTimer::StageTimer(const World& world)
    : begin_(Clock::now()),
      before_(world.times),
      workBefore_(world.work),
      messagesBefore_(world.halo.messagesSent()),
      firstStep_(world.step),
      rebuildsBefore_(world.rebuildCount) {}

void ProgressReport::StageTimer::print(const World& world, const parallel::Context& context,
                                       std::size_t stageIndex) const {
  // Per-phase figures are rank 0's time per global particle-step (on one rank, simply the cost per
  // particle-step); communication includes waiting for slower ranks.
  const double wall = std::chrono::duration<double>(Clock::now() - begin_).count();
  const double total = context.max(wall);
  std::int64_t steppedParticles = static_cast<std::int64_t>(particleSteps_);
  context.sumInPlace({&steppedParticles, 1});
  const double perStep = 1e6 / std::max<double>(1.0, static_cast<double>(steppedParticles));
  const PhaseTimes& after = world.times;
  const double force = after.force - before_.force, integrate = after.integrate - before_.integrate,
               neighbour = after.neighbour - before_.neighbour,
               communication = after.communication - before_.communication, pour = after.pour - before_.pour;
  const std::int64_t particles = world.globalParticleCount();
  const std::int64_t migrations = context.sum(world.migratedCount);
  // Contacts per particle as a coordination number: a pair contact counts for both its particles.
  const std::int64_t contacts = context.sum(world.contactCount + world.pairContactCount);
  // The work per rank against the mean, in counts (pair evaluations, particle-steps), the ghosts per
  // owned particle and the halo messages per step, each the largest rank's.
  const std::int64_t steps = world.step - firstStep_;
  const auto pairsHere = world.work.pairEvaluations - workBefore_.pairEvaluations;
  const auto ownedHere = static_cast<std::int64_t>(particleSteps_);
  auto overMean = [&](std::int64_t here) {
    const std::int64_t sum = context.sum(here);
    return sum > 0 ? context.max(static_cast<double>(here)) * context.size() / static_cast<double>(sum) : 1.0;
  };
  const double pairBalance = overMean(pairsHere), ownedBalance = overMean(ownedHere);
  const std::int64_t allOwned = context.sum(ownedHere);
  const double pairsPerParticle =
      allOwned > 0 ? static_cast<double>(context.sum(pairsHere)) / static_cast<double>(allOwned) : 0.0;
  const double ghostsPerOwned = context.max(
      ownedHere > 0 ? static_cast<double>(world.work.ghostSteps - workBefore_.ghostSteps) / static_cast<double>(ownedHere)
                    : 0.0);
  const double messagesPerStep = context.max(
      steps > 0 ? static_cast<double>(world.halo.messagesSent() - messagesBefore_) / static_cast<double>(steps) : 0.0);
  const double neighbours = context.max(static_cast<double>(world.halo.neighbourCount()));
  const double slowestPour = context.max(pour);
  if (context.isRoot())
    std::printf(
        "timing stage=%zu steps=%lld particles=%lld seconds=%.4f us_per_particle_step=%.5f contacts_per_particle=%.3f "
        "force_us=%.5f integrate_us=%.5f neighbour_us=%.5f other_us=%.5f comm_us=%.5f rebuilds=%lld ranks=%d "
        "imbalance=%.3f peak_imbalance=%.3f rebalances=%lld migrations=%lld pair_balance=%.4f owned_balance=%.4f "
        "ghosts_per_owned=%.4f halo_messages_per_step=%.3f neighbour_ranks=%.0f pairs_per_particle=%.3f "
        "pour_us=%.5f\n",
        stageIndex, static_cast<long long>(world.step - firstStep_), static_cast<long long>(particles), total,
        total * perStep, particles > 0 ? static_cast<double>(contacts) / particles : 0.0, force * perStep,
        integrate * perStep, neighbour * perStep,
        std::max(0.0, wall - force - integrate - neighbour - communication - pour) * perStep, communication * perStep,
        static_cast<long long>(world.rebuildCount - rebuildsBefore_), context.size(), world.imbalance,
        world.peakImbalance, static_cast<long long>(world.rebalanceCount), static_cast<long long>(migrations),
        pairBalance, ownedBalance, ghostsPerOwned, messagesPerStep, neighbours, pairsPerParticle,
        slowestPour * perStep);
}

}  // namespace silodem::run
