// Checkpoint and restart: everything the timeline needs to go on bit for bit as if uninterrupted, on
// any rank count, each part of the run under its own named datasets. Written at chunk boundaries,
// which fall on the same steps in both runs.
#include <csignal>
#include <cstdio>

#include "output_schedule.hpp"
#include "particle_factory.hpp"
#include "progress_report.hpp"
#include "saved_state.hpp"
#include "sources.hpp"
#include "wall_stress_sampler.hpp"
#include "silodem/io/checkpoint.hpp"
#include "silodem/run/simulation.hpp"

namespace silodem::run {

namespace {

volatile std::sig_atomic_t stopSignal = 0;

extern "C" void onStopSignal(int signal) { stopSignal = signal; }

}  // namespace

void Simulation::catchStopSignals() {
  if (checkpointPath_.empty()) return;
  // What Slurm sends before a time limit (SIGTERM, or SIGUSR1 with --signal), and what mpirun forwards;
  // the run stops at the next chunk of a run stage.
  std::signal(SIGTERM, onStopSignal);
  std::signal(SIGUSR1, onStopSignal);
}

void Simulation::checkpointIfDue() {
  if (checkpointPath_.empty()) return;
  const bool signalled = context_.max(stopSignal != 0 ? 1.0 : 0.0) > 0.0;
  const bool due = checkpointInterval_ > 0 && world_.step % checkpointInterval_ == 0;
  if ((signalled || due) && lastCheckpointStep_ != world_.step) writeCheckpoint();
  if (signalled)
    throw Interrupted("stopped by a signal at t = " + std::to_string(world_.time()) + " s (step " +
                      std::to_string(world_.step) + "); checkpoint written to " + checkpointPath_ +
                      "; continue with: silodem run " + scene_.path + " --restart " + checkpointPath_);
}

void Simulation::writeCheckpoint() {
  // The lists and forces must be current, as the next step would make them (the same state either way).
  refreshForces();
  if (output_) output_->flush();
  io::CheckpointWriter out(context_, checkpointPath_);
  out.text("scene_text", scene_.text);
  out.attribute("ranks", context_.size());
  out.attribute("stage", static_cast<std::int64_t>(currentStage_));
  out.attribute("stage_target", stageTarget_);
  const double previousCheck = previousCheckEnergy_;
  out.global("previous_check_energy", std::span<const double>(&previousCheck, 1));
  out.attribute("series_rows", output_ ? static_cast<std::int64_t>(output_->seriesRows()) : 0);
  out.attribute("snapshot_count", output_ ? output_->snapshotCount() : 0);
  schedule_->save(out);
  progress_->save(out);
  factory_->save(out);
  sources_->save(out);
  stress_->save(out, context_);
  stepper_->schedule().save(out);
  world_.save(out);
  out.commit();
  lastCheckpointStep_ = world_.step;
}

void Simulation::restore(const std::string& checkpointPath) {
  const io::CheckpointReader in(context_, checkpointPath);
  auto mismatch = [&](const std::string& what) {
    throw InputError(SourceLocation{scene_.path, 1, 1},
                     "checkpoint '" + checkpointPath + "' does not belong to this scene: " + what +
                         "; restart with the scene file it was written for (stages may be appended at its end)");
  };
  const std::string written = in.text("scene_text");
  if (scene_.text.compare(0, written.size(), written) != 0) mismatch("the scene file has changed since the checkpoint");
  currentStage_ = static_cast<std::size_t>(in.integerAttribute("stage"));
  if (currentStage_ > scene_.stages.size()) mismatch("it is at stage " + std::to_string(currentStage_ + 1));
  stageTarget_ = in.integerAttribute("stage_target");
  previousCheckEnergy_ = in.doubles("previous_check_energy").at(0);
  resume_ = io::OutputFile::Resume{static_cast<std::uint64_t>(in.integerAttribute("series_rows")),
                                   static_cast<int>(in.integerAttribute("snapshot_count"))};
  try {
    schedule_->restore(in);
    progress_->restore(in);
    factory_->restore(in);
    sources_->restore(in);
    stress_->restore(in, context_.isRoot());
    stepper_->schedule().restore(in);
    std::vector<double> density;
    for (const auto& m : scene_.materials) density.push_back(m.density);
    world_.restore(in, density);
  } catch (const CheckpointMismatch& e) {
    mismatch(e.what());
  }
  lastCheckpointStep_ = world_.step;
  // The forces at the last step came with the checkpoint; the wall totals for the next sample are made
  // by the next step.
  stepper_->rebuild(world_, World::Rebuild::AsAtCheckpoint);
}

}  // namespace silodem::run
