#pragma once
// The simulation: builds the World from a scene, walks the timeline, writes output, reports progress.
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "silodem/parallel/context.hpp"
#include "silodem/run/stepper.hpp"
#include "silodem/run/world.hpp"
#include "silodem/scene/scene.hpp"

#include "silodem/io/output.hpp"
#include "silodem/render/view.hpp"

namespace silodem::run {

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
  double globalKineticEnergy() const;
  // Collective: draws the current state and root writes the PNG. A view that cannot be drawn throws
  // InputError at `where`, the message led by `what` ("render stage") and the time.
  void renderPicture(const render::ViewOptions& view, const std::string& path, const SourceLocation& where,
                     const std::string& what);
  std::int64_t globalParticleCount() const;

 private:
  // A source's progress: what it has poured and when it pours next.
  // Each particle a source pours has a serial number that fixes its radius; it waits (pending) until a
  // place is found for it, so a crowded region does not favour the small sizes.
  struct Pour {
    std::size_t stage = 0;
    std::int64_t startStep = 0, nextStep = 0, intervalSteps = 1;
    std::int64_t inserted = 0;
    double insertedMass = 0.0;     // kg, summed in insertion order (the same on every rank)
    std::int64_t opened = 0;       // serials drawn so far
    double openedMass = 0.0;       // kg, their mass
    std::vector<std::int64_t> pending;  // serials drawn but not placed yet
    std::int64_t rounds = 0;       // placement rounds so far: each draws new positions
    bool done = false;
    bool warnedBehind = false;
  };
  // One series interval's wall-stress sums over all ranks.
  struct StressPart {
    std::vector<double> sums;
    std::int64_t steps = 0;
  };
  static constexpr std::int64_t chunkSteps = 100;

  void create(const scene::CreateAction& action, std::size_t stageIndex);
  void createRandom(const scene::RandomFill& fill, std::size_t stageIndex);
  double sourceInterval(const scene::SourceAction& source) const;
  void startSource(const scene::SourceAction& source, std::size_t stageIndex);
  void pourDue();
  bool poursDone() const;
  bool settled(double threshold);
  void runFor(const scene::RunAction& run, std::size_t stageIndex);
  void sampleIfDue(bool force);
  void setUpWallStress();
  void wallStressRow(io::SeriesRow& row);
  void catchStopSignals();
  void checkpointIfDue();
  void writeCheckpoint();
  io::FileHeader fileHeader() const;
  void refreshForces();
  io::SnapshotContacts snapshotContacts(const contact::ContactRecords& records) const;
  io::SnapshotDomains snapshotDomains() const;
  void progress(bool final);
  void addParticle(const Vec3& x, const Vec3& v, const Vec3& omega, double radius, int material);

  scene::Scene scene_;
  const parallel::Context& context_;
  RunOptions options_;
  World world_;
  std::unique_ptr<Stepper> stepper_;
  std::unique_ptr<io::OutputFile> output_;
  ParticleId nextId_ = 0;
  std::vector<Pour> pours_;
  std::int64_t stageTarget_ = -1;  // the running stage's last step; -1 outside a run stage
  double previousCheckEnergy_ = 0.0;  // J per particle at the last settling check of the running stage
  std::int64_t seriesInterval_ = 0, snapshotInterval_ = 0, checkpointInterval_ = 0;  // steps; 0: start and end only
  std::int64_t lastSeriesStep_ = -1, lastSnapshotStep_ = -1;
  std::int64_t renderInterval_ = 0, lastRenderStep_ = -1;  // [output] render_every; frames at its multiples
  std::vector<double> stressArea_;          // m², (wall, bin)
  std::vector<StressPart> stressWindow_;    // the last stressWindowRows_ intervals, oldest first
  std::int64_t stressWindowRows_ = 1;
  std::string checkpointPath_;              // empty: no checkpoints
  std::int64_t lastCheckpointStep_ = -1;
  std::size_t currentStage_ = 0;           // the stage being executed; the stage count once all are done
  std::optional<io::OutputFile::Resume> resume_;  // set by restore()
  std::int64_t plannedSteps_ = 0, doneSteps_ = 0;
  std::chrono::steady_clock::time_point started_, lastProgress_;
  bool progressOnTerminal_ = false;
};

}  // namespace silodem::run
