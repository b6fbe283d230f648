// Conservation laws: momentum and angular momentum in a frictional collision (exact for pairwise equal
// and opposite forces with la + lb = d), energy of an elastic gas (leapfrog is symplectic: bounded error).
#include <gtest/gtest.h>

#include <cmath>

#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

using scene::NormalLaw;

TEST(Conservation, FrictionalPairKeepsMomentumAndAngularMomentum) {
  auto s = testing::emptyScene(1e-7, Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const int m = testing::addMaterial(s, "m", 2500, 1e9, 0.25);
  auto& c = testing::addContact(s, m, m, NormalLaw::Hkk, 5.0);
  testing::addFriction(c, 2e5, 1.0, 0.4);
  // Oblique, with spin, unequal sizes.
  testing::addParticles(
      s, {testing::particle(Vec3(-0.0061, 0.002, 0.001), Vec3(1.0, 0.3, -0.2), 0.006, m, Vec3(5, -20, 30)),
          testing::particle(Vec3(0.0041, -0.001, 0), Vec3(-0.8, 0.0, 0.4), 0.004, m, Vec3(-40, 10, 0))});
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  const auto& st = sim.world().store;
  auto momentum = [&] { return Vec3(st.mass(0) * st.velocity[0] + st.mass(1) * st.velocity[1]); };
  auto angular = [&] {
    Vec3 l = Vec3::Zero();
    for (int i = 0; i < 2; ++i)
      l += st.mass(i) * st.position[i].cross(st.velocity[i]) + st.angularVelocity[i] / st.inverseInertia(i);
    return l;
  };
  const Vec3 p0 = momentum(), l0 = angular();
  std::int64_t contactSteps = 0;
  for (int n = 0; n < 20000; ++n) {
    sim.advanceSteps(1);
    contactSteps += sim.world().contactCount;
  }
  ASSERT_GT(contactSteps, 100) << "the spheres must have collided";
  // Round-off: relative 1e-12 of the scale of each quantity.
  EXPECT_LT((momentum() - p0).norm(), 1e-12 * p0.norm());
  const double lScale = st.mass(0) * 0.006 * 1.0;
  EXPECT_LT((angular() - l0).norm(), 1e-12 * lScale);
}

// Hertz elastic energy (2/5) kn ξ^{5/2} of every touching pair and every sphere pressing a box face.
double elasticEnergy(const run::World& w, double Estar, double EstarWall, double L) {
  const auto& st = w.store;
  double u = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    for (std::size_t j = i + 1; j < st.size(); ++j) {
      const double xi = st.radius[i] + st.radius[j] - (st.position[i] - st.position[j]).norm();
      if (xi > 0)
        u += 0.4 * 4.0 / 3.0 * Estar * std::sqrt(st.radius[i] * st.radius[j] / (st.radius[i] + st.radius[j])) *
             std::pow(xi, 2.5);
    }
    for (int k = 0; k < 3; ++k)
      for (double gap : {st.position[i][k], L - st.position[i][k]}) {
        const double xi = st.radius[i] - gap;
        if (xi > 0) u += 0.4 * 4.0 / 3.0 * EstarWall * std::sqrt(st.radius[i]) * std::pow(xi, 2.5);
      }
  }
  return u;
}

// 1000 elastic spheres in a closed box, no gravity: total energy (kinetic + Hertz elastic) within 1e-3
// over 1e5 steps.
TEST(Conservation, ElasticGasKeepsEnergy) {
  const double R = 0.002, L = 0.06;
  auto s = testing::emptyScene(2e-6, Vec3(-0.001, -0.001, -0.001), Vec3(L + 0.001, L + 0.001, L + 0.001));
  const int m = testing::addMaterial(s, "m", 2500, 1e8, 0.3);
  testing::addContact(s, m, m, NormalLaw::Hertz);
  testing::addBox(s, m, Vec3(0, 0, 0), Vec3(L, L, L));
  scene::LatticeFill lattice;
  lattice.box = {Vec3(0, 0, 0), Vec3(L, L, L)};
  lattice.spacing = L / 10;
  lattice.radius = R;
  lattice.material = m;
  lattice.velocitySpread = 1.0;
  scene::Stage stage;
  stage.action = scene::CreateAction{lattice};
  s.stages.push_back(stage);
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  ASSERT_EQ(sim.world().store.size(), 1000u);
  const double Estar = 1e8 / (2 * (1 - 0.09)), EstarWall = Estar;
  auto energy = [&] { return sim.world().kineticEnergy() + elasticEnergy(sim.world(), Estar, EstarWall, L); };
  const double e0 = energy();
  std::int64_t contacts = 0;
  double worst = 0;
  for (int block = 0; block < 100; ++block) {
    sim.advanceSteps(1000);
    contacts += sim.world().contactCount;
    worst = std::max(worst, std::abs(energy() - e0) / e0);
  }
  EXPECT_GT(contacts, 0);
  EXPECT_LT(worst, 1e-3);
  EXPECT_EQ(sim.world().store.size(), 1000u) << "no particle may escape the box";
}

}  // namespace
}  // namespace silodem
