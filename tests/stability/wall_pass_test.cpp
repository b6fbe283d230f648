// A sphere pressed slowly through a floor too soft for its weight (linear law, m g / kn = 2 R: the
// equilibrium overlap would be twice the radius). A wall contact ends once the centre is behind the wall,
// so without a check the sphere would sink through unnoticed; stable means the run stops with a message
// naming the particle and the wall before the centre reaches the wall plane.
#include <gtest/gtest.h>

#include <numbers>
#include <string>

#include "silodem/core/error.hpp"
#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

TEST(WallPassThrough, SinkingThroughASoftFloorStopsTheRun) {
  const double R = 0.002, g = 9.81;
  auto s = testing::emptyScene(1e-5, Vec3(-0.01, -0.01, -0.01), Vec3(0.01, 0.01, 0.01), Vec3(0, 0, -g));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  const double mass = 2500 * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  auto& c = testing::addContact(s, m, m, scene::NormalLaw::Linear, 2.0 * std::sqrt(mass * mass * g / (2 * R)));
  c.normalStiffness = mass * g / (2 * R);
  testing::addWall(s, "floor", m, {{-0.01, -0.01, 0}, {0.01, -0.01, 0}, {0.01, 0.01, 0}, {-0.01, 0.01, 0}});
  testing::addParticles(s, {testing::particle(Vec3(0, 0, R), Vec3::Zero(), R, m)});
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.executeStage(0);
  try {
    sim.advanceSteps(200000);  // 2 s: critically damped, it would reach its depth in well under 0.1 s
    FAIL() << "the sphere sank to z = " << sim.world().store.position[0].z() << " m without the run stopping";
  } catch (const RunError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("particle 0"), std::string::npos) << what;
    EXPECT_NE(what.find("wall 'floor'"), std::string::npos) << what;
    EXPECT_NE(what.find("about to pass through the wall"), std::string::npos) << what;
    EXPECT_GT(sim.world().store.position[0].z(), 0.0) << "stopped before the centre reached the floor";
  }
}

}  // namespace
}  // namespace silodem
