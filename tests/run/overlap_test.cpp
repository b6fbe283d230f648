// A later create stage whose particles overlap particles that exist by then stops the run with an
// InputError at the stage, naming both particles, the overlap and the time; every rank throws the same
// message whatever the rank count (run this binary under mpiexec to see it). Touching is allowed.
#include <gtest/gtest.h>

#include <string>

#include "silodem/core/error.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/run/simulation.hpp"
#include "silodem/scene/parse.hpp"

namespace silodem {
namespace {

// Lines 1-11; no gravity, so particles at rest stay exactly where they were created.
const std::string kHead = R"([simulation]
dt = 1e-5
domain = { min = [-0.1, -0.1, -0.1], max = [0.1, 0.1, 0.1] }
[[material]]
name = "glass"
density = 2500
youngs_modulus = 1e7
poisson_ratio = 0.25
[[contact]]
between = ["glass", "glass"]
normal = "hertz"
)";

// Lines 12-16: two particles 12 mm apart (radius 5 mm), then 1 ms.
const std::string kFirst = R"([[stage]]
create = { particles = [ { position = [0, 0, 0], radius = 0.005, material = "glass" },
                         { position = [0.012, 0, 0], radius = 0.005, material = "glass" } ] }
[[stage]]
run = 1e-3
)";

std::string sphere(const std::string& position) {
  return "{ position = " + position + ", radius = 0.005, material = \"glass\" }";
}

// The message of the InputError the run ends with, or "" when it ends without one.
std::string runError(const std::string& text) {
  const scene::Scene scene = scene::parseSceneText(text, "scene.toml");
  parallel::Context context;
  run::Simulation sim(scene, context, run::RunOptions{.quiet = true});
  try {
    sim.run();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CreateOverlap, ListOverlappingExistingParticlesStopsTheRun) {
  // Stage 3 (create at line 18): particles[1] overlaps both existing particles; the smaller id is named.
  const std::string error = runError(kHead + kFirst + "[[stage]]\ncreate = { particles = [ " + sphere("[0, 0.05, 0]") +
                                     ", " + sphere("[0.006, 0, 0]") + " ] }\n[[stage]]\nrun = 1e-3\n");
  EXPECT_EQ(error,
            "scene.toml:18:10: create stage at t = 0.001 s: the new particle particles[1] (id 3) at [0.006, 0, 0] m, "
            "radius 0.005 m, overlaps the existing particle id 0 at [0, 0, 0] m, radius 0.005 m, by 0.004 m (centres "
            "0.006 m apart, less than the sum of the radii 0.01 m); particles may touch but not overlap: create them "
            "where there is room (a remove stage can clear the region first), or use a random fill or a source, "
            "which place new particles around the existing ones");
}

TEST(CreateOverlap, LatticeOverlappingAnExistingParticleStopsTheRun) {
  // Sites at 0.01 and 0.03 along each axis; site 2 (0.01, 0.03, 0.01) is 1 mm from the particle at
  // (0.01, 0.029, 0.01).
  const std::string error =
      runError(kHead + kFirst + "[[stage]]\ncreate = { particles = [ " + sphere("[0.01, 0.029, 0.01]") +
               " ] }\n[[stage]]\ncreate = { lattice = { min = [0, 0, 0], max = [0.04, 0.04, 0.04], spacing = 0.02 }, "
               "radius = 0.005, material = \"glass\" }\n");
  EXPECT_EQ(error.rfind("scene.toml:20:10: create stage at t = 0.001 s: the new particle at lattice site 2 (id 5) at "
                        "[0.01, 0.03, 0.01] m, radius 0.005 m, overlaps the existing particle id 2 at "
                        "[0.01, 0.029, 0.01] m, radius 0.005 m, by 0.009 m",
                        0),
            0u)
      << error;
}

TEST(CreateOverlap, TouchingAndFreeSpaceAreAllowed) {
  // Touching particle 1 (12 mm + 10 mm), and far from both; then a random fill, which finds room.
  EXPECT_EQ(runError(kHead + kFirst + "[[stage]]\ncreate = { particles = [ " + sphere("[0.022, 0, 0]") + ", " +
                     sphere("[0, 0, 0.05]") +
                     " ] }\n[[stage]]\ncreate = { random = { min = [-0.05, -0.05, -0.05], "
                     "max = [0.05, 0.05, 0.05], count = 20 }, radius = 0.005, material = \"glass\" }\n"
                     "[[stage]]\nrun = 1e-4\n"),
            "");
}

// After a remove stage clears the region, the same create finds room.
TEST(CreateOverlap, RemoveStageMakesRoom) {
  EXPECT_EQ(runError(kHead + kFirst +
                     "[[stage]]\nremove = { region = { min = [-0.01, -0.01, -0.01], "
                     "max = [0.01, 0.01, 0.01] } }\n[[stage]]\ncreate = { particles = [ " +
                     sphere("[0.002, 0, 0]") + " ] }\n"),
            "");
}

}  // namespace
}  // namespace silodem
