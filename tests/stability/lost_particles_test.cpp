// Nothing lost silently. A particle thrown out of the domain by a numerical instability stops the run
// (RunError, exit 3 from the command line) with a message naming it, its speed, the step and what to
// change; particles leaving through an outlet are counted and nothing is said; particles leaving through
// a face of the domain that neither gravity nor an opened wall leads to draw one warning at the end.
// Coincident centres give a defined force and stop the run naming both particles (no NaN).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "silodem/core/error.hpp"
#include "silodem/run/simulation.hpp"
#include "silodem/scene/parse.hpp"
#include "silodem/scene/timestep.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

// The case that once went unnoticed: two spheres stacked on a floor, linear law, kn = 1e4 N/m, r = 1 cm,
// 2500 kg/m³, γn = 10.23 kg/s (damping ratio 0.71 on the pair). At dt = 9.4e-4 s (0.65 of the then
// printed, undamped limit) the top sphere was thrown out and removed as if it had left normally.
std::string stackToml(double dt) {
  return "[simulation]\ndt = " + std::to_string(dt) +
         "\ngravity = [0, 0, -9.81]\ndomain = { min = [-0.05, -0.05, -0.01], max = [0.05, 0.05, 0.1] }\n"
         "[[material]]\nname = \"ball\"\ndensity = 2500\nyoungs_modulus = 1e7\npoisson_ratio = 0.3\n"
         "[[contact]]\nbetween = [\"ball\", \"ball\"]\nnormal = \"linear\"\nnormal_stiffness = 1e4\n"
         "normal_damping = 10.23\n"
         "[[wall]]\nname = \"floor\"\nmaterial = \"ball\"\n"
         "vertices = [[-0.05, -0.05, 0], [0.05, -0.05, 0], [0.05, 0.05, 0], [-0.05, 0.05, 0]]\n"
         "[[stage]]\ncreate = { particles = [ { position = [0, 0, 0.01], radius = 0.01, material = \"ball\" },\n"
         "  { position = [0, 0, 0.03], radius = 0.01, material = \"ball\" } ] }\n"
         "[[stage]]\nrun = 2.0\n";
}

TEST(LostParticles, TheOnceSilentEjectionIsNowRefusedByTheDampedBound) {
  // 9.4e-4 s is above the damped one-contact limit, 7.5e-4 s (ζ = 0.71 on the pair: ω0 dt <= 1.035).
  EXPECT_THROW((void)scene::parseSceneText(stackToml(9.4e-4), "scene.toml"), InputError);
}

// Between the dense-packing bound and the one-contact limit the parser warns instead of refusing. A
// chain of three spheres between a floor and a ceiling (no gravity, the bottom one moving at 1 cm/s,
// linear, undamped) is unstable there: its fastest mode, 1.85 √(kn/m), has ω dt = 2.35 at 0.9 of the
// limit. The chain buckles, a sphere is thrown out sideways at 1.5 m/s, far more than the 1 cm/s the
// scene gives, and the run stops saying so (the command line exits 3: tests/app/cli_test.cpp).
std::string chainToml(double dt) {
  return "[simulation]\ndt = " + std::to_string(dt) +
         "\ndomain = { min = [-0.03, -0.03, -0.01], max = [0.03, 0.03, 0.07] }\n"
         "[[material]]\nname = \"ball\"\ndensity = 2500\nyoungs_modulus = 1e7\npoisson_ratio = 0.3\n"
         "[[contact]]\nbetween = [\"ball\", \"ball\"]\nnormal = \"linear\"\nnormal_stiffness = 1000\n"
         "[[wall]]\nname = \"floor\"\nmaterial = \"ball\"\n"
         "vertices = [[-0.03, -0.03, 0], [0.03, -0.03, 0], [0.03, 0.03, 0], [-0.03, 0.03, 0]]\n"
         "[[wall]]\nname = \"ceiling\"\nmaterial = \"ball\"\n"
         "vertices = [[-0.03, -0.03, 0.06], [-0.03, 0.03, 0.06], [0.03, 0.03, 0.06], [0.03, -0.03, 0.06]]\n"
         "[[stage]]\ncreate = { particles = [ { position = [0, 0, 0.01], velocity = [0.0001, 0, 0.01], radius = "
         "0.01, material = \"ball\" },\n  { position = [0, 0, 0.03], radius = 0.01, material = \"ball\" },\n"
         "  { position = [0, 0, 0.05], radius = 0.01, material = \"ball\" } ] }\n"
         "[[stage]]\nrun = 1.0\n";
}

TEST(LostParticles, AParticleThrownOutByAnInstabilityStopsTheRun) {
  const double limit = scene::estimateTimeStep(scene::parseSceneText(chainToml(1e-6), "scene.toml")).stabilityLimit;
  const scene::Scene s = scene::parseSceneText(chainToml(0.9 * limit), "scene.toml");
  ASSERT_EQ(s.warnings.size(), 1u) << "0.9 of the limit is accepted with the dense-packing warning";
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  try {
    sim.run();
    FAIL() << "the run ended normally; removed " << sim.world().removedCount;
  } catch (const RunError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("left the domain through its"), std::string::npos) << message;
    EXPECT_NE(message.find("numerical instability"), std::string::npos) << message;
    EXPECT_NE(message.find("moving at"), std::string::npos) << message;
    EXPECT_NE(message.find("reduce dt"), std::string::npos) << message;
  }
}

// A silo discharging through its outlet: particles leave through the bottom, counted, nothing said.
TEST(LostParticles, ADischargeThroughTheOutletIsCountedAndSilent) {
  const std::string text = R"([simulation]
dt = 2e-5
gravity = [0, 0, -9.81]
domain = { min = [-0.03, -0.03, -0.05], max = [0.03, 0.03, 0.12] }
[[material]]
name = "glass"
density = 2500
youngs_modulus = 5e6
poisson_ratio = 0.3
[[material]]
name = "steel"
density = 7800
youngs_modulus = 2e11
poisson_ratio = 0.3
[[contact]]
between = ["glass", "glass"]
normal = "hkk"
normal_damping = 5
[[contact]]
between = ["glass", "steel"]
normal = "hkk"
normal_damping = 5
[silo]
material = "steel"
width = 0.04
depth = 0.04
bin_height = 0.1
outlet_width = 0.02
[[stage]]
create = { lattice = { min = [-0.018, -0.018, 0.005], max = [0.018, 0.018, 0.06], spacing = 0.0045 }, radius = 0.002, material = "glass" }
[[stage]]
run = 0.1
[[stage]]
deactivate = ["outlet"]
[[stage]]
run = 0.15
)";
  const scene::Scene s = scene::parseSceneText(text, "silo.toml");
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  ::testing::internal::CaptureStderr();
  EXPECT_NO_THROW(sim.run());
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_GT(sim.world().removedCount, 50) << "the silo should discharge";
  EXPECT_EQ(err.find("left the domain"), std::string::npos) << err;
}

// Particles leaving through a face nothing leads to (here the top, thrown up by a fast create) are
// counted and named once at the end; the speed the scene gives them is no instability.
TEST(LostParticles, LeavingWhereNoOutletLeadsIsWarnedOnceAtTheEnd) {
  auto s = testing::emptyScene(1e-5, Vec3(-0.05, -0.05, 0), Vec3(0.05, 0.05, 0.1), Vec3(0, 0, -9.81));
  const int m = testing::addMaterial(s, "ball", 2500, 1e7, 0.3);
  testing::addContact(s, m, m, scene::NormalLaw::Hertz);
  testing::addParticles(s, {testing::particle(Vec3(0, 0, 0.05), Vec3(0, 0, 3), 0.005, m),
                            testing::particle(Vec3(0.02, 0, 0.05), Vec3(0, 0, 3.5), 0.005, m)});
  scene::Stage run;
  run.action = scene::RunAction{0.05, 0.0};
  s.stages.push_back(run);
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  ::testing::internal::CaptureStderr();
  EXPECT_NO_THROW(sim.run());
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(sim.world().removedCount, 2);
  EXPECT_NE(err.find("2 particle(s) left the domain through its z max face"), std::string::npos) << err;
}

// Coincident centres: no direction for the normal, so the pair pushes apart along +z, a finite force,
// and the overlap (two radii) stops the run naming both particles.
TEST(LostParticles, CoincidentCentresStopTheRunNamingBoth) {
  auto s = testing::emptyScene(1e-6, Vec3(-0.05, -0.05, -0.05), Vec3(0.05, 0.05, 0.05));
  const int m = testing::addMaterial(s, "ball", 2500, 1e7, 0.3);
  testing::addContact(s, m, m, scene::NormalLaw::Hkk, 1.0);
  testing::addParticles(s, {testing::particle(Vec3(0.001, 0.002, 0.003), Vec3::Zero(), 0.005, m),
                            testing::particle(Vec3(0.001, 0.002, 0.003), Vec3::Zero(), 0.005, m)});
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.executeStage(0);
  try {
    sim.advanceSteps(10);
    FAIL() << "coincident centres did not stop the run";
  } catch (const RunError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("particle 0"), std::string::npos) << message;
    EXPECT_NE(message.find("particle 1"), std::string::npos) << message;
    EXPECT_NE(message.find("centres coincide"), std::string::npos) << message;
  }
  const auto& st = sim.world().store;
  for (std::size_t i = 0; i < st.owned; ++i) {
    EXPECT_TRUE(st.force[i].allFinite()) << "a defined force, no NaN";
    EXPECT_TRUE(st.position[i].allFinite());
  }
}

}  // namespace
}  // namespace silodem
