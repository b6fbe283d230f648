#pragma once
// The particle store: one array per field (structure of arrays), owned particles first, ghosts after.
#include <cstdint>
#include <vector>

#include "silodem/core/vec3.hpp"

namespace silodem::particles {

// One particle's whole state, as it travels between ranks (ghost copies and migration).
struct ParticleRecord {
  ParticleId id;
  double position[3], velocity[3], angularVelocity[3];
  double radius, inverseMass, inverseInertia;
  std::int32_t material;
};

struct ParticleStore {
  std::vector<ParticleId> id;
  std::vector<Vec3> position;          // m
  std::vector<Vec3> velocity;          // m/s
  std::vector<double> radius;          // m
  std::vector<double> inverseMass;     // 1/kg
  std::vector<std::int32_t> material;
  std::vector<Vec3> force;             // N, sum of contact forces (gravity added by the integrator)
  // Rotation fields stay empty in scenes whose contact law exerts no torque.
  std::vector<Vec3> angularVelocity;   // rad/s
  std::vector<double> inverseInertia;  // 1/(kg m²), sphere: I = 2/5 m R²
  std::vector<Vec3> torque;            // N m
  std::vector<Vec3> positionAtRebuild; // for the skin criterion of the neighbour list

  bool rotates = false;
  std::size_t owned = 0;  // slots [0, owned) are this rank's particles, [owned, size()) ghost copies

  std::size_t size() const { return id.size(); }

  ParticleRecord record(std::size_t i) const {
    ParticleRecord r{};
    r.id = id[i];
    for (int k = 0; k < 3; ++k) {
      r.position[k] = position[i][k];
      r.velocity[k] = velocity[i][k];
      r.angularVelocity[k] = rotates ? angularVelocity[i][k] : 0.0;
    }
    r.radius = radius[i];
    r.inverseMass = inverseMass[i];
    r.inverseInertia = rotates ? inverseInertia[i] : 0.0;
    r.material = material[i];
    return r;
  }

  // Appends a particle from a record; an owned one only while there are no ghosts.
  void append(const ParticleRecord& r, bool asOwned) {
    id.push_back(r.id);
    position.emplace_back(r.position[0], r.position[1], r.position[2]);
    velocity.emplace_back(r.velocity[0], r.velocity[1], r.velocity[2]);
    radius.push_back(r.radius);
    inverseMass.push_back(r.inverseMass);
    material.push_back(r.material);
    force.push_back(Vec3::Zero());
    positionAtRebuild.push_back(position.back());
    if (rotates) {
      angularVelocity.emplace_back(r.angularVelocity[0], r.angularVelocity[1], r.angularVelocity[2]);
      inverseInertia.push_back(r.inverseInertia);
      torque.push_back(Vec3::Zero());
    }
    if (asOwned) ++owned;
  }

  void dropGhosts() { truncate(owned); }

  void add(ParticleId newId, const Vec3& x, const Vec3& v, const Vec3& omega, double r, double density,
           std::int32_t mat) {
    const double mass = density * (4.0 / 3.0) * 3.14159265358979323846 * r * r * r;
    id.push_back(newId);
    ++owned;
    position.push_back(x);
    velocity.push_back(v);
    radius.push_back(r);
    inverseMass.push_back(1.0 / mass);
    material.push_back(mat);
    force.push_back(Vec3::Zero());
    positionAtRebuild.push_back(x);
    if (rotates) {
      angularVelocity.push_back(omega);
      inverseInertia.push_back(1.0 / (0.4 * mass * r * r));
      torque.push_back(Vec3::Zero());
    }
  }

  // Applies a permutation of the owned particles (ghosts must have been dropped): new slot k takes the
  // particle that was in slot order[k]; slots not listed are dropped. Used for removal, migration and
  // the spatial sort at rebuild.
  void permute(const std::vector<std::uint32_t>& order) {
    owned = order.size();
    gather(id, order);
    gather(position, order);
    gather(velocity, order);
    gather(radius, order);
    gather(inverseMass, order);
    gather(material, order);
    gather(force, order);
    gather(positionAtRebuild, order);
    if (rotates) {
      gather(angularVelocity, order);
      gather(inverseInertia, order);
      gather(torque, order);
    }
  }

  double mass(std::size_t i) const { return 1.0 / inverseMass[i]; }

 private:
  void truncate(std::size_t n) {
    id.resize(n);
    position.resize(n);
    velocity.resize(n);
    radius.resize(n);
    inverseMass.resize(n);
    material.resize(n);
    force.resize(n);
    positionAtRebuild.resize(n);
    if (rotates) {
      angularVelocity.resize(n);
      inverseInertia.resize(n);
      torque.resize(n);
    }
  }

  template <class T>
  static void gather(std::vector<T>& field, const std::vector<std::uint32_t>& order) {
    std::vector<T> next(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) next[k] = field[order[k]];
    field.swap(next);
  }
};

}  // namespace silodem::particles
