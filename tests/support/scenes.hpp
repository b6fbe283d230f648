#pragma once
// Small scene builders for tests: scenes as structs, so physics tests do not depend on the parser.
#include <string>
#include <vector>

#include "silodem/scene/scene.hpp"

namespace silodem::testing {

inline scene::Scene emptyScene(double dt, const Vec3& lo, const Vec3& hi, const Vec3& gravity = Vec3::Zero()) {
  scene::Scene s;
  s.path = "test";
  s.simulation.dt = dt;
  s.simulation.gravity = gravity;
  s.simulation.domain = {lo, hi};
  return s;
}

inline int addMaterial(scene::Scene& s, const std::string& name, double density, double youngs, double poisson) {
  s.materials.push_back({name, density, youngs, poisson, {}});
  return static_cast<int>(s.materials.size()) - 1;
}

inline scene::Contact& addContact(scene::Scene& s, int a, int b, scene::NormalLaw normal, double damping = 0.0) {
  scene::Contact c;
  c.materialA = a;
  c.materialB = b;
  c.normal = normal;
  c.normalDamping = damping;
  s.contacts.push_back(c);
  return s.contacts.back();
}

inline void addFriction(scene::Contact& c, double kt, double gammaT, double mu) {
  c.tangential = scene::TangentialLaw::Cundall;
  c.tangentialStiffness = kt;
  c.tangentialDamping = gammaT;
  c.friction = mu;
}

inline int addWall(scene::Scene& s, const std::string& name, int material, std::vector<Vec3> vertices) {
  scene::Wall w;
  w.name = name;
  w.material = material;
  w.vertices = std::move(vertices);
  s.walls.push_back(w);
  return static_cast<int>(s.walls.size()) - 1;
}

inline void addParticles(scene::Scene& s, std::vector<scene::ParticleInit> particles) {
  scene::Stage stage;
  stage.action = scene::CreateAction{std::move(particles)};
  s.stages.push_back(stage);
}

inline scene::ParticleInit particle(const Vec3& x, const Vec3& v, double radius, int material,
                                    const Vec3& omega = Vec3::Zero()) {
  scene::ParticleInit p;
  p.position = x;
  p.velocity = v;
  p.angularVelocity = omega;
  p.radius = radius;
  p.material = material;
  return p;
}

// Six inward-facing quad walls of the box [lo, hi].
inline void addBox(scene::Scene& s, int material, const Vec3& lo, const Vec3& hi) {
  const double x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
  addWall(s, "x0", material, {{x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1}, {x0, y0, z1}});
  addWall(s, "x1", material, {{x1, y0, z0}, {x1, y0, z1}, {x1, y1, z1}, {x1, y1, z0}});
  addWall(s, "y0", material, {{x0, y0, z0}, {x0, y0, z1}, {x1, y0, z1}, {x1, y0, z0}});
  addWall(s, "y1", material, {{x0, y1, z0}, {x1, y1, z0}, {x1, y1, z1}, {x0, y1, z1}});
  addWall(s, "z0", material, {{x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0}});
  addWall(s, "z1", material, {{x0, y0, z1}, {x0, y1, z1}, {x1, y1, z1}, {x1, y0, z1}});
}

}  // namespace silodem::testing
