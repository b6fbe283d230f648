// The forces on the walls, read between advances, are those of the advance's last step (they are summed
// only at the steps whose wall forces are read): a sphere bouncing on a floor on an undamped linear
// spring presses on it with k (R - z) at the position z it has after the advance (to 1e-12 relative:
// rounding; a step's drift changes it by some 1e-2 here).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

TEST(WallForceSums, AfterAnAdvanceAreThoseOfItsLastStep) {
  const double R = 0.002;
  auto s = testing::emptyScene(1e-5, Vec3(-0.02, -0.02, -0.01), Vec3(0.02, 0.02, 0.03), Vec3(0, 0, -9.81));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  testing::addContact(s, m, m, scene::NormalLaw::Linear).normalStiffness = 1000.0;
  testing::addWall(s, "floor", m, {{-0.02, -0.02, 0}, {0.02, -0.02, 0}, {0.02, 0.02, 0}, {-0.02, 0.02, 0}});
  // 10 um into the floor, at rest: it bounces with a period of 2 pi sqrt(m / k) = 1.8 ms (180 steps).
  testing::addParticles(s, {testing::particle(Vec3(0.001, 0.002, R - 1e-5), Vec3::Zero(), R, m)});
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  int pressed = 0;
  for (int advance = 0; advance < 8; ++advance) {
    sim.advanceSteps(7);  // a fraction of the contact's duration each time
    const Vec3 read = sim.world().wallForces()[0];
    const double overlap = R - sim.world().store.position[0].z();
    const double expected = overlap > 0.0 ? -1000.0 * overlap : 0.0;  // pressing down on the floor
    EXPECT_NEAR(read.z(), expected, 1e-12 * 1000.0 * 1e-5) << "after advance " << advance;
    EXPECT_EQ(read.x(), 0.0);
    EXPECT_EQ(read.y(), 0.0);
    if (read.z() < 0.0) ++pressed;
  }
  EXPECT_GT(pressed, 2);
}

}  // namespace
}  // namespace silodem
