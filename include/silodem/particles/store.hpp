#pragma once
// The particle store: one array per field (structure of arrays), owned particles first, ghosts after.
#include <cstdint>
#include <vector>

#include "silodem/core/vec3.hpp"

namespace silodem::particles {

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

  std::size_t size() const { return id.size(); }

  void add(ParticleId newId, const Vec3& x, const Vec3& v, const Vec3& omega, double r, double density,
           std::int32_t mat) {
    const double mass = density * (4.0 / 3.0) * 3.14159265358979323846 * r * r * r;
    id.push_back(newId);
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

  // Applies a permutation: new slot k takes the particle that was in slot order[k]; slots not listed
  // are dropped. Used for removal and for the spatial sort at rebuild.
  void permute(const std::vector<std::uint32_t>& order) {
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
  template <class T>
  static void gather(std::vector<T>& field, const std::vector<std::uint32_t>& order) {
    std::vector<T> next(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) next[k] = field[order[k]];
    field.swap(next);
  }
};

}  // namespace silodem::particles
