// A World from a scene: the step, gravity and domain, the contact parameters by material pair, the
// walls, the skin and the link cells.
#include <algorithm>
#include <cmath>
#include <limits>

#include "silodem/run/world.hpp"
#include "silodem/scene/particle_kinds.hpp"

namespace silodem::run {

namespace {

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
      p.stiffness = c->normal == scene::NormalLaw::Linear
                        ? c->normalStiffness
                        : 4.0 / 3.0 * scene::effectiveModulus(s.materials[a], s.materials[b]);
      p.normalDamping = c->normal == scene::NormalLaw::Hertz ? 0.0 : c->normalDamping;
      if (c->tangential == scene::TangentialLaw::Cundall) {
        p.tangentialStiffness = c->tangentialStiffness;
        p.tangentialDamping = c->tangentialDamping;
        p.friction = c->friction;
        p.rollingFriction = c->rollingFriction;
        p.rollingDamping = c->rollingDamping;
      }
    }
  return table;
}

}  // namespace

void World::setUp(const scene::Scene& scene, const scene::Composition& composition, const parallel::Context& on) {
  context = &on;
  const auto& sim = scene.simulation;
  dt = sim.dt;
  gravity = sim.gravity;
  domainMin = sim.domain.min;
  domainMax = sim.domain.max;
  store.rotates = composition.friction;
  for (std::size_t m = 0; m < scene.materials.size(); ++m)
    store.setDensity(static_cast<std::int32_t>(m), scene.materials[m].density);
  hasHistory = composition.friction;
  hasRollingHistory = composition.rolling && composition.rollingModel == scene::RollingModel::Epsd;
  params = paramTable(scene);
  for (const auto& wall : scene.walls) {
    walls.emplace_back(wall.vertices, wall.material, wall.active);
    wallNames.push_back(wall.name);
  }
  wallForceSums.resize(walls.size());
  motions.setUp(scene);
  sensors.setUp(scene);
  // The skin is set once from the radii the scene creates, so the cell grid keeps its shape.
  double largest = 0.0, smallest = std::numeric_limits<double>::infinity(), fastest = 0.0;
  scene::forEachParticleKind(scene, [&](const scene::ParticleKind& kind) {
    smallest = std::min(smallest, kind.radiusMin);
    largest = std::max(largest, kind.radiusMax);
    fastest = std::max(fastest, kind.speed);
  });
  for (const auto& m : scene.motions) fastest = std::max(fastest, m.fastestPoint);
  setUpExits(scene, fastest);
  skin = skinFor(sim.skin, smallest, largest);
  noteRadius(largest);
  rebalanceThreshold = sim.rebalanceThreshold;
  setUpGrid();
}

// Which faces of the domain particles may leave through without a word: the one gravity points to
// (discharge, an open bottom) and those an opening wall faces (an outlet or gate: a wall inactive at
// the start, switched off by a stage or moved). And the speed no particle can reach but by an instability:
// twice the free fall across the domain plus the fastest a stage or source makes (at least 1 cm/s).
void World::setUpExits(const scene::Scene& scene, double fastest) {
  auto faceAlong = [](const Vec3& direction) {
    int axis = 0;
    direction.cwiseAbs().maxCoeff(&axis);
    return 2 * axis + (direction[axis] > 0 ? 1 : 0);
  };
  const double g = gravity.norm();
  if (g > 0) expectedExit[faceAlong(gravity)] = true;
  std::vector<bool> opens(walls.size(), false);
  for (std::size_t w = 0; w < walls.size(); ++w) opens[w] = !walls[w].active() || motions.moves(static_cast<int>(w));
  for (const auto& stage : scene.stages)
    if (const auto* change = std::get_if<scene::SwitchWallsAction>(&stage.action))
      if (!change->activate)
        for (int w : change->walls) opens[static_cast<std::size_t>(w)] = true;
  for (std::size_t w = 0; w < walls.size(); ++w)
    if (opens[w]) expectedExit[faceAlong(-walls[w].normal())] = true;
  const double height = g > 0 ? std::abs(gravity.dot(domainMax - domainMin)) / g : 0.0;
  ejectionSpeed = 2.0 * (std::sqrt(2.0 * g * height) + std::max(fastest, 0.01));
}

}  // namespace silodem::run
