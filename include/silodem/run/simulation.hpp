#pragma once
// The simulation: builds the World from a scene, walks the timeline, writes output, reports progress.
#include <cstdint>
#include <memory>
#include <string>

#include "silodem/parallel/context.hpp"
#include "silodem/run/world.hpp"
#include "silodem/scene/scene.hpp"

namespace silodem::io {
class OutputFile;
}

namespace silodem::run {

struct RunOptions {
  bool quiet = false;    // no progress output
  bool timings = false;  // a `timing` line per run stage (tools/bench reads it)
};

class Simulation {
 public:
  Simulation(const scene::Scene& scene, const parallel::Context& context, RunOptions options = {});
  ~Simulation();

  // The whole timeline with output: what `silodem run` does.
  void run();

  // Pieces for tests and tools.
  void executeStage(std::size_t index);
  void advanceSteps(std::int64_t steps);  // without output or progress
  World& world() { return world_; }
  const World& world() const { return world_; }
  const char* lawName() const;
  double globalKineticEnergy() const;
  std::int64_t globalParticleCount() const;

 private:
  void create(const scene::CreateAction& action, std::size_t stageIndex);
  void createRandom(const scene::RandomFill& fill, std::size_t stageIndex);
  void runFor(double duration, std::size_t stageIndex);
  void sampleIfDue(bool force);
  void refreshForces();
  void progress(bool final);
  void addParticle(const Vec3& x, const Vec3& v, const Vec3& omega, double radius, int material);

  scene::Scene scene_;
  const parallel::Context& context_;
  RunOptions options_;
  World world_;
  std::unique_ptr<Stepper> stepper_;
  std::unique_ptr<io::OutputFile> output_;
  ParticleId nextId_ = 0;
  std::int64_t seriesInterval_ = 0, snapshotInterval_ = 0;  // steps; 0: start and end only
  std::int64_t lastSeriesStep_ = -1, lastSnapshotStep_ = -1;
  std::int64_t plannedSteps_ = 0, doneSteps_ = 0;
  std::chrono::steady_clock::time_point started_, lastProgress_;
  bool progressOnTerminal_ = false;
};

}  // namespace silodem::run
