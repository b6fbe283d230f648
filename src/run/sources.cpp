#include "sources.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>

#include "silodem/core/error.hpp"
#include "silodem/core/random.hpp"
#include "silodem/core/sphere.hpp"
#include "placement.hpp"
#include "saved_state.hpp"
#include "steps.hpp"

namespace silodem::run {

double Sources::intervalOf(const scene::SourceAction& source) const {
  if (source.interval > 0.0) return source.interval;
  // Long enough for a new particle to move one largest diameter, so the next ones find room.
  const double distance = 2.0 * source.radius.max;
  const double g = world_.gravity.norm();
  const double v0 = g > 0.0 ? std::max(0.0, source.velocity.dot(world_.gravity) / g) : source.velocity.norm();
  if (g > 0.0) return (-v0 + std::sqrt(v0 * v0 + 2.0 * g * distance)) / g;
  if (v0 > 0.0) return distance / v0;
  return 100.0 * world_.dt;
}

void Sources::start(const scene::SourceAction& source, std::size_t stageIndex) {
  Pour pour;
  pour.stage = static_cast<std::int64_t>(stageIndex);
  pour.startStep = pour.nextStep = world_.step;
  pour.intervalSteps = stepsFor(intervalOf(source), world_.dt);
  pours_.push_back(pour);
  pourDue();
}

bool Sources::done() const {
  return std::all_of(pours_.begin(), pours_.end(), [](const Pour& p) { return p.done; });
}

// Each insertion opens what the rate asks for up to the next one, rate × (t − t0 + interval) particles
// or kg, then places the waiting particles in rounds: a new position each round for each particle not
// placed yet. Who waits is carried to the next insertion.
void Sources::pourDue() {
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
    const double dueAmount =
        source.rate * (static_cast<double>(world_.step - pour.startStep + pour.intervalSteps) * world_.dt);
    auto withinLimits = [&] {
      return !(source.count > 0 && pour.opened >= source.count) &&
             !(source.mass > 0.0 && pour.openedMass >= source.mass);
    };
    // A whole number of particles due comes out of rate × time a rounding error above it (100/s ×
    // 3000 × 1e-5 s = 3.0000000000000004): that is not one more particle due.
    const double dueCount = dueAmount * (1.0 - 1e-12);
    while (withinLimits() &&
           (source.rateIsMass ? pour.openedMass < dueAmount : static_cast<double>(pour.opened) < dueCount)) {
      pour.pending.push_back(pour.opened);
      pour.openedMass += sphereMass(density, radiusOf(pour.opened));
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
                c.x[axis] =
                    low + (high - low) * randomUniform(seed, RandomPurpose::Source, serialIndex(serial), first + axis);
              }
              return c;
            },
            [&](const Candidate& c) {
              taken[static_cast<std::size_t>(c.tag)] = 1;
              ++pour.inserted;
              pour.insertedMass += sphereMass(density, c.r);
              return true;
            });
        std::vector<std::int64_t> waiting;
        for (std::size_t k = 0; k < pour.pending.size(); ++k)
          if (!taken[k]) waiting.push_back(pour.pending[k]);
        pour.pending = std::move(waiting);
      }
      for (const auto& c : placement.accepted()) factory_.add(c.x, source.velocity, Vec3::Zero(), c.r, source.material);
      world_.needsRebuild = true;
      world_.forcesStale = true;
      if (!pour.pending.empty() && !pour.warnedBehind && context_.isRoot()) {
        std::fprintf(
            stderr,
            "silodem: warning: t = %.6g s: source '%s' (stage %zu) is behind its rate: its region is full, the "
            "particles due wait for room; enlarge the region or lower the rate\n",
            world_.time(), source.name.c_str(), static_cast<std::size_t>(pour.stage) + 1);
        pour.warnedBehind = true;
      }
    }
    pour.done = !withinLimits() && pour.pending.empty();
    pour.nextStep = world_.step + pour.intervalSteps;
  }
}

std::int64_t Sources::nextPour(std::int64_t limit) const {
  for (const Pour& pour : pours_)
    if (!pour.done) limit = std::min(limit, pour.nextStep);
  return limit;
}

// A source's progress as named columns, one row per source: the integers, then its masses and the
// serials it waits to place.
template <class Visit>
void Sources::forEachIntegerColumn(Visit&& column) {
  column("source_stage", &Pour::stage);
  column("source_start_step", &Pour::startStep);
  column("source_next_step", &Pour::nextStep);
  column("source_interval_steps", &Pour::intervalSteps);
  column("source_inserted", &Pour::inserted);
  column("source_opened", &Pour::opened);
  column("source_rounds", &Pour::rounds);
  column("source_done", &Pour::done);
  column("source_warned_behind", &Pour::warnedBehind);
}

void Sources::save(io::CheckpointWriter& out) const {
  auto column = [&](const char* name, auto member) {
    std::vector<std::int64_t> values;
    for (const Pour& p : pours_) values.push_back(static_cast<std::int64_t>(p.*member));
    out.global(name, values);
  };
  forEachIntegerColumn(column);
  std::vector<double> insertedMass, openedMass;
  std::vector<std::int64_t> pendingCount, pending;
  for (const Pour& p : pours_) {
    insertedMass.push_back(p.insertedMass);
    openedMass.push_back(p.openedMass);
    pendingCount.push_back(static_cast<std::int64_t>(p.pending.size()));
    pending.insert(pending.end(), p.pending.begin(), p.pending.end());
  }
  out.global("source_inserted_mass", insertedMass);
  out.global("source_opened_mass", openedMass);
  out.global("source_pending_count", pendingCount);
  out.global("source_pending", pending);
}

void Sources::restore(const io::CheckpointReader& in) {
  const auto stage = in.integers("source_stage");
  pours_.assign(stage.size(), Pour{});
  auto column = [&](const char* name, auto member) {
    const auto values = in.integers(name);
    if (values.size() != pours_.size())
      throw CheckpointMismatch(std::string(name) + " has " + std::to_string(values.size()) + " rows for " +
                               std::to_string(pours_.size()) + " sources");
    for (std::size_t k = 0; k < pours_.size(); ++k)
      pours_[k].*member = static_cast<std::remove_reference_t<decltype(pours_[k].*member)>>(values[k]);
  };
  forEachIntegerColumn(column);
  const auto insertedMass = in.doubles("source_inserted_mass");
  const auto openedMass = in.doubles("source_opened_mass");
  const auto pendingCount = in.integers("source_pending_count");
  const auto pending = in.integers("source_pending");
  std::size_t next = 0;
  for (std::size_t k = 0; k < pours_.size(); ++k) {
    Pour& p = pours_[k];
    p.insertedMass = insertedMass.at(k);
    p.openedMass = openedMass.at(k);
    const auto count = static_cast<std::size_t>(pendingCount.at(k));
    p.pending.assign(pending.begin() + static_cast<std::ptrdiff_t>(next),
                     pending.begin() + static_cast<std::ptrdiff_t>(next + count));
    next += count;
    if (p.stage < 0 || static_cast<std::size_t>(p.stage) >= scene_.stages.size() ||
        !std::holds_alternative<scene::SourceAction>(scene_.stages[p.stage].action))
      throw CheckpointMismatch("its source at stage " + std::to_string(p.stage + 1) + " is not a source here");
  }
}

}  // namespace silodem::run
