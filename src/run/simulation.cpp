#include "silodem/run/simulation.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include "silodem/core/error.hpp"
#include "silodem/core/random.hpp"
#include "silodem/io/output.hpp"
#include "silodem/run/compositions.hpp"
#include "silodem/scene/lattice.hpp"

namespace silodem::run {

namespace {

using Clock = std::chrono::steady_clock;

double effectiveModulus(const scene::Material& a, const scene::Material& b) {
  return 1.0 / ((1.0 - a.poissonRatio * a.poissonRatio) / a.youngsModulus +
                (1.0 - b.poissonRatio * b.poissonRatio) / b.youngsModulus);
}

// Hertz and hkk share one composition (hertz is hkk without damping) unless every contact is plain
// Hertz, which skips the damping term's square root.
scene::NormalLaw sceneNormalLaw(const scene::Scene& s) {
  bool allHertz = !s.contacts.empty();
  for (const auto& c : s.contacts) {
    if (c.normal == scene::NormalLaw::Linear) return scene::NormalLaw::Linear;
    allHertz &= c.normal == scene::NormalLaw::Hertz;
  }
  return allHertz ? scene::NormalLaw::Hertz : scene::NormalLaw::Hkk;
}

scene::TangentialLaw sceneTangentialLaw(const scene::Scene& s) {
  for (const auto& c : s.contacts)
    if (c.tangential == scene::TangentialLaw::Cundall) return scene::TangentialLaw::Cundall;
  return scene::TangentialLaw::None;
}

contact::ParamTable paramTable(const scene::Scene& s) {
  const int m = static_cast<int>(s.materials.size());
  contact::ParamTable table;
  table.columns = m;
  table.entries.resize(static_cast<std::size_t>(m) * m);
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) {
      const scene::Contact* c = s.contactBetween(a, b);
      if (!c) continue;
      contact::PairParams& p = table.entries[static_cast<std::size_t>(a) * m + b];
      p.stiffness = c->normal == scene::NormalLaw::Linear ? c->normalStiffness
                                                          : 4.0 / 3.0 * effectiveModulus(s.materials[a], s.materials[b]);
      p.normalDamping = c->normal == scene::NormalLaw::Hertz ? 0.0 : c->normalDamping;
      if (c->tangential == scene::TangentialLaw::Cundall) {
        p.tangentialStiffness = c->tangentialStiffness;
        p.tangentialDamping = c->tangentialDamping;
        p.friction = c->friction;
      }
    }
  return table;
}

std::int64_t stepsFor(double interval, double dt) {
  return interval > 0.0 ? std::max<std::int64_t>(1, std::llround(interval / dt)) : 0;
}

}  // namespace

Simulation::Simulation(const scene::Scene& scene, const parallel::Context& context, RunOptions options)
    : scene_(scene), context_(context), options_(options) {
  World& w = world_;
  w.context = &context_;
  const auto& sim = scene_.simulation;
  w.dt = sim.dt;
  w.gravity = sim.gravity;
  w.domainMin = sim.domain.min;
  w.domainMax = sim.domain.max;
  stepper_ = makeStepper(sceneNormalLaw(scene_), sceneTangentialLaw(scene_));
  stepper_->attach(w);
  const bool friction = sceneTangentialLaw(scene_) == scene::TangentialLaw::Cundall;
  w.store.rotates = friction;
  w.hasHistory = friction;
  w.pairParams = paramTable(scene_);
  w.wallParams = w.pairParams;
  for (const auto& wall : scene_.walls) {
    w.walls.emplace_back(wall.vertices, wall.material, wall.active);
    w.wallNames.push_back(wall.name);
  }
  w.wallForce.assign(w.walls.size(), Vec3::Zero());
  w.wallForceSums.resize(w.walls.size());
  seriesInterval_ = stepsFor(scene_.output.seriesEvery, w.dt);
  snapshotInterval_ = stepsFor(scene_.output.snapshotEvery, w.dt);
  for (const auto& stage : scene_.stages)
    if (const auto* r = std::get_if<scene::RunAction>(&stage.action)) plannedSteps_ += stepsFor(r->duration, w.dt);
  // The skin is set once from the largest radius the scene creates, so the cell grid keeps its shape.
  double largest = 0.0;
  for (const auto& stage : scene_.stages)
    if (const auto* c = std::get_if<scene::CreateAction>(&stage.action)) {
      if (const auto* list = std::get_if<std::vector<scene::ParticleInit>>(&c->what))
        for (const auto& p : *list) largest = std::max(largest, p.radius);
      else if (const auto* lattice = std::get_if<scene::LatticeFill>(&c->what))
        largest = std::max(largest, lattice->radius);
      else if (const auto* random = std::get_if<scene::RandomFill>(&c->what))
        largest = std::max(largest, random->radiusMax);
    }
  w.skin = sim.skin >= 0.0 ? sim.skin : 0.2 * largest;
  w.noteRadius(largest);
  w.rebalanceThreshold = sim.rebalanceThreshold;
  w.setUpGrid();
  // Under mpirun stdout is a pseudo-terminal whatever it is forwarded to: lines, not a live bar.
  progressOnTerminal_ = isatty(STDOUT_FILENO) && !std::getenv("OMPI_COMM_WORLD_RANK") && !std::getenv("PMI_RANK");
}

Simulation::~Simulation() = default;

const char* Simulation::lawName() const { return stepper_->name(); }

double Simulation::globalKineticEnergy() const {
  ExactSum e = world_.kineticEnergySum();
  context_.sumExact({&e, 1});
  return e.value();
}

std::int64_t Simulation::globalParticleCount() const {
  return context_.sum(static_cast<std::int64_t>(world_.store.owned));
}

// Every rank walks the same creation sequence and keeps the particles in its blocks: ids do not depend
// on the rank count.
void Simulation::addParticle(const Vec3& x, const Vec3& v, const Vec3& omega, double radius, int material) {
  const ParticleId id = nextId_++;
  if (world_.owns(x)) world_.store.add(id, x, v, omega, radius, scene_.materials[material].density, material);
}

void Simulation::create(const scene::CreateAction& action, std::size_t stageIndex) {
  world_.beginChange();
  const std::uint64_t seed = scene_.simulation.seed;
  if (const auto* list = std::get_if<std::vector<scene::ParticleInit>>(&action.what)) {
    for (const auto& p : *list) addParticle(p.position, p.velocity, p.angularVelocity, p.radius, p.material);
  } else if (const auto* lattice = std::get_if<scene::LatticeFill>(&action.what)) {
    const auto n = scene::latticeCounts(*lattice);
    for (std::int64_t k = 0; k < n[2]; ++k)
      for (std::int64_t j = 0; j < n[1]; ++j)
        for (std::int64_t i = 0; i < n[0]; ++i) {
          const ParticleId id = nextId_;
          auto uniform = [&](RandomPurpose purpose, std::uint64_t draw) {
            return 2.0 * randomUniform(seed, purpose, id, draw) - 1.0;
          };
          Vec3 x = scene::latticeSite(*lattice, i, j, k);
          Vec3 v = lattice->velocity;
          for (int c = 0; c < 3; ++c) {
            if (lattice->jitter > 0.0) x[c] += lattice->jitter * uniform(RandomPurpose::LatticeJitter, c);
            if (lattice->velocitySpread > 0.0) v[c] += lattice->velocitySpread * uniform(RandomPurpose::LatticeVelocity, c);
          }
          addParticle(x, v, Vec3::Zero(), lattice->radius, lattice->material);
        }
  } else if (const auto* random = std::get_if<scene::RandomFill>(&action.what)) {
    createRandom(*random, stageIndex);
  }
  world_.needsRebuild = true;
  world_.forcesStale = true;
}

// Candidates come from the counter-based generator in batches that every rank draws alike. A candidate
// is accepted when no rank reports an overlap with its particles or an active wall, and it overlaps
// no candidate accepted before it: the same particles with the same ids on any rank count.
void Simulation::createRandom(const scene::RandomFill& fill, std::size_t stageIndex) {
  const std::uint64_t seed = scene_.simulation.seed;
  const double rmax = std::max(fill.radiusMax, world_.largestRadius);
  geometry::CellGrid grid(fill.box.min, fill.box.max, 2.0 * rmax);
  std::vector<std::vector<std::uint32_t>> existing(grid.cellCount());
  const auto& st = world_.store;
  for (std::uint32_t i = 0; i < st.owned; ++i) existing[grid.cellOf(st.position[i])].push_back(i);
  struct Candidate {
    Vec3 x;
    double r;
  };
  std::vector<Candidate> accepted;
  std::vector<std::vector<std::uint32_t>> acceptedCells(grid.cellCount());
  auto overlapsIn = [&](const Vec3& x, double r, const std::vector<std::vector<std::uint32_t>>& cells, auto position,
                        auto radius) {
    const auto centre = grid.cellCoordinates(x);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::array<int, 3> c{centre[0] + dx, centre[1] + dy, centre[2] + dz};
          if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= grid.dims()[0] || c[1] >= grid.dims()[1] || c[2] >= grid.dims()[2])
            continue;
          for (std::uint32_t k : cells[grid.cellIndex(c)]) {
            const double reach = r + radius(k);
            if ((position(k) - x).squaredNorm() < reach * reach) return true;
          }
        }
    return false;
  };
  const std::int64_t maxAttempts = 200 * fill.count + 10000;
  const std::int64_t batch = 4096;
  std::vector<Candidate> candidates;
  std::vector<std::int64_t> blocked;
  for (std::int64_t first = 0; first < maxAttempts && static_cast<std::int64_t>(accepted.size()) < fill.count;
       first += batch) {
    const std::int64_t count = std::min(batch, maxAttempts - first);
    candidates.clear();
    blocked.assign(static_cast<std::size_t>(count), 0);
    for (std::int64_t k = 0; k < count; ++k) {
      const std::uint64_t index = (static_cast<std::uint64_t>(stageIndex) << 40) | static_cast<std::uint64_t>(first + k);
      auto u = [&](std::uint64_t draw) { return randomUniform(seed, RandomPurpose::RandomFill, index, draw); };
      Candidate c;
      c.r = fill.radiusMin + (fill.radiusMax - fill.radiusMin) * u(3);
      for (int axis = 0; axis < 3; ++axis) c.x[axis] = fill.box.min[axis] + (fill.box.max[axis] - fill.box.min[axis]) * u(axis);
      candidates.push_back(c);
      bool hit = overlapsIn(c.x, c.r, existing, [&](std::uint32_t i) { return st.position[i]; },
                            [&](std::uint32_t i) { return st.radius[i]; });
      for (const auto& wall : world_.walls)
        if (!hit && wall.active()) {
          const auto closest = wall.closestPoint(c.x);
          hit = closest.signedHeight > 0.0 && (closest.point - c.x).squaredNorm() < c.r * c.r;
        }
      blocked[static_cast<std::size_t>(k)] = hit ? 1 : 0;
    }
    context_.sumInPlace(blocked);
    for (std::int64_t k = 0; k < count && static_cast<std::int64_t>(accepted.size()) < fill.count; ++k) {
      const Candidate& c = candidates[static_cast<std::size_t>(k)];
      if (blocked[static_cast<std::size_t>(k)] ||
          overlapsIn(c.x, c.r, acceptedCells, [&](std::uint32_t i) { return accepted[i].x; },
                     [&](std::uint32_t i) { return accepted[i].r; }))
        continue;
      acceptedCells[grid.cellOf(c.x)].push_back(static_cast<std::uint32_t>(accepted.size()));
      accepted.push_back(c);
    }
  }
  if (static_cast<std::int64_t>(accepted.size()) < fill.count)
    throw InputError(scene_.stages[stageIndex].where,
                     "random fill placed only " + std::to_string(accepted.size()) + " of " + std::to_string(fill.count) +
                         " particles without overlap after " + std::to_string(maxAttempts) +
                         " attempts; enlarge the region or lower count or radius");
  for (const auto& c : accepted) addParticle(c.x, fill.velocity, Vec3::Zero(), c.r, fill.material);
}

void Simulation::executeStage(std::size_t index) {
  const scene::Stage& stage = scene_.stages[index];
  std::visit(
      [&](const auto& action) {
        using A = std::decay_t<decltype(action)>;
        if constexpr (std::is_same_v<A, scene::CreateAction>) {
          create(action, index);
        } else if constexpr (std::is_same_v<A, scene::RemoveAction>) {
          world_.removedCount += world_.removeIf([&](std::uint32_t i) { return action.region.contains(world_.store.position[i]); });
        } else if constexpr (std::is_same_v<A, scene::SwitchWallsAction>) {
          world_.beginChange();
          for (int w : action.walls) world_.walls[w].setActive(action.activate);
        } else if constexpr (std::is_same_v<A, scene::RunAction>) {
          runFor(action.duration, index);
        }
      },
      stage.action);
}

void Simulation::advanceSteps(std::int64_t steps) { stepper_->advance(world_, steps); }

void Simulation::refreshForces() {
  if (world_.forcesStale || world_.needsRebuild) stepper_->computeForces(world_, 0.0);
}

void Simulation::sampleIfDue(bool atEnd) {
  if (!output_) return;
  const std::int64_t step = world_.step;
  const bool series = lastSeriesStep_ != step && (lastSeriesStep_ < 0 || atEnd || (seriesInterval_ > 0 && step % seriesInterval_ == 0));
  const bool snapshot =
      lastSnapshotStep_ != step && (lastSnapshotStep_ < 0 || atEnd || (snapshotInterval_ > 0 && step % snapshotInterval_ == 0));
  if (!series && !snapshot) return;
  refreshForces();
  if (series) {
    io::SeriesRow row;
    row.time = world_.time();
    row.step = step;
    row.particleCount = globalParticleCount();
    row.contactCount = context_.sum(world_.contactCount);
    row.kineticEnergy = globalKineticEnergy();
    std::vector<ExactSum> forces;
    for (const auto& wall : world_.wallForceSums) forces.insert(forces.end(), wall.begin(), wall.end());
    context_.sumExact(forces);
    for (std::size_t k = 0; k < world_.walls.size(); ++k)
      row.wallForce.emplace_back(forces[3 * k].value(), forces[3 * k + 1].value(), forces[3 * k + 2].value());
    row.removedCount = context_.sum(world_.removedCount);
    output_->appendSeries(row);
    lastSeriesStep_ = step;
  }
  if (snapshot) {
    const auto& s = world_.store;
    io::SnapshotRows rows;
    rows.time = world_.time();
    rows.step = step;
    const std::size_t n = s.owned;
    rows.id = {s.id.data(), n};
    rows.position = {s.position.data(), n};
    rows.velocity = {s.velocity.data(), n};
    if (s.rotates) rows.angularVelocity = {s.angularVelocity.data(), n};
    rows.radius = {s.radius.data(), n};
    rows.material = {s.material.data(), n};
    output_->writeSnapshot(rows);
    lastSnapshotStep_ = step;
  }
}

void Simulation::progress(bool final) {
  if (options_.quiet) return;
  // Rank 0 keeps the clock; the others follow its decision, since the figures are collective.
  const auto now = Clock::now();
  const double sinceLast = std::chrono::duration<double>(now - lastProgress_).count();
  if (!context_.broadcastFromRoot(final || sinceLast >= (progressOnTerminal_ ? 0.5 : 3.0))) return;
  lastProgress_ = now;
  const std::int64_t particles = globalParticleCount();
  const std::int64_t contacts = context_.sum(world_.contactCount);
  const double energy = globalKineticEnergy();
  if (!context_.isRoot()) return;
  const double elapsed = std::chrono::duration<double>(now - started_).count();
  const double rate = elapsed > 0 ? doneSteps_ / elapsed : 0.0;
  const double left = rate > 0 ? (plannedSteps_ - doneSteps_) / rate : 0.0;
  char line[320];
  int length = std::snprintf(line, sizeof line,
                             "step %lld  t = %.6g s  particles %lld  contacts %lld  KE %.4g J  %.0f steps/s  left %.0f s",
                             static_cast<long long>(world_.step), world_.time(), static_cast<long long>(particles),
                             static_cast<long long>(contacts), energy, rate, left);
  if (context_.size() > 1 && length > 0 && length < static_cast<int>(sizeof line))
    std::snprintf(line + length, sizeof line - length, "  imbalance %.3f", world_.imbalance);
  if (progressOnTerminal_) {
    const double fraction = plannedSteps_ > 0 ? static_cast<double>(doneSteps_) / plannedSteps_ : 1.0;
    const int filled = static_cast<int>(20 * fraction);
    std::printf("\r[%.*s%*s] %3.0f%%  %s\033[K", filled, "====================", 20 - filled, "", 100 * fraction, line);
    if (final) std::printf("\n");
  } else {
    std::printf("%s\n", line);
  }
  std::fflush(stdout);
}

void Simulation::runFor(double duration, std::size_t stageIndex) {
  const std::int64_t steps = std::max<std::int64_t>(1, std::llround(duration / world_.dt));
  const std::int64_t target = world_.step + steps;
  const PhaseTimes before = world_.times;
  const std::int64_t rebuildsBefore = world_.rebuildCount;
  const auto begin = Clock::now();
  double particleSteps = 0.0;
  while (world_.step < target) {
    sampleIfDue(false);
    std::int64_t chunk = std::min<std::int64_t>(target - world_.step, 100);
    for (std::int64_t interval : {seriesInterval_, snapshotInterval_})
      if (interval > 0) chunk = std::min(chunk, interval - world_.step % interval);
    particleSteps += static_cast<double>(world_.store.owned) * chunk;
    stepper_->advance(world_, chunk);
    doneSteps_ += chunk;
    progress(false);
  }
  if (options_.timings) {
    // Per-phase figures are rank 0's time per global particle-step (on one rank, simply the cost per
    // particle-step); communication includes waiting for slower ranks.
    const double wall = std::chrono::duration<double>(Clock::now() - begin).count();
    const double total = context_.max(wall);
    std::int64_t steppedParticles = static_cast<std::int64_t>(particleSteps);
    context_.sumInPlace({&steppedParticles, 1});
    const double perStep = 1e6 / std::max<double>(1.0, static_cast<double>(steppedParticles));
    const PhaseTimes& after = world_.times;
    const double force = after.force - before.force, integrate = after.integrate - before.integrate,
                 neighbour = after.neighbour - before.neighbour,
                 communication = after.communication - before.communication;
    const std::int64_t particles = globalParticleCount();
    const std::int64_t migrations = context_.sum(world_.migratedCount);
    // Contacts per particle as a coordination number: a pair contact counts for both its particles.
    const std::int64_t contacts = context_.sum(world_.contactCount + world_.pairContactCount);
    if (context_.isRoot())
      std::printf(
          "timing stage=%zu steps=%lld particles=%lld seconds=%.4f us_per_particle_step=%.5f contacts_per_particle=%.3f "
          "force_us=%.5f integrate_us=%.5f neighbour_us=%.5f other_us=%.5f comm_us=%.5f rebuilds=%lld ranks=%d "
          "imbalance=%.3f peak_imbalance=%.3f rebalances=%lld migrations=%lld\n",
          stageIndex, static_cast<long long>(steps), static_cast<long long>(particles), total, total * perStep,
          particles > 0 ? static_cast<double>(contacts) / particles : 0.0, force * perStep, integrate * perStep,
          neighbour * perStep, std::max(0.0, wall - force - integrate - neighbour - communication) * perStep,
          communication * perStep, static_cast<long long>(world_.rebuildCount - rebuildsBefore), context_.size(),
          world_.imbalance, world_.peakImbalance, static_cast<long long>(world_.rebalanceCount),
          static_cast<long long>(migrations));
  }
}

void Simulation::run() {
  started_ = lastProgress_ = Clock::now();
  if (!scene_.output.file.empty()) {
    io::FileHeader header;
    for (const auto& m : scene_.materials) header.materialNames.push_back(m.name);
    for (const auto& w : scene_.walls) {
      header.wallNames.push_back(w.name);
      header.wallVertices.push_back(w.vertices);
    }
    output_ = std::make_unique<io::OutputFile>(scene_.output.file, header);
  }
  try {
    for (std::size_t k = 0; k < scene_.stages.size(); ++k) executeStage(k);
    sampleIfDue(true);
  } catch (...) {
    if (!options_.quiet && context_.isRoot() && progressOnTerminal_) std::printf("\n");
    output_.reset();  // closes the file: what was written stays readable
    throw;
  }
  progress(true);
  output_.reset();
}

}  // namespace silodem::run
