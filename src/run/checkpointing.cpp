// Checkpoint and restart: everything the timeline needs to go on bit for bit as if uninterrupted, on
// any rank count. Written at chunk boundaries, which fall on the same steps in both runs.
#include <csignal>
#include <cstdio>
#include <type_traits>

#include "silodem/io/checkpoint.hpp"
#include "silodem/run/simulation.hpp"

namespace silodem::run {

namespace {

volatile std::sig_atomic_t stopSignal = 0;

extern "C" void onStopSignal(int signal) { stopSignal = signal; }

constexpr std::size_t particleChunk = 65536;

// A field's column of the first n particles as checkpoint rows, and rows [first, first + count) read back.
void writeColumn(io::CheckpointWriter& out, const char* name, const std::vector<Vec3>& column, std::size_t n) {
  out.rows(name, n ? std::span<const double>(column.data()->data(), 3 * n) : std::span<const double>(), 3);
}
template <class T>
void writeColumn(io::CheckpointWriter& out, const char* name, const std::vector<T>& column, std::size_t n) {
  out.rows(name, std::span<const T>(column.data(), n), 1);
}
template <class T>
std::vector<T> readColumn(const io::CheckpointReader& in, const char* name, std::uint64_t first, std::uint64_t count) {
  if constexpr (std::is_same_v<T, Vec3>) {
    const auto flat = in.doubles(name, first, count);
    std::vector<Vec3> values(flat.size() / 3);
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
    return values;
  } else if constexpr (std::is_same_v<T, double>) {
    return in.doubles(name, first, count);
  } else if constexpr (std::is_same_v<T, std::int32_t>) {
    return in.smallIntegers(name, first, count);
  } else {
    static_assert(std::is_same_v<T, std::uint64_t>, "a particle field of a type checkpoints do not store");
    return in.unsignedIntegers(name, first, count);
  }
}
constexpr std::size_t pourFields = 10;  // integers per source in "pours"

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
  stepper_->schedule().settle();
  if (output_) output_->flush();
  const auto& st = world_.store;
  io::CheckpointWriter out(checkpointPath_);
  out.text("scene_text", scene_.text);
  out.attribute("step", world_.step);
  out.attribute("next_id", static_cast<std::int64_t>(nextId_));
  out.attribute("stage", static_cast<std::int64_t>(currentStage_));
  out.attribute("stage_target", stageTarget_);
  out.attribute("series_rows", output_ ? static_cast<std::int64_t>(output_->seriesRows()) : 0);
  out.attribute("snapshot_count", output_ ? output_->snapshotCount() : 0);
  out.attribute("last_series_step", lastSeriesStep_);
  out.attribute("last_snapshot_step", lastSnapshotStep_);
  out.attribute("done_steps", doneSteps_);
  const double previousCheck = previousCheckEnergy_;
  out.global("previous_check_energy", std::span<const double>(&previousCheck, 1));
  out.attribute("ranks", context_.size());

  std::vector<std::int64_t> active;
  for (const auto& wall : world_.walls) active.push_back(wall.active() ? 1 : 0);
  out.global("walls_active", active);
  std::int64_t removed = context_.sum(world_.removedCount);
  out.global("removed_count", std::span<const std::int64_t>(&removed, 1));
  ExactSum removedMass = world_.removedMass;
  context_.sumExact({&removedMass, 1});
  out.global("removed_mass_limbs", std::span<const std::int64_t>(removedMass.raw()));
  stepper_->schedule().save(out);

  std::vector<std::int64_t> pours, pending;
  std::vector<double> pourMass;
  for (const Pour& p : pours_) {
    pours.insert(pours.end(), {static_cast<std::int64_t>(p.stage), p.startStep, p.nextStep, p.intervalSteps, p.inserted,
                               p.opened, p.rounds, p.done ? 1 : 0, p.warnedBehind ? 1 : 0,
                               static_cast<std::int64_t>(p.pending.size())});
    pourMass.insert(pourMass.end(), {p.insertedMass, p.openedMass});
    pending.insert(pending.end(), p.pending.begin(), p.pending.end());
  }
  out.global("pours", pours);
  out.global("pour_mass", pourMass);
  out.global("pour_pending", pending);

  // Wall stress: the window's intervals and the sums since the last row, over all ranks.
  std::vector<double> window;
  std::vector<std::int64_t> windowSteps;
  for (const auto& part : stressWindow_) {
    window.insert(window.end(), part.sums.begin(), part.sums.end());
    windowSteps.push_back(part.steps);
  }
  out.global("stress_window", window);
  out.global("stress_window_steps", windowSteps);
  std::vector<ForceSum> current = world_.wallStress.sums;
  context_.sumExact(current);
  std::vector<std::int64_t> limbs;
  for (auto& sum : current) limbs.insert(limbs.end(), sum.raw().begin(), sum.raw().end());
  out.global("stress_current_limbs", limbs);
  out.attribute("stress_current_steps", world_.wallStress.steps);

  st.forEachField([&](const auto& field, const auto& column) {
    if (field.checkpointed) writeColumn(out, field.name, column, st.owned);
  });

  // Springs: each once, from the rank that owns its lower-id particle.
  std::vector<std::uint64_t> pairIds, wallIds;
  std::vector<double> pairSprings, wallSprings;
  if (world_.hasHistory) {
    const auto springs = contact::saveSprings(st, world_.pairs, world_.wallContacts, true);
    for (const auto& p : springs.pairs) {
      pairIds.insert(pairIds.end(), {p.a, p.b});
      pairSprings.insert(pairSprings.end(), p.spring.data(), p.spring.data() + 3);
    }
    for (const auto& w : springs.walls) {
      wallIds.insert(wallIds.end(), {w.particle, w.wall});
      wallSprings.insert(wallSprings.end(), w.spring.data(), w.spring.data() + 3);
    }
  }
  out.rows("pair_spring_ids", pairIds, 2);
  out.rows("pair_springs", pairSprings, 3);
  out.rows("wall_spring_ids", wallIds, 2);
  out.rows("wall_springs", wallSprings, 3);
  out.commit();
  lastCheckpointStep_ = world_.step;
}

void Simulation::restore(const std::string& checkpointPath) {
  const io::CheckpointReader in(checkpointPath);
  auto mismatch = [&](const std::string& what) {
    throw InputError(SourceLocation{scene_.path, 1, 1},
                     "checkpoint '" + checkpointPath + "' does not belong to this scene: " + what +
                         "; restart with the scene file it was written for (stages may be appended at its end)");
  };
  const std::string written = in.text("scene_text");
  if (scene_.text.compare(0, written.size(), written) != 0) mismatch("the scene file has changed since the checkpoint");

  world_.saveSpringsAndDropGhosts();
  world_.store = particles::ParticleStore{};
  world_.store.rotates = world_.hasHistory;
  world_.step = in.integerAttribute("step");
  nextId_ = static_cast<ParticleId>(in.integerAttribute("next_id"));
  currentStage_ = static_cast<std::size_t>(in.integerAttribute("stage"));
  stageTarget_ = in.integerAttribute("stage_target");
  if (currentStage_ > scene_.stages.size()) mismatch("it is at stage " + std::to_string(currentStage_ + 1));
  lastSeriesStep_ = in.integerAttribute("last_series_step");
  lastSnapshotStep_ = in.integerAttribute("last_snapshot_step");
  lastCheckpointStep_ = world_.step;
  doneSteps_ = in.integerAttribute("done_steps");
  previousCheckEnergy_ = in.doubles("previous_check_energy").at(0);
  resume_ = io::OutputFile::Resume{static_cast<std::uint64_t>(in.integerAttribute("series_rows")),
                                   static_cast<int>(in.integerAttribute("snapshot_count"))};

  const auto active = in.integers("walls_active");
  if (active.size() != world_.walls.size()) mismatch("it has " + std::to_string(active.size()) + " walls");
  for (std::size_t w = 0; w < active.size(); ++w) world_.walls[w].setActive(active[w] != 0);
  world_.removedCount = 0;
  world_.removedMass = ExactSum{};
  if (context_.isRoot()) {
    world_.removedCount = in.integers("removed_count").at(0);
    const auto limbs = in.integers("removed_mass_limbs");
    if (limbs.size() != ExactSum::limbs) mismatch("its removed mass has another width");
    std::copy(limbs.begin(), limbs.end(), world_.removedMass.raw().begin());
  }
  stepper_->schedule().restore(in);

  const auto pours = in.integers("pours");
  const auto pourMass = in.doubles("pour_mass");
  const auto pending = in.integers("pour_pending");
  pours_.clear();
  std::size_t nextPending = 0;
  for (std::size_t k = 0; 2 * k < pourMass.size(); ++k) {
    const std::int64_t* v = &pours[pourFields * k];
    Pour p;
    p.stage = static_cast<std::size_t>(v[0]);
    p.startStep = v[1];
    p.nextStep = v[2];
    p.intervalSteps = v[3];
    p.inserted = v[4];
    p.opened = v[5];
    p.rounds = v[6];
    p.done = v[7] != 0;
    p.warnedBehind = v[8] != 0;
    p.pending.assign(pending.begin() + static_cast<std::ptrdiff_t>(nextPending),
                     pending.begin() + static_cast<std::ptrdiff_t>(nextPending + v[9]));
    nextPending += static_cast<std::size_t>(v[9]);
    p.insertedMass = pourMass[2 * k];
    p.openedMass = pourMass[2 * k + 1];
    if (p.stage >= scene_.stages.size() || !std::holds_alternative<scene::SourceAction>(scene_.stages[p.stage].action))
      mismatch("its source at stage " + std::to_string(p.stage + 1) + " is not a source here");
    pours_.push_back(p);
  }

  auto& stress = world_.wallStress;
  const auto window = in.doubles("stress_window");
  const auto windowSteps = in.integers("stress_window_steps");
  const auto limbs = in.integers("stress_current_limbs");
  if (limbs.size() != stress.sums.size() * ForceSum::limbs) mismatch("its wall-stress bins differ");
  stressWindow_.clear();
  const std::size_t width = stress.sums.size();
  for (std::size_t k = 0; k < windowSteps.size(); ++k)
    stressWindow_.push_back({std::vector<double>(window.begin() + k * width, window.begin() + (k + 1) * width), windowSteps[k]});
  stress.clear();
  if (context_.isRoot())
    for (std::size_t k = 0; k < stress.sums.size(); ++k)
      std::copy_n(limbs.begin() + k * ForceSum::limbs, ForceSum::limbs, stress.sums[k].raw().begin());
  stress.steps = in.integerAttribute("stress_current_steps");

  // Every rank reads all rows in chunks and keeps those in its domain at their last rebuild.
  auto& st = world_.store;
  const std::uint64_t total = in.rowCount("id");
  for (std::uint64_t first = 0; first < total; first += particleChunk) {
    const auto id = in.unsignedIntegers("id", first, particleChunk);
    const auto reference = readColumn<Vec3>(in, "position_at_rebuild", first, particleChunk);
    const auto material = in.smallIntegers("material", first, particleChunk);
    std::vector<std::size_t> mine;
    for (std::size_t i = 0; i < id.size(); ++i) {
      if (!world_.owns(reference[i])) continue;
      if (material[i] < 0 || static_cast<std::size_t>(material[i]) >= scene_.materials.size())
        mismatch("particle " + std::to_string(id[i]) + " has material " + std::to_string(material[i]));
      mine.push_back(i);
    }
    const std::size_t start = st.size();
    st.appendOwned(mine.size());
    st.forEachField([&](const auto& field, auto& column) {
      if (!field.checkpointed) return;
      const auto values = readColumn<particles::detail::ValueOf<decltype(column)>>(in, field.name, first, particleChunk);
      for (std::size_t k = 0; k < mine.size(); ++k) column[start + k] = values[mine[k]];
    });
    for (std::size_t k = start; k < st.size(); ++k) st.deriveMass(k, scene_.materials[st.material[k]].density);
  }
  contact::SavedSprings springs;
  if (world_.hasHistory) {
    const auto pairIds = in.unsignedIntegers("pair_spring_ids");
    const auto pairSprings = in.doubles("pair_springs");
    for (std::size_t k = 0; 2 * k < pairIds.size(); ++k)
      springs.pairs.push_back({pairIds[2 * k], pairIds[2 * k + 1],
                               Vec3(pairSprings[3 * k], pairSprings[3 * k + 1], pairSprings[3 * k + 2])});
    const auto wallIds = in.unsignedIntegers("wall_spring_ids");
    const auto wallSprings = in.doubles("wall_springs");
    for (std::size_t k = 0; 2 * k < wallIds.size(); ++k)
      springs.walls.push_back({wallIds[2 * k], static_cast<std::uint32_t>(wallIds[2 * k + 1]),
                               Vec3(wallSprings[3 * k], wallSprings[3 * k + 1], wallSprings[3 * k + 2])});
    contact::sortSprings(springs);
  }
  world_.keepSprings(std::move(springs));
  stepper_->rebuild(world_, World::Rebuild::AsAtCheckpoint);
  // The forces at the last step came with the checkpoint; the wall totals for the next sample are
  // made by the next step.
}

}  // namespace silodem::run
