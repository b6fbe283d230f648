// A World in a checkpoint: the step, the walls' switches, what was removed, every particle field of the
// field table (mass and inertia are formed from radius and material), and the springs. Restored on any rank
// count: each rank keeps the particles in its domain at their last rebuild.
#include <array>
#include <type_traits>

#include "saved_state.hpp"
#include "silodem/run/world.hpp"

namespace silodem::run {

namespace {

constexpr std::size_t particleChunk = 65536;

// A field's column of the first n particles as checkpoint rows, and rows [first, first + count) read back.
void writeColumn(io::CheckpointWriter& out, const char* name, const std::vector<Vec3>& column, std::size_t n) {
  out.rows(name, n ? std::span<const double>(column.data()->data(), 3 * n) : std::span<const double>(), 3);
}
void writeColumn(io::CheckpointWriter& out, const char* name, const std::vector<Vec3f>& column, std::size_t n) {
  std::vector<double> flat;  // as doubles, exactly
  flat.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) flat.insert(flat.end(), column[i].data(), column[i].data() + 3);
  out.rows(name, flat, 3);
}
template <class T>
void writeColumn(io::CheckpointWriter& out, const char* name, const std::vector<T>& column, std::size_t n) {
  out.rows(name, std::span<const T>(column.data(), n), 1);
}
template <class T>
std::vector<T> readColumn(const io::CheckpointReader& in, const char* name, std::uint64_t first, std::uint64_t count) {
  if constexpr (std::is_same_v<T, Vec3> || std::is_same_v<T, Vec3f>) {
    const auto flat = in.doubles(name, first, count);
    std::vector<T> values(flat.size() / 3);
    for (std::size_t i = 0; i < values.size(); ++i)
      values[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]).cast<typename T::Scalar>();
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

}  // namespace

void World::save(io::CheckpointWriter& out) const {
  out.attribute("step", step);
  std::vector<std::int64_t> active;
  for (const auto& wall : walls) active.push_back(wall.active() ? 1 : 0);
  out.global("walls_active", active);
  motions.save(out);
  sensors.save(out, *context);
  std::int64_t removed = context->sum(removedCount);
  out.global("removed_count", std::span<const std::int64_t>(&removed, 1));
  ExactSum mass = removedMass;
  context->sumExact({&mass, 1});
  out.global("removed_mass_limbs", std::span<const std::int64_t>(mass.raw()));
  std::array<std::int64_t, 6> left = leftThroughFace;
  context->sumInPlace(left);
  out.global("left_through_face", left);

  store.forEachField([&](const auto& field, const auto& column) {
    writeColumn(out, field.name, column, store.owned);
  });

  // Springs: each once, from the rank that owns its lower-id particle.
  std::vector<std::uint64_t> pairIds, wallIds;
  std::vector<double> pairSprings, wallSprings, pairRolling, wallRolling;
  if (hasHistory) {
    const auto springs = contact::saveSprings(store, pairs, wallContacts, true);
    for (const auto& p : springs.pairs) {
      pairIds.insert(pairIds.end(), {p.a, p.b});
      pairSprings.insert(pairSprings.end(), p.spring.data(), p.spring.data() + 3);
    }
    for (const Vec3& r : springs.pairRolling) pairRolling.insert(pairRolling.end(), r.data(), r.data() + 3);
    for (const auto& w : springs.walls) {
      wallIds.insert(wallIds.end(), {w.particle, w.wall});
      wallSprings.insert(wallSprings.end(), w.spring.data(), w.spring.data() + 3);
    }
    for (const Vec3& r : springs.wallRolling) wallRolling.insert(wallRolling.end(), r.data(), r.data() + 3);
  }
  out.rows("pair_spring_ids", pairIds, 2);
  out.rows("pair_springs", pairSprings, 3);
  out.rows("wall_spring_ids", wallIds, 2);
  out.rows("wall_springs", wallSprings, 3);
  if (hasRollingHistory) {
    out.rows("pair_rolling_springs", pairRolling, 3);
    out.rows("wall_rolling_springs", wallRolling, 3);
  }
}

void World::restore(const io::CheckpointReader& in, const std::vector<double>& materialDensity) {
  saveSpringsAndDropGhosts();
  particles::ParticleStore empty;
  empty.rotates = store.rotates;
  empty.inverseDensity = store.inverseDensity;
  store = std::move(empty);
  step = in.integerAttribute("step");
  const auto active = in.integers("walls_active");
  if (active.size() != walls.size()) throw CheckpointMismatch("it has " + std::to_string(active.size()) + " walls");
  for (std::size_t w = 0; w < active.size(); ++w) walls[w].setActive(active[w] != 0);
  motions.restore(in);
  if (motions.any()) motions.place(time(), dt, walls);
  sensors.restore(in, context->isRoot());
  // The totals go to root alone: summed over ranks, they come out the same.
  removedCount = 0;
  removedMass = ExactSum{};
  leftThroughFace = {};
  if (context->isRoot()) {
    const auto left = in.integers("left_through_face");
    if (left.size() != leftThroughFace.size()) throw CheckpointMismatch("its removal counts by face differ");
    std::copy(left.begin(), left.end(), leftThroughFace.begin());
    removedCount = in.integers("removed_count").at(0);
    const auto limbs = in.integers("removed_mass_limbs");
    if (limbs.size() != ExactSum::limbs) throw CheckpointMismatch("its removed mass has another width");
    std::copy(limbs.begin(), limbs.end(), removedMass.raw().begin());
  }

  // Every rank reads all rows in chunks and keeps those in its domain at their last rebuild.
  const std::uint64_t total = in.rowCount("id");
  for (std::uint64_t first = 0; first < total; first += particleChunk) {
    const auto id = in.unsignedIntegers("id", first, particleChunk);
    const auto reference = readColumn<Vec3f>(in, "position_at_rebuild", first, particleChunk);
    const auto material = in.smallIntegers("material", first, particleChunk);
    std::vector<std::size_t> mine;
    for (std::size_t i = 0; i < id.size(); ++i) {
      if (!owns(reference[i].cast<double>())) continue;
      if (material[i] < 0 || static_cast<std::size_t>(material[i]) >= materialDensity.size())
        throw CheckpointMismatch("particle " + std::to_string(id[i]) + " has material " + std::to_string(material[i]));
      mine.push_back(i);
    }
    const std::size_t start = store.size();
    store.appendOwned(mine.size());
    store.forEachField([&](const auto& field, auto& column) {
      const auto values =
          readColumn<particles::detail::ValueOf<decltype(column)>>(in, field.name, first, particleChunk);
      for (std::size_t k = 0; k < mine.size(); ++k) column[start + k] = values[mine[k]];
    });
  }

  contact::SavedSprings springs;
  if (hasHistory) {
    auto vec = [](const std::vector<double>& v, std::size_t k) { return Vec3(v[3 * k], v[3 * k + 1], v[3 * k + 2]); };
    const auto pairIds = in.unsignedIntegers("pair_spring_ids");
    const auto pairSprings = in.doubles("pair_springs");
    const auto pairRolling = hasRollingHistory ? in.doubles("pair_rolling_springs") : std::vector<double>();
    for (std::size_t k = 0; 2 * k < pairIds.size(); ++k) {
      springs.pairs.push_back({pairIds[2 * k], pairIds[2 * k + 1], vec(pairSprings, k)});
      if (hasRollingHistory) springs.pairRolling.push_back(vec(pairRolling, k));
    }
    const auto wallIds = in.unsignedIntegers("wall_spring_ids");
    const auto wallSprings = in.doubles("wall_springs");
    const auto wallRolling = hasRollingHistory ? in.doubles("wall_rolling_springs") : std::vector<double>();
    for (std::size_t k = 0; 2 * k < wallIds.size(); ++k) {
      springs.walls.push_back({wallIds[2 * k], static_cast<std::uint32_t>(wallIds[2 * k + 1]), vec(wallSprings, k)});
      if (hasRollingHistory) springs.wallRolling.push_back(vec(wallRolling, k));
    }
    contact::sortSprings(springs);
  }
  keepSprings(std::move(springs));
  needsRebuild = true;
}

}  // namespace silodem::run
