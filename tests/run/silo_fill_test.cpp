// The main job, jobs/silo-fill.toml, in a short version: the same silo, walls, materials and laws with a
// 6-layer lattice (2,700 beads). Checks the particle count, that the kinetic energy decays, and that the
// walls together carry the bed's weight (vertical wall forces summed, averaged over the last 0.2 s
// before the outlet opens: within 1 %), then that the bed discharges through the open outlet.
#include <gtest/gtest.h>

#include <cmath>

#include "silodem/run/simulation.hpp"
#include "silodem/scene/parse.hpp"

namespace silodem {
namespace {

TEST(SiloFill, ShortVersionSettlesOnItsWallsThenDischarges) {
  scene::Scene s = scene::parseSceneFile(SILODEM_SOURCE_DIR "/jobs/silo-fill.toml");
  ASSERT_EQ(s.stages.size(), 4u);
  s.output.file.clear();
  auto& lattice = std::get<scene::LatticeFill>(std::get<scene::CreateAction>(s.stages[0].action).what);
  lattice.box.max.z() = 0.12 + 6.05 * lattice.spacing;  // 6 layers
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  auto& w = sim.world();
  ASSERT_EQ(w.store.size(), 30u * 15u * 6u);
  double mass = 0;
  for (std::size_t i = 0; i < w.store.size(); ++i) mass += w.store.mass(i);
  const double weight = mass * 9.81;

  const double dt = s.simulation.dt;
  const std::int64_t fillSteps = std::llround(0.6 / dt), windowSteps = std::llround(0.2 / dt);
  double peak = 0, wallLoad = 0;
  for (std::int64_t n = 0; n < fillSteps; ++n) {
    sim.advanceSteps(1);
    peak = std::max(peak, w.kineticEnergy());
    if (n >= fillSteps - windowSteps) {
      double vertical = 0;
      for (const auto& f : w.wallForces()) vertical += f.z();
      wallLoad += vertical / windowSteps;
    }
  }
  EXPECT_EQ(w.store.size(), 2700u) << "no bead may leave the closed silo";
  EXPECT_LT(w.kineticEnergy(), 1e-4 * peak) << "the bed must have settled";
  // The particles push the walls down: the summed vertical wall force is minus the weight.
  EXPECT_NEAR(-wallLoad / weight, 1.0, 0.01);

  // Open the outlet: the bed drains and leaving beads are counted.
  sim.executeStage(2);
  sim.advanceSteps(std::llround(0.15 / dt));
  sim.advanceSteps(std::llround(0.05 / dt));
  EXPECT_GT(w.removedCount, 100);
  EXPECT_EQ(static_cast<std::int64_t>(w.store.size()) + w.removedCount, 2700);
}

}  // namespace
}  // namespace silodem
