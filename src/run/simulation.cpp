#include "silodem/run/simulation.hpp"

#include <array>
#include <cstdio>
#include <filesystem>

#include "output_schedule.hpp"
#include "particle_factory.hpp"
#include "progress_report.hpp"
#include "silodem/run/compositions.hpp"
#include "sources.hpp"
#include "state_digest.hpp"
#include "steps.hpp"
#include "wall_stress_sampler.hpp"

namespace silodem::run {

namespace {

std::int64_t plannedSteps(const scene::Scene& scene) {
  std::int64_t steps = 0;
  for (const auto& stage : scene.stages)
    if (const auto* r = std::get_if<scene::RunAction>(&stage.action))
      steps += stepsFor(r->duration, scene.simulation.dt);
  return steps;
}

}  // namespace

Simulation::Simulation(const scene::Scene& scene, const parallel::Context& context, RunOptions options)
    : scene_(scene), context_(context), options_(options) {
  const scene::Composition composition = scene::compositionOf(scene_.contacts);
  stepper_ = makeStepper(composition, context_);
  world_.setUp(scene_, composition, context_);
  factory_ = std::make_unique<ParticleFactory>(scene_, context_, world_);
  sources_ = std::make_unique<Sources>(scene_, context_, world_, *factory_);
  schedule_ = std::make_unique<OutputSchedule>(scene_.output, world_.dt);
  stress_ = std::make_unique<WallStressSampler>(scene_.output.wallStress, world_, schedule_->seriesInterval());
  progress_ = std::make_unique<ProgressReport>(context_, options_.quiet, plannedSteps(scene_));
  checkpointInterval_ = stepsFor(scene_.output.checkpointEvery, world_.dt);
  if (!scene_.output.checkpointFile.empty())
    checkpointPath_ = scene_.output.checkpointFile;
  else if (!scene_.output.file.empty())
    checkpointPath_ = std::filesystem::path(scene_.output.file).replace_extension(".checkpoint.h5").string();
  catchStopSignals();
}

Simulation::~Simulation() { appendStateDigest(world_); }

const char* Simulation::lawName() const { return stepper_->name(); }

void Simulation::advanceSteps(std::int64_t steps) { stepper_->advance(world_, steps); }

void Simulation::rebuildLists() { stepper_->rebuild(world_); }

// Particles that left through a face of the domain no outlet or fall leads to: said once, at the end.
void Simulation::warnOfUnexpectedExits() const {
  std::array<std::int64_t, 6> left = world_.leftThroughFace;
  context_.sumInPlace(left);
  if (!context_.isRoot()) return;
  for (int face = 0; face < 6; ++face)
    if (left[face] > 0 && !world_.expectedExit[face])
      std::fprintf(stderr,
                   "silodem: warning: %lld particle(s) left the domain through its %s face, where neither gravity nor "
                   "an opened wall leads (counted in /series/removed_count): check the walls and the domain, or "
                   "whether they were thrown out\n",
                   static_cast<long long>(left[face]), World::faceName(face));
}

void Simulation::run() {
  progress_->start();
  if (!scene_.output.file.empty())
    output_ = resume_ ? std::make_unique<io::OutputFile>(context_, scene_.output.file, fileHeader(), *resume_)
                      : std::make_unique<io::OutputFile>(context_, scene_.output.file, fileHeader());
  try {
    for (; currentStage_ < scene_.stages.size(); ++currentStage_) executeStage(currentStage_);
    sampleIfDue(true);
    warnOfUnexpectedExits();
    if (!checkpointPath_.empty() && lastCheckpointStep_ != world_.step) writeCheckpoint();
  } catch (...) {
    if (!options_.quiet && context_.isRoot() && progress_->onTerminal()) std::printf("\n");
    output_.reset();  // closes the file: what was written stays readable
    throw;
  }
  progress_->line(true, world_);
  output_.reset();
}

}  // namespace silodem::run
