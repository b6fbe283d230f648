// A bed under gravity comes to rest: its kinetic energy falls below 1e-9 of its peak and stays there
// (no jitter, no creep from the tangential springs). The bed is stacked so that every sphere is held by
// several contacts: the model has no rolling resistance, so a sphere loose in a cavity of a random bed
// may roll for seconds before a collision stops it, which is physics, not instability.
#include <gtest/gtest.h>

#include <cmath>

#include "silodem/core/random.hpp"
#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

TEST(Settling, BedComesToRestAndStays) {
  const double R = 0.002, L = 12 * R;  // a square layer of 6 x 6 spheres fills the floor exactly
  auto s = testing::emptyScene(1e-5, Vec3(-0.001, -0.001, -0.001), Vec3(L + 0.001, L + 0.001, 0.1), Vec3(0, 0, -9.81));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  // Linear spring–dashpot, e = 0.3 (damping ratio 0.358 of kn = 1000 N/m, m* = m/2), friction 0.5.
  const double mass = 2500 * 4.0 / 3.0 * M_PI * R * R * R, kn = 1000.0;
  auto& c = testing::addContact(s, m, m, scene::NormalLaw::Linear, 2 * 0.358 * std::sqrt(kn * mass / 2));
  c.normalStiffness = kn;
  testing::addFriction(c, 300.0, 0.05, 0.5);
  testing::addBox(s, m, Vec3(0, 0, 0), Vec3(L, L, 0.1));
  // Layers alternate 6 x 6 on the square sites and 5 x 5 in the hollows, dropped from small gaps with
  // random vertical velocities.
  std::vector<scene::ParticleInit> ps;
  for (int layer = 0; layer < 6; ++layer) {
    const int n = layer % 2 == 0 ? 6 : 5;
    const double offset = layer % 2 == 0 ? R : 2 * R;
    const double z = R + layer * (std::sqrt(2.0) * R + 0.3 * R);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double v = 0.1 * (randomUniform(1, RandomPurpose::LatticeVelocity, ps.size(), 0) - 0.5);
        ps.push_back(testing::particle(Vec3(offset + 2 * R * i, offset + 2 * R * j, z), Vec3(0, 0, v), R, m));
      }
  }
  testing::addParticles(s, ps);
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  const std::size_t count = sim.world().store.size();
  ASSERT_EQ(count, 3u * 36u + 3u * 25u);
  // 0.5 s to settle (the energy falls by about a decade every 0.03 s), then 0.5 s that must stay at rest.
  double peak = 0;
  for (int block = 0; block < 500; ++block) {
    sim.advanceSteps(100);
    peak = std::max(peak, sim.world().kineticEnergy());
  }
  double worst = 0;
  for (int block = 0; block < 500; ++block) {
    sim.advanceSteps(100);
    worst = std::max(worst, sim.world().kineticEnergy());
  }
  EXPECT_GT(sim.world().contactCount, static_cast<std::int64_t>(3 * count)) << "a bed, not a gas";
  EXPECT_LT(worst, 1e-9 * peak) << "from 0.5 s to 1 s the bed must be at rest";
  EXPECT_EQ(sim.world().store.size(), count);
}

}  // namespace
}  // namespace silodem
