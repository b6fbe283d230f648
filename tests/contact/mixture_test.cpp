// Size ratios 10:1 and 50:1. The link cells are sized by the largest sphere, so without levels a large
// sphere's cell holds (ratio)³ small ones and the search cost grows with the ratio; with the levels it
// stays near O(N). Checked by the search's own count of distance tests (deterministic, not a timing).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "silodem/core/random.hpp"
#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

struct Mixture {
  std::size_t pairs = 0;
  double testsPerParticle = 0.0;
  bool matchesBruteForce = false;
};

// `small` spheres of radius r and `large` of radius ratio × r at random (overlapping) places in a box
// whose volume grows with the count, so the density is the same for any count.
Mixture search(double ratio, std::size_t small, std::size_t large, std::uint64_t seed) {
  const double r = 0.2e-3;
  const double side = 0.01 * std::cbrt(static_cast<double>(small) / 4000.0);
  auto s = testing::emptyScene(1e-6, Vec3(0, 0, 0), Vec3(side, side, side));
  s.simulation.skin = 0.2 * r;  // a skin sized to the large spheres would make every small one's list huge
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  testing::addContact(s, m, m, scene::NormalLaw::Hertz);
  std::vector<scene::ParticleInit> ps;
  for (std::uint64_t k = 0; k < small + large; ++k) {
    auto u = [&](std::uint64_t d) { return randomUniform(seed, RandomPurpose::RandomFill, k, d); };
    ps.push_back(testing::particle(side * Vec3(u(0), u(1), u(2)), Vec3::Zero(), k < large ? ratio * r : r, m));
  }
  testing::addParticles(s, ps);
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  sim.world().rebuild();
  const auto& w = sim.world();
  const auto& st = w.store;
  std::set<std::pair<ParticleId, ParticleId>> expected, found;
  for (std::size_t i = 0; i < st.size(); ++i)
    for (std::size_t j = i + 1; j < st.size(); ++j)
      if ((st.position[i] - st.position[j]).norm() < st.radius[i] + st.radius[j] + w.skin)
        expected.insert(std::minmax(st.id[i], st.id[j]));
  for (std::size_t p = 0; p < w.pairs.size(); ++p) found.insert({st.id[w.pairs.a[p]], st.id[w.pairs.b[p]]});
  return {w.pairs.size(), static_cast<double>(w.pairs.distanceTests) / static_cast<double>(st.size()),
          found == expected && found.size() == w.pairs.size()};
}

TEST(Mixtures, SearchIsCompleteAndItsCostDoesNotGrowWithNOrTheRatio) {
  for (double ratio : {10.0, 50.0}) {
    // 1 % of the volume in large spheres at 10:1, 5 % at 50:1: a few large among many small.
    const std::size_t large = ratio == 10.0 ? 4 : 1;
    const Mixture n = search(ratio, 4000, large, 1);
    const Mixture twice = search(ratio, 8000, 2 * large, 2);
    std::printf("ratio %.0f:1: %.1f distance tests per particle at N = %zu, %.1f at N = %zu\n", ratio,
                n.testsPerParticle, 4000 + large, twice.testsPerParticle, 8000 + 2 * large);
    EXPECT_TRUE(n.matchesBruteForce) << ratio;
    EXPECT_TRUE(twice.matchesBruteForce) << ratio;
    ASSERT_GT(n.pairs, 1000u);
    // Near O(N): doubling N at the same density changes the work per particle by under 25 %, and it
    // stays within a few tens of tests per particle (a large sphere's cell alone would hold ratio³/8
    // small spheres' worth of volume: over 15,000 at 50:1).
    EXPECT_LT(twice.testsPerParticle, 1.25 * n.testsPerParticle) << ratio;
    EXPECT_LT(n.testsPerParticle, 60.0) << ratio;
  }
}

// Small spheres thrown at 0.5 m/s onto large ones resting on a floor inside a box: none passes through a large
// sphere or a wall. "Through" means an overlap deeper than half the small radius with a large sphere,
// or a centre beyond a wall by more than that; an honest contact overlaps by well under 1 % here
// (gravity over a stiffness of E = 10 MPa).
TEST(Mixtures, SmallSpheresDoNotPassLargeOnesOrWalls) {
  for (double ratio : {10.0, 50.0}) {
    const double r = 0.2e-3, R = ratio * r, side = 4.2 * R;
    auto s = testing::emptyScene(0.0, Vec3(0, 0, -R), Vec3(side, side, 8 * R), Vec3(0, 0, -9.81));
    s.simulation.skin = 0.2 * r;
    const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
    testing::addContact(s, m, m, scene::NormalLaw::Hkk, 0.0);
    testing::addBox(s, m, Vec3(0, 0, 0), Vec3(side, side, 8 * R));
    std::vector<scene::ParticleInit> ps;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        ps.push_back(testing::particle(Vec3((1.05 + 2.1 * i) * R, (1.05 + 2.1 * j) * R, R), Vec3::Zero(), R, m));
    const int perSide = static_cast<int>(side / (2.6 * r));
    for (int i = 0; i < perSide; ++i)
      for (int j = 0; j < perSide; ++j)
        ps.push_back(testing::particle(Vec3((i + 0.5) * side / perSide, (j + 0.5) * side / perSide, 2 * R + 2 * r),
                                       Vec3(0, 0, -0.5), r, m));
    testing::addParticles(s, ps);
    // dt from the small spheres' contact time; damping from the hkk law (e about 0.5 at 0.5 m/s).
    const double mass = 2500 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    s.contacts[0].normalDamping =
        0.3 * std::pow(mass, 0.4) * std::pow(4.0 / 3.0 * 1e7 / (2 * (1 - 0.09)) * std::sqrt(r / 2), 0.6);
    s.simulation.dt = 0.05 * 2.868 * std::pow(mass * mass / (r * std::pow(1e7 / (1 - 0.09), 2) * 0.5), 0.2);
    parallel::Context context;
    run::Simulation sim(s, context);
    sim.executeStage(0);
    // 20 ms: the small spheres land on the large ones at 0.5 m/s, roll off into the gaps and onto the
    // floor; checked every 50 steps, so a sphere that went through and out again is caught too.
    const auto steps = static_cast<std::int64_t>(0.02 / s.simulation.dt);
    double deepest = 0.0, beyond = -1.0;
    const auto& st = sim.world().store;
    for (std::int64_t done = 0; done < steps; done += 50) {
      sim.advanceSteps(50);
      for (std::size_t i = 0; i < st.owned; ++i) {
        if (st.radius[i] > r * 1.5) continue;
        for (std::size_t j = 0; j < st.owned; ++j)
          if (st.radius[j] > r * 1.5)
            deepest = std::max(deepest, st.radius[i] + st.radius[j] - (st.position[i] - st.position[j]).norm());
        for (int k = 0; k < 3; ++k) {
          beyond = std::max(beyond, -st.position[i][k]);
          beyond = std::max(beyond, st.position[i][k] - (k == 2 ? 8 * R : side));
        }
      }
    }
    std::printf("ratio %.0f:1: %zu spheres, deepest small-large overlap %.3g r, furthest beyond a wall %.3g r\n", ratio,
                static_cast<std::size_t>(st.owned), deepest / r, beyond / r);
    EXPECT_EQ(sim.globalParticleCount(), static_cast<std::int64_t>(ps.size())) << "none lost through a wall";
    EXPECT_LT(deepest, 0.5 * r) << ratio;
    EXPECT_LT(beyond, 0.5 * r) << ratio;
  }
}

}  // namespace
}  // namespace silodem
