// Walls from [[mesh]] and [silo] in a running simulation: a sphere resting where STL triangles meet makes
// one contact and the triangles carry exactly its weight; beads poured into a generated hopper with the
// outlet shut stay inside.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "silodem/run/simulation.hpp"
#include "silodem/scene/parse.hpp"
#include "support/stl_files.hpp"

namespace silodem {
namespace {

// Linear spring-dashpot at damping ratio 0.68 (kn = 1e4 N/m, m = 0.0105 kg: γn = 0.68 × 2 √(kn m)); the
// rest overlap m g / kn = 1e-5 m.
std::string sphereOnMesh(const std::string& file, double x, double y) {
  return R"([simulation]
dt = 2e-5
gravity = [0, 0, -9.81]
domain = { min = [-1, -1, -1], max = [1, 1, 1] }
[[material]]
name = "ball"
density = 2500
youngs_modulus = 1e7
poisson_ratio = 0.3
[[material]]
name = "plate"
density = 7800
youngs_modulus = 1e9
poisson_ratio = 0.3
[[contact]]
between = ["ball", "plate"]
normal = "linear"
normal_stiffness = 1e4
normal_damping = 14
[[mesh]]
name = "plate"
file = ")" +
         file + R"("
material = "plate"
[[stage]]
create = { particles = [ { position = [)" +
         std::to_string(x) + ", " + std::to_string(y) + R"(, 0.01], radius = 0.01, material = "ball" } ] }
)";
}

// Tolerance: after 0.2 s, 130 e-foldings of the damped oscillation, the sphere is at rest to rounding.
TEST(MeshContact, OneContactWhereTrianglesMeet) {
  struct Case {
    const char* name;
    const char* file;
    double x, y;
  };
  for (const Case c : {Case{"face", "square_split.stl", 0.2, -0.1}, Case{"shared edge", "square_split.stl", 0.1, 0.1},
                       Case{"vertex of 4 triangles", "square_fan.stl", 0.0, 0.0},
                       Case{"edge of the fan", "square_fan.stl", 0.2, -0.2}}) {
    SCOPED_TRACE(c.name);
    const scene::Scene s =
        scene::parseSceneText(sphereOnMesh(silodem::testing::stlDataFile(c.file), c.x, c.y), "scene.toml");
    parallel::Context context;
    run::Simulation sim(s, context);
    sim.executeStage(0);
    auto& w = sim.world();
    std::int64_t most = 0, fewest = 1;
    for (int n = 0; n < 10000; ++n) {
      sim.advanceSteps(1);
      most = std::max(most, w.contactCount);
      if (n > 10) fewest = std::min(fewest, w.contactCount);
    }
    EXPECT_EQ(most, 1);
    EXPECT_EQ(fewest, 1);
    const double weight = w.store.mass(0) * 9.81;
    Vec3 load = Vec3::Zero();
    int carrying = 0;
    for (const auto& f : w.wallForces()) {
      load += f;
      carrying += f != Vec3::Zero();
    }
    EXPECT_EQ(carrying, 1);
    EXPECT_NEAR(-load.z() / weight, 1.0, 1e-9);
    EXPECT_NEAR(load.head<2>().norm() / weight, 0.0, 1e-9);
  }
}

// Beads (as in jobs/silo-fill.toml) poured into a hopper made by [silo]: 20 beads fall 5 cm and settle
// for 0.3 s with the outlet shut; none may leave or cross a wall.
TEST(GeneratedSilo, BeadsPouredIntoTheHopperStayInside) {
  const scene::Scene s = scene::parseSceneText(R"([simulation]
dt = 2.5e-5
gravity = [0, 0, -9.81]
domain = { min = [-0.05, -0.04, -0.02], max = [0.05, 0.04, 0.15] }
[[material]]
name = "beads"
density = 2500
youngs_modulus = 5e6
poisson_ratio = 0.3
[[material]]
name = "steel"
density = 7800
youngs_modulus = 1e9
poisson_ratio = 0.3
[[contact]]
between = ["beads", "beads"]
normal = "hkk"
normal_damping = 7.1
tangential = "cundall"
tangential_stiffness = 1000
tangential_damping = 0.04
friction = 0.5
[[contact]]
between = ["beads", "steel"]
normal = "hkk"
normal_damping = 17.5
tangential = "cundall"
tangential_stiffness = 2000
tangential_damping = 0.1
friction = 0.3
[silo]
material = "steel"
width = 0.06
depth = 0.04
bin_height = 0.06
outlet_width = 0.012
hopper_half_angle = 30
[[stage]]
create = { random = { min = [-0.024, -0.014, 0.05], max = [0.024, 0.014, 0.095], count = 20 }, radius = 0.003,
           material = "beads" }
[[stage]]
run = 0.3
)",
                                               "scene.toml");
  ASSERT_EQ(s.walls.size(), 9u);
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  auto& w = sim.world();
  ASSERT_EQ(w.store.size(), 20u);
  double lowest = 1;
  sim.advanceSteps(std::llround(0.3 / s.simulation.dt));
  EXPECT_EQ(w.store.size(), 20u);
  EXPECT_EQ(w.removedCount, 0);
  for (std::size_t i = 0; i < w.store.size(); ++i) {
    // The silo is convex: inside it, a centre is above every wall's plane.
    for (const auto& wall : s.walls) {
      const auto& v = wall.vertices;
      const Vec3 n = (v[1] - v[0]).cross(v[2] - v[0]).normalized();
      EXPECT_GT((w.store.position[i] - v[0]).dot(n), 0.5 * w.store.radius[i]) << "bead " << i << ", wall " << wall.name;
    }
    lowest = std::min(lowest, w.store.position[i].z());
  }
  // The beads reached the hopper (its top is 4.2 cm above the outlet).
  EXPECT_LT(lowest, 0.04);
}

}  // namespace
}  // namespace silodem
