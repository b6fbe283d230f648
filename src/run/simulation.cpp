#include "silodem/run/simulation.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "silodem/core/error.hpp"
#include "silodem/core/format.hpp"
#include "silodem/core/random.hpp"
#include "silodem/io/output.hpp"
#include "silodem/run/compositions.hpp"
#include "silodem/scene/lattice.hpp"
#include "placement.hpp"
#include "state_digest.hpp"

namespace silodem::run {

namespace {

using Clock = std::chrono::steady_clock;

double effectiveModulus(const scene::Material& a, const scene::Material& b) {
  return 1.0 / ((1.0 - a.poissonRatio * a.poissonRatio) / a.youngsModulus +
                (1.0 - b.poissonRatio * b.poissonRatio) / b.youngsModulus);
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
        p.rollingFriction = c->rollingFriction;
      }
    }
  return table;
}

std::int64_t stepsFor(double interval, double dt) {
  return interval > 0.0 ? std::max<std::int64_t>(1, std::llround(interval / dt)) : 0;
}

struct NewParticle {
  Vec3 x, v, omega;
  double radius;
  int material;
};

// The particles a list or lattice create stage makes, in creation order (the same on every rank);
// `firstId` is the first one's id (a lattice's jitter and velocity spread are drawn by id).
void forEachCreated(const scene::CreateAction& action, std::uint64_t seed, ParticleId firstId,
                    const std::function<void(const NewParticle&)>& visit) {
  if (const auto* list = std::get_if<std::vector<scene::ParticleInit>>(&action.what)) {
    for (const auto& p : *list) visit({p.position, p.velocity, p.angularVelocity, p.radius, p.material});
  } else if (const auto* lattice = std::get_if<scene::LatticeFill>(&action.what)) {
    const auto n = scene::latticeCounts(*lattice);
    ParticleId id = firstId;
    for (std::int64_t k = 0; k < n[2]; ++k)
      for (std::int64_t j = 0; j < n[1]; ++j)
        for (std::int64_t i = 0; i < n[0]; ++i, ++id) {
          auto uniform = [&](RandomPurpose purpose, std::uint64_t draw) {
            return 2.0 * randomUniform(seed, purpose, id, draw) - 1.0;
          };
          Vec3 x = scene::latticeSite(*lattice, i, j, k);
          Vec3 v = lattice->velocity;
          for (int c = 0; c < 3; ++c) {
            if (lattice->jitter > 0.0) x[c] += lattice->jitter * uniform(RandomPurpose::LatticeJitter, c);
            if (lattice->velocitySpread > 0.0) v[c] += lattice->velocitySpread * uniform(RandomPurpose::LatticeVelocity, c);
          }
          visit({x, v, Vec3::Zero(), lattice->radius, lattice->material});
        }
  }
}

// The particles of a list or lattice must not overlap those that exist when it is created (the parser
// checked them among themselves; random fills and sources place theirs around what exists). Each rank
// looks among its own particles, binned by Placement; the first new particle in creation order that
// overlaps one, and the smallest id it overlaps, are reported alike on every rank, whatever their
// number. Touching, to within rounding (1e-9 of the radii), is not overlapping.
void requireRoom(const World& world, const parallel::Context& context, const scene::CreateAction& action,
                 const SourceLocation& where, std::uint64_t seed, ParticleId firstId) {
  const auto& st = world.store;
  if (context.sum(static_cast<std::int64_t>(st.owned)) == 0) return;
  constexpr double inf = std::numeric_limits<double>::infinity();
  Vec3 low = Vec3::Constant(inf), high = Vec3::Constant(-inf);
  double largest = 0.0;
  std::int64_t count = 0;
  forEachCreated(action, seed, firstId, [&](const NewParticle& p) {
    low = low.cwiseMin(p.x - Vec3::Constant(p.radius));
    high = high.cwiseMax(p.x + Vec3::Constant(p.radius));
    largest = std::max(largest, p.radius);
    ++count;
  });
  if (count == 0) return;
  // Cells a largest diameter wide, or the new particles' mean spacing where they are sparser: about as
  // many cells as new particles.
  const double spacing = std::cbrt((high - low).prod() / static_cast<double>(count));
  const Placement placement(world, context, scene::Box{low, high}, std::max(largest, 0.5 * spacing));
  std::int64_t index = 0, hitIndex = -1;
  std::uint32_t hit = 0;  // the store index of the existing particle
  NewParticle hitParticle{};
  forEachCreated(action, seed, firstId, [&](const NewParticle& p) {
    if (hitIndex < 0) {
      Candidate c;
      c.x = p.x;
      c.r = p.radius;
      for (const std::uint32_t k : placement.overlapping(c)) {
        const double reach = p.radius + st.radius[k];
        if (reach - (st.position[k] - p.x).norm() <= 1e-9 * reach) continue;
        if (hitIndex < 0 || st.id[k] < st.id[hit]) hit = k;
        hitIndex = index;
        hitParticle = p;
      }
    }
    ++index;
  });
  // Indices and ids are far below 2^53, exact as doubles.
  const double first = -context.max(hitIndex >= 0 ? -static_cast<double>(hitIndex) : -inf);
  if (first == inf) return;
  const bool mine = hitIndex >= 0 && static_cast<double>(hitIndex) == first;
  const double smallestId = -context.max(mine ? -static_cast<double>(st.id[hit]) : -inf);
  std::optional<std::string> message;
  if (mine && static_cast<double>(st.id[hit]) == smallestId) {
    const bool list = std::holds_alternative<std::vector<scene::ParticleInit>>(action.what);
    const double reach = hitParticle.radius + st.radius[hit];
    const double distance = (st.position[hit] - hitParticle.x).norm();
    message = "create stage at t = " + formatNumber(world.time(), 6) + " s: the new particle " +
              (list ? "particles[" : "at lattice site ") + std::to_string(hitIndex) + (list ? "]" : "") + " (id " +
              std::to_string(firstId + static_cast<ParticleId>(hitIndex)) + ") at " + formatVec(hitParticle.x) +
              " m, radius " + formatNumber(hitParticle.radius, 6) + " m, overlaps the existing particle id " +
              std::to_string(st.id[hit]) + " at " + formatVec(st.position[hit]) + " m, radius " +
              formatNumber(st.radius[hit], 6) + " m, by " + formatNumber(reach - distance, 6) + " m (centres " +
              formatNumber(distance, 6) + " m apart, less than the sum of the radii " + formatNumber(reach, 6) +
              " m); particles may touch but not overlap: create them where there is room (a remove stage can "
              "clear the region first), or use a random fill or a source, which place new particles around the "
              "existing ones";
  }
  throw InputError(where, *context.firstMessage(message));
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
  const scene::Composition composition = scene::compositionOf(scene_.contacts);
  stepper_ = makeStepper(composition, context_);
  w.store.rotates = composition.friction;
  w.hasHistory = composition.friction;
  w.params = paramTable(scene_);
  for (const auto& wall : scene_.walls) {
    w.walls.emplace_back(wall.vertices, wall.material, wall.active);
    w.wallNames.push_back(wall.name);
  }
  w.wallForceSums.resize(w.walls.size());
  seriesInterval_ = stepsFor(scene_.output.seriesEvery, w.dt);
  checkpointInterval_ = stepsFor(scene_.output.checkpointEvery, w.dt);
  if (!scene_.output.checkpointFile.empty())
    checkpointPath_ = scene_.output.checkpointFile;
  else if (!scene_.output.file.empty())
    checkpointPath_ = std::filesystem::path(scene_.output.file).replace_extension(".checkpoint.h5").string();
  catchStopSignals();
  snapshotInterval_ = stepsFor(scene_.output.snapshotEvery, w.dt);
  renderInterval_ = stepsFor(scene_.output.renderEvery, w.dt);
  for (const auto& stage : scene_.stages)
    if (const auto* r = std::get_if<scene::RunAction>(&stage.action)) plannedSteps_ += stepsFor(r->duration, w.dt);
  // The skin is set once from the radii the scene creates, so the cell grid keeps its shape: a tenth of
  // the largest diameter, but at most the smallest diameter, so that wide size ratios do not give the
  // small spheres huge candidate lists.
  double largest = 0.0, smallest = std::numeric_limits<double>::infinity();
  auto note = [&](double low, double high) {
    smallest = std::min(smallest, low);
    largest = std::max(largest, high);
  };
  for (const auto& stage : scene_.stages)
    if (const auto* c = std::get_if<scene::CreateAction>(&stage.action)) {
      if (const auto* list = std::get_if<std::vector<scene::ParticleInit>>(&c->what))
        for (const auto& p : *list) note(p.radius, p.radius);
      else if (const auto* lattice = std::get_if<scene::LatticeFill>(&c->what))
        note(lattice->radius, lattice->radius);
      else if (const auto* random = std::get_if<scene::RandomFill>(&c->what))
        note(random->radiusMin, random->radiusMax);
    } else if (const auto* source = std::get_if<scene::SourceAction>(&stage.action)) {
      note(source->radius.min, source->radius.max);
    }
  w.skin = sim.skin >= 0.0 ? sim.skin : std::min(0.2 * largest, 2.0 * smallest);
  w.noteRadius(largest);
  w.rebalanceThreshold = sim.rebalanceThreshold;
  w.setUpGrid();
  setUpWallStress();
  // Under mpirun stdout is a pseudo-terminal whatever it is forwarded to: lines, not a live bar.
  progressOnTerminal_ = isatty(STDOUT_FILENO) && !std::getenv("OMPI_COMM_WORLD_RANK") && !std::getenv("PMI_RANK");
}

Simulation::~Simulation() { appendStateDigest(world_); }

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
  const std::uint64_t seed = scene_.simulation.seed;
  if (const auto* random = std::get_if<scene::RandomFill>(&action.what)) {
    world_.saveSpringsAndDropGhosts();
    createRandom(*random, stageIndex);
  } else {
    requireRoom(world_, context_, action, scene_.stages[stageIndex].where, seed, nextId_);
    world_.saveSpringsAndDropGhosts();
    forEachCreated(action, seed, nextId_,
                   [&](const NewParticle& p) { addParticle(p.x, p.v, p.omega, p.radius, p.material); });
  }
  world_.needsRebuild = true;
  world_.forcesStale = true;
}

// Candidates come from the counter-based generator; Placement accepts the same ones on any rank count,
// so the particles and their ids do not depend on it.
void Simulation::createRandom(const scene::RandomFill& fill, std::size_t stageIndex) {
  const std::uint64_t seed = scene_.simulation.seed;
  const std::int64_t maxAttempts = 200 * fill.count + 10000;
  Placement placement(world_, context_, fill.box, fill.radiusMax);
  placement.place(
      maxAttempts,
      [&](std::int64_t k) {
        const std::uint64_t index = (static_cast<std::uint64_t>(stageIndex) << 40) | static_cast<std::uint64_t>(k);
        auto u = [&](std::uint64_t draw) { return randomUniform(seed, RandomPurpose::RandomFill, index, draw); };
        Candidate c;
        c.r = fill.radiusMin + (fill.radiusMax - fill.radiusMin) * u(3);
        for (int axis = 0; axis < 3; ++axis) c.x[axis] = fill.box.min[axis] + (fill.box.max[axis] - fill.box.min[axis]) * u(axis);
        return c;
      },
      [&](const Candidate&) { return static_cast<std::int64_t>(placement.accepted().size()) < fill.count; });
  const auto& accepted = placement.accepted();
  if (static_cast<std::int64_t>(accepted.size()) < fill.count)
    throw InputError(scene_.stages[stageIndex].where,
                     "random fill placed only " + std::to_string(accepted.size()) + " of " + std::to_string(fill.count) +
                         " particles without overlap after " + std::to_string(maxAttempts) +
                         " attempts; enlarge the region or lower count or radius");
  for (const auto& c : accepted) addParticle(c.x, fill.velocity, Vec3::Zero(), c.r, fill.material);
}

double Simulation::sourceInterval(const scene::SourceAction& source) const {
  if (source.interval > 0.0) return source.interval;
  // Long enough for a new particle to move one largest diameter, so the next ones find room.
  const double distance = 2.0 * source.radius.max;
  const double g = world_.gravity.norm();
  const double v0 = g > 0.0 ? std::max(0.0, source.velocity.dot(world_.gravity) / g) : source.velocity.norm();
  if (g > 0.0) return (-v0 + std::sqrt(v0 * v0 + 2.0 * g * distance)) / g;
  if (v0 > 0.0) return distance / v0;
  return 100.0 * world_.dt;
}

void Simulation::startSource(const scene::SourceAction& source, std::size_t stageIndex) {
  Pour pour;
  pour.stage = stageIndex;
  pour.startStep = pour.nextStep = world_.step;
  pour.intervalSteps = stepsFor(sourceInterval(source), world_.dt);
  pours_.push_back(pour);
  pourDue();
}

bool Simulation::poursDone() const {
  return std::all_of(pours_.begin(), pours_.end(), [](const Pour& p) { return p.done; });
}

// Each insertion opens what the rate asks for up to the next one, rate × (t − t0 + interval) particles
// or kg, then places the waiting particles in rounds: a new position each round for each particle not
// placed yet. Who waits is carried to the next insertion.
void Simulation::pourDue() {
  constexpr int roundsPerInsertion = 40;
  const std::uint64_t seed = scene_.simulation.seed;
  for (Pour& pour : pours_) {
    if (pour.done || world_.step < pour.nextStep) continue;
    const auto& source = std::get<scene::SourceAction>(scene_.stages[pour.stage].action);
    const double density = scene_.materials[source.material].density;
    auto serialIndex = [&](std::int64_t serial) {
      return (static_cast<std::uint64_t>(pour.stage) << 40) | static_cast<std::uint64_t>(serial);
    };
    auto radiusOf = [&](std::int64_t serial) {
      return drawRadius(source.radius, [&](std::uint64_t draw) {
        return randomUniform(seed, RandomPurpose::Source, serialIndex(serial), draw);
      });
    };
    auto massOf = [&](double r) { return density * 4.0 / 3.0 * std::numbers::pi * r * r * r; };
    const double dueAmount =
        source.rate * (static_cast<double>(world_.step - pour.startStep + pour.intervalSteps) * world_.dt);
    auto withinLimits = [&] {
      return !(source.count > 0 && pour.opened >= source.count) && !(source.mass > 0.0 && pour.openedMass >= source.mass);
    };
    // A whole number of particles due comes out of rate × time a rounding error above it (100/s ×
    // 3000 × 1e-5 s = 3.0000000000000004): that is not one more particle due.
    const double dueCount = dueAmount * (1.0 - 1e-12);
    while (withinLimits() && (source.rateIsMass ? pour.openedMass < dueAmount : static_cast<double>(pour.opened) < dueCount)) {
      pour.pending.push_back(pour.opened);
      pour.openedMass += massOf(radiusOf(pour.opened));
      ++pour.opened;
    }
    if (!pour.pending.empty()) {
      world_.saveSpringsAndDropGhosts();
      Placement placement(world_, context_, source.region, source.radius.max);
      for (int round = 0; round < roundsPerInsertion && !pour.pending.empty(); ++round, ++pour.rounds) {
        std::vector<char> taken(pour.pending.size(), 0);
        placement.place(
            static_cast<std::int64_t>(pour.pending.size()),
            [&](std::int64_t k) {
              const std::int64_t serial = pour.pending[static_cast<std::size_t>(k)];
              Candidate c;
              c.tag = k;
              c.r = radiusOf(serial);
              // Positions take draws far above the radius's, one set per round.
              const std::uint64_t first = 1000 + 3 * static_cast<std::uint64_t>(pour.rounds);
              for (int axis = 0; axis < 3; ++axis) {
                const double low = source.region.min[axis] + c.r, high = source.region.max[axis] - c.r;
                c.x[axis] = low + (high - low) * randomUniform(seed, RandomPurpose::Source, serialIndex(serial), first + axis);
              }
              return c;
            },
            [&](const Candidate& c) {
              taken[static_cast<std::size_t>(c.tag)] = 1;
              ++pour.inserted;
              pour.insertedMass += massOf(c.r);
              return true;
            });
        std::vector<std::int64_t> waiting;
        for (std::size_t k = 0; k < pour.pending.size(); ++k)
          if (!taken[k]) waiting.push_back(pour.pending[k]);
        pour.pending = std::move(waiting);
      }
      for (const auto& c : placement.accepted()) addParticle(c.x, source.velocity, Vec3::Zero(), c.r, source.material);
      world_.needsRebuild = true;
      world_.forcesStale = true;
      if (!pour.pending.empty() && !pour.warnedBehind && context_.isRoot()) {
        std::fprintf(stderr,
                     "silodem: warning: t = %.6g s: source '%s' (stage %zu) is behind its rate: its region is full, the "
                     "particles due wait for room; enlarge the region or lower the rate\n",
                     world_.time(), source.name.c_str(), pour.stage + 1);
        pour.warnedBehind = true;
      }
    }
    pour.done = !withinLimits() && pour.pending.empty();
    pour.nextStep = world_.step + pour.intervalSteps;
  }
}

void Simulation::executeStage(std::size_t index) {
  const scene::Stage& stage = scene_.stages[index];
  std::visit(
      [&](const auto& action) {
        using A = std::decay_t<decltype(action)>;
        if constexpr (std::is_same_v<A, scene::CreateAction>) {
          create(action, index);
        } else if constexpr (std::is_same_v<A, scene::RemoveAction>) {
          world_.removeIf([&](std::uint32_t i) { return action.region.contains(world_.store.position[i]); });
        } else if constexpr (std::is_same_v<A, scene::SwitchWallsAction>) {
          world_.saveSpringsAndDropGhosts();
          for (int w : action.walls) world_.walls[w].setActive(action.activate);
        } else if constexpr (std::is_same_v<A, scene::RunAction>) {
          runFor(action, index);
        } else if constexpr (std::is_same_v<A, scene::SourceAction>) {
          startSource(action, index);
        } else if constexpr (std::is_same_v<A, scene::RenderAction>) {
          renderPicture(action.view, action.file, stage.where, "render stage");
        }
      },
      stage.action);
}

void Simulation::advanceSteps(std::int64_t steps) { stepper_->advance(world_, steps); }

void Simulation::rebuildLists() { stepper_->rebuild(world_); }

void Simulation::refreshForces() {
  if (world_.forcesStale || world_.needsRebuild) stepper_->refreshForces(world_);
}

void Simulation::sampleIfDue(bool atEnd) {
  if (!output_) return;
  const std::int64_t step = world_.step;
  const bool series = lastSeriesStep_ != step && (lastSeriesStep_ < 0 || atEnd || (seriesInterval_ > 0 && step % seriesInterval_ == 0));
  const bool snapshot =
      lastSnapshotStep_ != step && (lastSnapshotStep_ < 0 || atEnd || (snapshotInterval_ > 0 && step % snapshotInterval_ == 0));
  const bool picture = renderInterval_ > 0 && lastRenderStep_ != step && step % renderInterval_ == 0;
  if (!series && !snapshot && !picture) return;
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
    ExactSum removedMass = world_.removedMass;
    context_.sumExact({&removedMass, 1});
    row.removedMass = removedMass.value();
    for (std::size_t k = 0; k < world_.walls.size(); ++k) {
      const Vec3& n = world_.walls[k].normal();
      const double pressing = -row.wallForce[k].dot(n);
      row.wallNormalForce.push_back(pressing);
      row.wallFrictionForce.push_back(row.wallForce[k] + pressing * n);
    }
    if (world_.wallStress.bins > 0) wallStressRow(row);
    output_->appendSeries(row);
    lastSeriesStep_ = step;
  }
  if (snapshot) {
    const auto& s = world_.store;
    io::SnapshotRows rows;
    rows.time = world_.time();
    rows.step = step;
    const std::size_t n = s.owned;
    std::apply(
        [&](const auto&... field) {
          auto add = [&](const auto& f) {
            if (!f.inSnapshots) return;
            const auto& column = s.*f.column;
            const bool present = !f.rotational || s.rotates;
            io::ParticleColumn c = io::ParticleColumn::of(f.name, std::span(column.data(), present ? n : 0));
            c.rows = n;
            if (!present) c.data = nullptr;
            rows.columns.push_back(std::move(c));
          };
          (add(field), ...);
        },
        particles::particleFields);
    rows.rank = context_.rank();
    contact::ContactRecords records;
    io::SnapshotContacts contacts;
    if (scene_.output.contacts) {
      stepper_->recordContacts(world_, records);
      contacts = snapshotContacts(records);
      rows.contactCount = records.count;
      rows.contacts = &contacts;
    }
    const io::SnapshotDomains domains = snapshotDomains();
    rows.domains = &domains;
    std::vector<std::int32_t> wallActive;
    for (const auto& wall : world_.walls) wallActive.push_back(wall.active() ? 1 : 0);
    rows.wallActive = wallActive;
    output_->writeSnapshot(rows);
    lastSnapshotStep_ = step;
  }
  if (picture) {
    char number[16];
    std::snprintf(number, sizeof number, "_%06lld.png", static_cast<long long>(step / renderInterval_));
    renderPicture(scene_.output.renderView, scene_.output.renderFile + number, scene_.output.where, "[output.render]");
    lastRenderStep_ = step;
  }
}

void Simulation::setUpWallStress() {
  const scene::WallStress& config = scene_.output.wallStress;
  if (config.bins == 0) return;
  std::vector<Vec3> normals;
  for (const auto& wall : world_.walls) normals.push_back(wall.normal());
  world_.wallStress.setUp(config.bins, config.zMin, config.zMax, std::move(normals));
  const double height = (config.zMax - config.zMin) / config.bins;
  stressArea_.assign(world_.walls.size() * config.bins, 0.0);
  for (std::size_t w = 0; w < world_.walls.size(); ++w) {
    const geometry::Wall& wall = world_.walls[w];
    const double z = wall.boundsMin().z();
    if (z == wall.boundsMax().z()) {
      // A horizontal wall on a bin edge would lie in both bins (or, at z_max, in the last one): its area
      // goes to the one bin its contacts are binned in, as WallStressSums::add bins them.
      const double u = (z - config.zMin) * world_.wallStress.binsPerMetre;
      if (u >= 0.0 && u < config.bins) stressArea_[w * config.bins + static_cast<int>(u)] = wall.areaBetweenHeights(z, z);
      continue;
    }
    for (int b = 0; b < config.bins; ++b)
      stressArea_[w * config.bins + b] = wall.areaBetweenHeights(config.zMin + b * height, config.zMin + (b + 1) * height);
  }
  stressWindowRows_ = seriesInterval_ > 0 ? std::max<std::int64_t>(1, std::llround(config.window / (seriesInterval_ * world_.dt))) : 1;
}

// The sums since the last row, over all ranks, join the window; the row gets the window's means.
void Simulation::wallStressRow(io::SeriesRow& row) {
  auto& sums = world_.wallStress;
  context_.sumExact(sums.sums);
  StressPart part;
  part.steps = sums.steps;  // the same on every rank
  for (auto& sum : sums.sums) part.sums.push_back(sum.value());
  sums.clear();
  stressWindow_.push_back(std::move(part));
  while (static_cast<std::int64_t>(stressWindow_.size()) > stressWindowRows_) stressWindow_.erase(stressWindow_.begin());

  const int bins = sums.bins;
  const std::size_t walls = world_.walls.size();
  constexpr int C = contact::WallStressSums::components;
  std::vector<double> window(walls * bins * C, 0.0);
  std::int64_t steps = 0;
  for (const auto& p : stressWindow_) {  // oldest first: a fixed order of rounding
    steps += p.steps;
    for (std::size_t k = 0; k < window.size(); ++k) window[k] += p.sums[k];
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto stress = [&](double normal, const Vec3& inPlane, double area, double& pressure, double& shear) {
    if (steps == 0 || !(area > 0.0)) {
      pressure = shear = nan;
      return;
    }
    pressure = normal / (static_cast<double>(steps) * area);
    shear = inPlane.norm() / (static_cast<double>(steps) * area);
  };
  row.wallPressure.resize(walls * bins);
  row.wallShear.resize(walls * bins);
  for (std::size_t w = 0; w < walls; ++w)
    for (int b = 0; b < bins; ++b) {
      const double* v = &window[(w * bins + b) * C];
      stress(v[0], Vec3(v[1], v[2], v[3]), stressArea_[w * bins + b], row.wallPressure[w * bins + b], row.wallShear[w * bins + b]);
    }
  row.siloPressure.resize(bins);
  row.siloShear.resize(bins);
  for (int b = 0; b < bins; ++b) {
    double normal = 0.0, area = 0.0;
    Vec3 inPlane = Vec3::Zero();
    for (int w : scene_.output.wallStress.profileWalls) {
      const double* v = &window[(static_cast<std::size_t>(w) * bins + b) * C];
      normal += v[0];
      inPlane += Vec3(v[1], v[2], v[3]);
      area += stressArea_[static_cast<std::size_t>(w) * bins + b];
    }
    stress(normal, inPlane, area, row.siloPressure[b], row.siloShear[b]);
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

// Settled: every source done, and the kinetic energy per particle below the threshold and not rising
// since the previous check of this stage (particles created at rest and starting to fall have little
// energy, but more at each check).
bool Simulation::settled(double threshold) {
  const std::int64_t particles = globalParticleCount();
  const double perParticle = particles > 0 ? globalKineticEnergy() / static_cast<double>(particles) : 0.0;
  const double previous = previousCheckEnergy_;
  previousCheckEnergy_ = perParticle;
  return poursDone() && particles > 0 && perParticle < threshold && perParticle <= previous;
}

void Simulation::runFor(const scene::RunAction& run, std::size_t stageIndex) {
  const std::int64_t steps = std::max<std::int64_t>(1, std::llround(run.duration / world_.dt));
  if (stageTarget_ < 0) {  // a restart resumes with the saved target and check
    stageTarget_ = world_.step + steps;
    previousCheckEnergy_ = std::numeric_limits<double>::quiet_NaN();  // the first check cannot pass
  }
  const std::int64_t target = stageTarget_;
  const std::int64_t firstStep = world_.step;
  const PhaseTimes before = world_.times;
  const std::int64_t rebuildsBefore = world_.rebuildCount;
  const auto begin = Clock::now();
  double particleSteps = 0.0;
  bool settledEarly = false;
  while (world_.step < target) {
    sampleIfDue(false);
    checkpointIfDue();
    // The settling test runs at whole chunks of simulated time, the same steps on any rank count.
    if (run.settledEnergy > 0.0 && world_.step % chunkSteps == 0 && settled(run.settledEnergy)) {
      settledEarly = true;
      break;
    }
    pourDue();
    // Chunks end at multiples of chunkSteps and at the sampling, pouring and checkpoint steps: the
    // same boundaries in an uninterrupted run and in one restarted from a checkpoint.
    std::int64_t chunk = std::min<std::int64_t>(target - world_.step, chunkSteps - world_.step % chunkSteps);
    for (std::int64_t interval : {seriesInterval_, snapshotInterval_, checkpointInterval_, renderInterval_})
      if (interval > 0) chunk = std::min(chunk, interval - world_.step % interval);
    for (const Pour& pour : pours_)
      if (!pour.done) chunk = std::min(chunk, pour.nextStep - world_.step);
    chunk = std::max<std::int64_t>(chunk, 1);
    particleSteps += static_cast<double>(world_.store.owned) * chunk;
    stepper_->advance(world_, chunk);
    doneSteps_ += chunk;
    progress(false);
  }
  stageTarget_ = -1;
  if (run.settledEnergy > 0.0 && !options_.quiet && context_.isRoot()) {
    if (settledEarly)
      std::printf("stage %zu: settled at t = %.6g s (kinetic energy per particle below %.3g J)\n", stageIndex + 1,
                  world_.time(), run.settledEnergy);
    else
      std::fprintf(stderr, "silodem: warning: stage %zu: not settled after max_time = %.6g s (kinetic energy per particle "
                   "still above %.3g J); the timeline goes on\n", stageIndex + 1, run.duration, run.settledEnergy);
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
          stageIndex, static_cast<long long>(world_.step - firstStep), static_cast<long long>(particles), total, total * perStep,
          particles > 0 ? static_cast<double>(contacts) / particles : 0.0, force * perStep, integrate * perStep,
          neighbour * perStep, std::max(0.0, wall - force - integrate - neighbour - communication) * perStep,
          communication * perStep, static_cast<long long>(world_.rebuildCount - rebuildsBefore), context_.size(),
          world_.imbalance, world_.peakImbalance, static_cast<long long>(world_.rebalanceCount),
          static_cast<long long>(migrations));
  }
}

io::FileHeader Simulation::fileHeader() const {
  io::FileHeader header;
  for (const auto& m : scene_.materials) {
    header.materialNames.push_back(m.name);
    header.materialDensity.push_back(m.density);
  }
  for (const auto& w : scene_.walls) {
    header.wallNames.push_back(w.name);
    header.wallVertices.push_back(w.vertices);
    header.wallMaterial.push_back(w.material);
  }
  for (const auto& c : scene_.contacts) {
    header.contactBetween.push_back({c.materialA, c.materialB});
    header.contactFriction.push_back(c.tangential == scene::TangentialLaw::Cundall ? c.friction : 0.0);
  }
  const scene::WallStress& stress = scene_.output.wallStress;
  if (stress.bins > 0) {
    for (int b = 0; b <= stress.bins; ++b)
      header.stressBinEdges.push_back(stress.zMin + (stress.zMax - stress.zMin) * b / stress.bins);
    header.stressWallArea = stressArea_;
    header.stressProfileWalls.assign(stress.profileWalls.begin(), stress.profileWalls.end());
    header.stressWindow = static_cast<double>(stressWindowRows_ * seriesInterval_) * world_.dt;
  }
  return header;
}

void Simulation::run() {
  started_ = lastProgress_ = Clock::now();
  if (!scene_.output.file.empty())
    output_ = resume_ ? std::make_unique<io::OutputFile>(scene_.output.file, fileHeader(), *resume_)
                      : std::make_unique<io::OutputFile>(scene_.output.file, fileHeader());
  try {
    for (; currentStage_ < scene_.stages.size(); ++currentStage_) executeStage(currentStage_);
    sampleIfDue(true);
    if (!checkpointPath_.empty() && lastCheckpointStep_ != world_.step) writeCheckpoint();
  } catch (...) {
    if (!options_.quiet && context_.isRoot() && progressOnTerminal_) std::printf("\n");
    output_.reset();  // closes the file: what was written stays readable
    throw;
  }
  progress(true);
  output_.reset();
}

}  // namespace silodem::run
