#pragma once
// The particle store: one array per field (structure of arrays), owned particles first, ghosts after.
// Every field is declared once, in particleFields below, with when a copy of the particle on another
// rank receives it and what keeps it; the store, the halo, migration, checkpoints and snapshots loop
// over that table (as mesa_pd's field declarations with their sync modes), so a new field is one line
// there plus its physics.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <tuple>
#include <type_traits>
#include <vector>

#include "silodem/core/sphere.hpp"
#include "silodem/core/vec3.hpp"

namespace silodem::particles {

struct ParticleStore {
  std::vector<ParticleId> id;
  std::vector<Vec3> position;       // m
  std::vector<Vec3> velocity;       // m/s
  std::vector<double> radius;       // m
  std::vector<std::int32_t> material;
  std::vector<Vec3> force;              // N, sum of contact forces (gravity added by the integrator)
  // For the skin criterion of the neighbour list, in single precision: what it decides needs no more, and
  // a million particles keep 12 MB less and the drift reads 12 B less a particle (referenceRounding).
  std::vector<Vec3f> positionAtRebuild;
  // Rotation fields stay empty in scenes whose contact law exerts no torque.
  std::vector<Vec3> angularVelocity;  // rad/s
  std::vector<Vec3> torque;           // N m
  // By material, 1/ρ (m³/kg): each sphere's mass and moment of inertia follow from it and the radius
  // (sphereInverses). Every material the store may meet is set before its particles arrive.
  std::vector<double> inverseDensity;

  bool rotates = false;
  std::size_t owned = 0;  // slots [0, owned) are this rank's particles, [owned, size()) ghost copies

  std::size_t size() const { return id.size(); }
  SphereInverses inverses(std::size_t i) const { return sphereInverses(inverseDensity[material[i]], radius[i]); }
  double inverseMass(std::size_t i) const { return inverses(i).mass; }
  double inverseInertia(std::size_t i) const { return inverses(i).inertia; }
  double mass(std::size_t i) const { return 1.0 / inverseMass(i); }
  void setDensity(std::int32_t mat, double density) {
    if (inverseDensity.size() <= static_cast<std::size_t>(mat)) inverseDensity.resize(mat + 1, 0.0);
    inverseDensity[mat] = 1.0 / density;
  }

  // Room for `count` particles in every column, exactly (a create stage that knows how many it adds).
  void reserve(std::size_t count) {
    forEachField([&](const auto&, auto& column) { column.reserve(count); });
  }
  // Room for `extra` more; growing, the columns take an eighth to spare, not std::vector's doubling: a
  // poured million would otherwise hold up to 160 MB of nothing.
  void makeRoom(std::size_t extra) {
    const std::size_t needed = size() + extra;
    if (needed > id.capacity()) reserve(needed + needed / 8);
  }

  // A new owned particle (only while there are no ghosts); the fields not given start at zero; sets
  // its material's density.
  void add(ParticleId newId, const Vec3& x, const Vec3& v, const Vec3& omega, double r, double density,
           std::int32_t mat);
  // `count` owned particles with every field zero (only while there are no ghosts): a checkpoint's
  // particles, filled in field by field.
  void appendOwned(std::size_t count) {
    resize(size() + count);
    owned += count;
  }
  // Applies a permutation of the owned particles (ghosts must have been dropped): new slot k takes the
  // particle that was in slot order[k]; slots not listed are dropped. Used for removal, migration and
  // the spatial sort at rebuild. Without `withRecomputed` the fields that do not travel (Travel::Never:
  // the force, the torque, the reference position), which a rebuild and the force pass after it set
  // afresh, are left in their slots, holding no particle's values until then (60 of 152 bytes a
  // particle not moved).
  void permute(const std::vector<std::uint32_t>& order, bool withRecomputed = true);
  void dropGhosts() { resize(owned); }

  // A particle's fields that travel with it (Travel::WithParticle and EveryStep), as bytes: what a ghost
  // copy is created from and what a migrating particle takes along.
  void pack(std::size_t i, std::vector<std::byte>& out) const;
  // Appends a particle from pack()'s bytes (the other fields zero); an owned one only while there are
  // no ghosts. Returns the bytes read.
  std::size_t unpackAppend(const std::byte* in, bool asOwned);
  // The fields refreshed on ghosts every step (Travel::EveryStep).
  std::size_t packedSize() const;
  std::size_t stepPackedSize() const;
  void packStep(std::size_t i, std::byte* out) const;
  void unpackStep(std::size_t i, const std::byte* in);

  // Calls visit(field, column) for each field this store has (rotation fields only when it rotates).
  template <class Visit>
  void forEachField(Visit&& visit);
  template <class Visit>
  void forEachField(Visit&& visit) const;

 private:
  void resize(std::size_t n);
};

// The slots i in [0, count) for which stays(i) holds, in order, as permute() takes them (stays is called
// once for each slot, in order); nothing when every slot stays, so that the list, 4 B a particle, is
// only taken once one goes.
template <class Stays>
std::optional<std::vector<std::uint32_t>> slotsStaying(std::size_t count, Stays&& stays) {
  std::optional<std::vector<std::uint32_t>> kept;
  for (std::uint32_t i = 0; i < count; ++i) {
    const bool staying = stays(i);
    if (staying && kept) kept->push_back(i);
    if (!staying && !kept) {
      kept.emplace();
      kept->reserve(count);
      for (std::uint32_t k = 0; k < i; ++k) kept->push_back(k);
    }
  }
  return kept;
}

// When a copy of a particle on another rank gets a field.
enum class Travel {
  Never,         // recomputed where the particle is: arrives zero
  WithParticle,  // copied when a ghost is created and when the particle migrates
  EveryStep,     // also refreshed on the ghosts every step (what the contact laws read)
};

template <class T>
struct Field {
  const char* name;  // its dataset in checkpoints and snapshots
  std::vector<T> ParticleStore::*column;
  Travel travel = Travel::Never;
  bool rotational = false;   // only in stores that rotate
  bool inSnapshots = false;  // written as zeros where the store does not have it
};

// clang-format off
inline const auto particleFields = std::make_tuple(
  Field<ParticleId>  {.name = "id",                  .column = &ParticleStore::id,                .travel = Travel::WithParticle,                       .inSnapshots = true},
  Field<Vec3>        {.name = "position",            .column = &ParticleStore::position,          .travel = Travel::EveryStep,                          .inSnapshots = true},
  Field<Vec3>        {.name = "velocity",            .column = &ParticleStore::velocity,          .travel = Travel::EveryStep,                          .inSnapshots = true},
  Field<double>      {.name = "radius",              .column = &ParticleStore::radius,            .travel = Travel::WithParticle,                       .inSnapshots = true},
  Field<std::int32_t>{.name = "material",            .column = &ParticleStore::material,          .travel = Travel::WithParticle,                       .inSnapshots = true},
  Field<Vec3>        {.name = "force",               .column = &ParticleStore::force},
  Field<Vec3f>       {.name = "position_at_rebuild", .column = &ParticleStore::positionAtRebuild},
  Field<Vec3>        {.name = "angular_velocity",    .column = &ParticleStore::angularVelocity,   .travel = Travel::EveryStep,    .rotational = true,   .inSnapshots = true},
  Field<Vec3>        {.name = "torque",              .column = &ParticleStore::torque,                                            .rotational = true});
// clang-format on

// How far a reference position kept in single precision may lie from the position it stands for, when no
// coordinate exceeds `extent` in size (half a float's unit in the last place per axis, at most).
inline double referenceRounding(double extent) { return std::sqrt(3.0) * std::ldexp(extent, -24); }

// Bytes per particle of the store's columns (the rotational ones only in a store that rotates).
template <class T>
constexpr std::size_t bytesOf(const Field<T>&) {
  return sizeof(T);
}
inline std::size_t bytesPerParticle(bool rotates) {
  return std::apply(
      [&](const auto&... field) { return ((!field.rotational || rotates ? bytesOf(field) : 0) + ... + std::size_t{0}); },
      particleFields);
}

namespace detail {
// A field's value as bytes (Eigen vectors by their coefficients) and a zero of its type.
template <class T>
constexpr bool isVector = std::is_same_v<T, Vec3> || std::is_same_v<T, Vec3f>;
template <class T>
void toBytes(const T& value, std::byte* out) {
  if constexpr (isVector<T>)
    std::memcpy(out, value.data(), sizeof(typename T::Scalar) * 3);
  else
    std::memcpy(out, &value, sizeof value);
}
template <class T>
void fromBytes(const std::byte* in, T& value) {
  if constexpr (isVector<T>)
    std::memcpy(value.data(), in, sizeof(typename T::Scalar) * 3);
  else
    std::memcpy(&value, in, sizeof value);
}
template <class T>
T zero() {
  if constexpr (isVector<T>)
    return T::Zero();
  else
    return T{};
}
template <class Column>
using ValueOf = typename std::remove_cvref_t<Column>::value_type;
static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(Vec3f) == 3 * sizeof(float),
              "vectors travel as their three coefficients");
}  // namespace detail

template <class Visit>
void ParticleStore::forEachField(Visit&& visit) {
  std::apply(
      [&](const auto&... field) { ((!field.rotational || rotates ? visit(field, this->*field.column) : void()), ...); },
      particleFields);
}

template <class Visit>
void ParticleStore::forEachField(Visit&& visit) const {
  std::apply(
      [&](const auto&... field) { ((!field.rotational || rotates ? visit(field, this->*field.column) : void()), ...); },
      particleFields);
}

inline void ParticleStore::resize(std::size_t n) {
  forEachField([&](const auto&, auto& column) { column.resize(n, detail::zero<detail::ValueOf<decltype(column)>>()); });
}

inline void ParticleStore::add(ParticleId newId, const Vec3& x, const Vec3& v, const Vec3& omega, double r,
                               double density, std::int32_t mat) {
  const std::size_t k = size();
  makeRoom(1);
  resize(k + 1);
  ++owned;
  id[k] = newId;
  position[k] = x;
  velocity[k] = v;
  radius[k] = r;
  material[k] = mat;
  positionAtRebuild[k] = x.cast<float>();
  if (rotates) angularVelocity[k] = omega;
  setDensity(mat, density);
}

// In place where it can be (a rebuild's spatial sort is a permutation, a removal keeps slots in order),
// so that a rebuild holds no second copy of a column: at a million particles that copy, freed and taken
// again column by column, is what the peak memory of a rebuilding run would add.
inline void ParticleStore::permute(const std::vector<std::uint32_t>& order, bool withRecomputed) {
  const std::size_t n = order.size();
  auto moved = [&](const auto& field) { return withRecomputed || field.travel != Travel::Never; };
  bool increasing = true;
  for (std::size_t k = 1; k < n && increasing; ++k) increasing = order[k - 1] < order[k];
  if (increasing) {  // order[k] >= k: a forward pass reads each slot before it is written
    forEachField([&](const auto& field, auto& column) {
      if (moved(field))
        for (std::size_t k = 0; k < n; ++k) column[k] = column[order[k]];
    });
    resize(n);
  } else if (n == size()) {  // a permutation: follow its cycles, each column with one value aside
    std::vector<std::uint32_t> leaders;  // the first slot of each cycle longer than one
    std::vector<bool> seen(n, false);
    for (std::uint32_t s = 0; s < n; ++s) {
      if (seen[s] || order[s] == s) continue;
      leaders.push_back(s);
      for (std::uint32_t j = s; !seen[j]; j = order[j]) seen[j] = true;
    }
    forEachField([&](const auto& field, auto& column) {
      if (!moved(field)) return;
      for (const std::uint32_t s : leaders) {
        const auto first = column[s];
        std::uint32_t j = s;
        for (; order[j] != s; j = order[j]) column[j] = column[order[j]];
        column[j] = first;
      }
    });
  } else {
    forEachField([&](const auto& field, auto& column) {
      if (!moved(field)) return column.resize(n);
      std::remove_reference_t<decltype(column)> next(n);
      for (std::size_t k = 0; k < n; ++k) next[k] = column[order[k]];
      column.swap(next);
    });
  }
  owned = n;
}

inline std::size_t ParticleStore::packedSize() const {
  std::size_t bytes = 0;
  forEachField([&](const auto& field, const auto& column) {
    if (field.travel != Travel::Never) bytes += sizeof(detail::ValueOf<decltype(column)>);
  });
  return bytes;
}

inline void ParticleStore::pack(std::size_t i, std::vector<std::byte>& out) const {
  forEachField([&](const auto& field, const auto& column) {
    if (field.travel == Travel::Never) return;
    const std::size_t at = out.size();
    out.resize(at + sizeof(column[i]));
    detail::toBytes(column[i], out.data() + at);
  });
}

inline std::size_t ParticleStore::unpackAppend(const std::byte* in, bool asOwned) {
  const std::size_t k = size();
  makeRoom(1);
  resize(k + 1);
  if (asOwned) ++owned;
  std::size_t read = 0;
  forEachField([&](const auto& field, auto& column) {
    if (field.travel == Travel::Never) return;
    detail::fromBytes(in + read, column[k]);
    read += sizeof(column[k]);
  });
  return read;
}

inline std::size_t ParticleStore::stepPackedSize() const {
  std::size_t bytes = 0;
  forEachField([&](const auto& field, const auto& column) {
    if (field.travel == Travel::EveryStep) bytes += sizeof(detail::ValueOf<decltype(column)>);
  });
  return bytes;
}

inline void ParticleStore::packStep(std::size_t i, std::byte* out) const {
  forEachField([&](const auto& field, const auto& column) {
    if (field.travel != Travel::EveryStep) return;
    detail::toBytes(column[i], out);
    out += sizeof(column[i]);
  });
}

inline void ParticleStore::unpackStep(std::size_t i, const std::byte* in) {
  forEachField([&](const auto& field, auto& column) {
    if (field.travel != Travel::EveryStep) return;
    detail::fromBytes(in, column[i]);
    in += sizeof(column[i]);
  });
}

}  // namespace silodem::particles
