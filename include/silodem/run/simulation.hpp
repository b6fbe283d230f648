#pragma once
// The simulation: builds the World from a scene and walks the timeline, with its parts, each with one
// job (src/run/): the step loop for the scene's law (stepper.hpp), the particle factory and the
// sources, the output schedule and the wall-stress sampler, the progress report, checkpoints. Each part
// that holds state saves and restores it under named datasets of the checkpoint.
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "silodem/io/output.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/render/view.hpp"
#include "silodem/run/stepper.hpp"
#include "silodem/run/world.hpp"
#include "silodem/scene/scene.hpp"

namespace silodem::run {

class ParticleFactory;
class Sources;
class OutputSchedule;
class WallStressSampler;
class ProgressReport;

// Thrown by Simulation::run() once the checkpoint asked for by a signal is written.
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  bool quiet = false;    // no progress output
  bool timings = false;  // a `timing` line per run stage (tools/bench reads it)
};

class Simulation {
 public:
  Simulation(const scene::Scene& scene, const parallel::Context& context, RunOptions options = {});
  ~Simulation();

  // The whole timeline with output: what `silodem run` does. Throws Interrupted after writing a
  // checkpoint when the process got SIGTERM or SIGUSR1.
  void run();
  // Continues from a checkpoint instead of the start (call before run()); the scene must be the one the
  // checkpoint was written for, or that scene with stages appended.
  void restore(const std::string& checkpointPath);
  const std::string& checkpointPath() const { return checkpointPath_; }

  // Pieces for tests and tools.
  void executeStage(std::size_t index);
  void advanceSteps(std::int64_t steps);  // without output or progress
  void rebuildLists();                    // the contact lists and the law's per-pair constants
  World& world() { return world_; }
  const World& world() const { return world_; }
  const char* lawName() const;
  double globalKineticEnergy() const { return world_.globalKineticEnergy(); }
  std::int64_t globalParticleCount() const { return world_.globalParticleCount(); }
  // Collective: draws the current state and root writes the PNG. A view that cannot be drawn throws
  // InputError at `where`, the message led by `what` ("render stage") and the time.
  void renderPicture(const render::ViewOptions& view, const std::string& path, const SourceLocation& where,
                     const std::string& what);

 private:
  static constexpr std::int64_t chunkSteps = 100;

  // The timeline (timeline.cpp).
  void runFor(const scene::RunAction& run, std::size_t stageIndex);
  bool settled(double threshold);
  // Output (sampling.cpp, picture.cpp).
  void sampleIfDue(bool atEnd);
  io::SeriesRow seriesRow();
  void writeSnapshot(bool withContacts);  // withContacts: with [output] contacts, at the snapshots that store them
  io::FileHeader fileHeader() const;
  void refreshForces();
  io::SnapshotContacts snapshotContacts(const contact::ContactRecords& records) const;
  io::SnapshotDomains snapshotDomains() const;
  // Checkpoints (checkpointing.cpp).
  void catchStopSignals();
  void checkpointIfDue();
  void writeCheckpoint();
  void warnOfUnexpectedExits() const;

  scene::Scene scene_;
  const parallel::Context& context_;
  RunOptions options_;
  World world_;
  std::unique_ptr<Stepper> stepper_;
  std::unique_ptr<ParticleFactory> factory_;
  std::unique_ptr<Sources> sources_;
  std::unique_ptr<OutputSchedule> schedule_;
  std::unique_ptr<WallStressSampler> stress_;
  std::unique_ptr<ProgressReport> progress_;
  std::unique_ptr<io::OutputFile> output_;
  std::optional<io::OutputFile::Resume> resume_;  // set by restore()
  // Where the timeline is: the stage being executed (the stage count once all are done), the running
  // stage's last step (-1 outside a run stage) and its last settling check (J per particle).
  std::size_t currentStage_ = 0;
  std::int64_t stageTarget_ = -1;
  double previousCheckEnergy_ = 0.0;
  std::string checkpointPath_;                                     // empty: no checkpoints
  std::int64_t checkpointInterval_ = 0, lastCheckpointStep_ = -1;  // steps; 0: at the end and on a signal
};

}  // namespace silodem::run
