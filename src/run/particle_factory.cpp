#include "particle_factory.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>

#include "silodem/core/error.hpp"
#include "silodem/core/format.hpp"
#include "silodem/core/random.hpp"
#include "silodem/scene/lattice.hpp"
#include "placement.hpp"

namespace silodem::run {

namespace {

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
            if (lattice->velocitySpread > 0.0)
              v[c] += lattice->velocitySpread * uniform(RandomPurpose::LatticeVelocity, c);
          }
          visit({x, v, Vec3::Zero(), lattice->radius, lattice->material});
        }
  }
}

// The particles of a list or lattice must not overlap those that exist when it is created (the parser
// checked them among themselves; random fills and sources place theirs around what exists). Each rank
// looks among its own particles, binned by Placement; the first new particle in creation order that
// overlaps one, and the smallest id it overlaps, are reported alike on every rank, whatever their
// number. Touching, to within rounding (spheresOverlap), is not overlapping.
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

// Every rank walks the same creation sequence and keeps the particles in its blocks: ids do not depend
// on the rank count.
void ParticleFactory::add(const Vec3& x, const Vec3& v, const Vec3& omega, double radius, int material) {
  const ParticleId id = nextId_++;
  if (world_.owns(x)) world_.store.add(id, x, v, omega, radius, scene_.materials[material].density, material);
}

void ParticleFactory::create(const scene::CreateAction& action, std::size_t stageIndex) {
  const std::uint64_t seed = scene_.simulation.seed;
  if (const auto* random = std::get_if<scene::RandomFill>(&action.what)) {
    world_.saveSpringsAndDropGhosts();
    createRandom(*random, stageIndex);
  } else {
    requireRoom(world_, context_, action, scene_.stages[stageIndex].where, seed, nextId_);
    world_.saveSpringsAndDropGhosts();
    if (context_.size() > 1) {
      std::vector<std::int64_t> incoming(world_.domains->blockCount(), 0);
      forEachCreated(action, seed, nextId_, [&](const NewParticle& p) {
        ++incoming[world_.domains->blockOf(p.x)];
      });
      world_.balanceBeforeCreating(incoming);
    }
    std::size_t ownedHere = 0;  // counted first, so that the store takes exactly the room they need
    forEachCreated(action, seed, nextId_, [&](const NewParticle& p) { ownedHere += world_.owns(p.x); });
    world_.store.reserve(world_.store.size() + ownedHere);
    forEachCreated(action, seed, nextId_, [&](const NewParticle& p) { add(p.x, p.v, p.omega, p.radius, p.material); });
  }
  world_.needsRebuild = true;
  world_.forcesStale = true;
}

// Candidates come from the counter-based generator; Placement accepts the same ones on any rank count,
// so the particles and their ids do not depend on it.
void ParticleFactory::createRandom(const scene::RandomFill& fill, std::size_t stageIndex) {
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
        for (int axis = 0; axis < 3; ++axis)
          c.x[axis] = fill.box.min[axis] + (fill.box.max[axis] - fill.box.min[axis]) * u(axis);
        return c;
      },
      [&](const Candidate&) { return static_cast<std::int64_t>(placement.accepted().size()) < fill.count; });
  const auto& accepted = placement.accepted();
  if (static_cast<std::int64_t>(accepted.size()) < fill.count)
    throw InputError(scene_.stages[stageIndex].where,
                     "random fill placed only " + std::to_string(accepted.size()) + " of " +
                         std::to_string(fill.count) + " particles without overlap after " +
                         std::to_string(maxAttempts) + " attempts; enlarge the region or lower count or radius");
  std::size_t ownedHere = 0;
  for (const auto& c : accepted) ownedHere += world_.owns(c.x);
  world_.store.reserve(world_.store.size() + ownedHere);
  for (const auto& c : accepted) add(c.x, fill.velocity, Vec3::Zero(), c.r, fill.material);
}

void ParticleFactory::save(io::CheckpointWriter& out) const {
  out.attribute("next_id", static_cast<std::int64_t>(nextId_));
}

void ParticleFactory::restore(const io::CheckpointReader& in) {
  nextId_ = static_cast<ParticleId>(in.integerAttribute("next_id"));
}

}  // namespace silodem::run
