// run = { until_settled = E, max_time = T }: the stage ends at the first check (every 100 steps, the
// chunk) where the kinetic energy per particle is below E, and no earlier; with the threshold not
// reached it runs the full T and warns; while a source is still pouring it does not end. Steps and
// energies are compared exactly: the runs are deterministic, and the threshold sits between the energy
// at two checks.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

constexpr double kDt = 1e-5;

scene::RunAction settledRun(double energy, double maxTime) {
  scene::RunAction r;
  r.duration = maxTime;
  r.settledEnergy = energy;
  return r;
}

void addStage(scene::Scene& s, decltype(scene::Stage::action) action) {
  scene::Stage stage;
  stage.action = std::move(action);
  s.stages.push_back(std::move(stage));
}

// Four spheres (radius 2 mm) dropped from gaps of 3-6 mm onto a floor, linear contact with damping
// (restitution about 0.4 against the wall): they bounce a few times and come to rest within 0.2 s.
scene::Scene dropScene(const scene::RunAction& run) {
  const double R = 0.002;
  auto s = testing::emptyScene(kDt, Vec3(-0.05, -0.05, -0.01), Vec3(0.05, 0.05, 0.05), Vec3(0, 0, -9.81));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  const double mass = 2500 * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  auto& c = testing::addContact(s, m, m, scene::NormalLaw::Linear, 2 * 0.358 * std::sqrt(1000.0 * mass / 2));
  c.normalStiffness = 1000.0;
  testing::addWall(s, "floor", m, {{-0.05, -0.05, 0}, {0.05, -0.05, 0}, {0.05, 0.05, 0}, {-0.05, 0.05, 0}});
  std::vector<scene::ParticleInit> ps;
  const double gaps[] = {0.003, 0.005, 0.004, 0.006};
  for (int i = 0; i < 4; ++i)
    ps.push_back(testing::particle(Vec3(-0.015 + 0.01 * i, 0, R + gaps[i]), Vec3::Zero(), R, m));
  testing::addParticles(s, ps);
  addStage(s, run);
  return s;
}

double energyPerParticle(const run::Simulation& sim) {
  return sim.globalKineticEnergy() / static_cast<double>(sim.globalParticleCount());
}

constexpr double kThreshold = 1e-12;  // J per particle: reached after the bouncing, during the ring-down

TEST(SettledRun, EndsAtTheFirstCheckBelowTheThreshold) {
  const auto s = dropScene(settledRun(kThreshold, 5.0));
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  ::testing::internal::CaptureStdout();
  sim.executeStage(1);
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::int64_t end = sim.world().step;
  EXPECT_LT(end, std::llround(5.0 / kDt)) << "ended before max_time";
  EXPECT_GT(end, std::llround(0.05 / kDt)) << "not before the spheres have landed";
  EXPECT_EQ(end % 100, 0) << "checks are at whole chunks of 100 steps";
  const double atEnd = energyPerParticle(sim);
  EXPECT_LT(atEnd, kThreshold);
  EXPECT_NE(out.find("stage 2: settled at t = "), std::string::npos) << out;
  EXPECT_EQ(sim.world().store.owned, 4u);

  // The same run without the threshold, stopped at the previous check: still above it there; and 100
  // steps on, at the same state as the settled run (so the check above was made at `end`).
  const auto plain = dropScene(settledRun(0.0, static_cast<double>(end - 100) * kDt));
  run::Simulation again(plain, context, {.quiet = true});
  again.executeStage(0);
  again.executeStage(1);
  ASSERT_EQ(again.world().step, end - 100);
  EXPECT_GE(energyPerParticle(again), kThreshold) << "the check 100 steps earlier must not have ended the stage";
  again.advanceSteps(100);
  EXPECT_EQ(energyPerParticle(again), atEnd);
}

TEST(SettledRun, RunsTheFullTimeAndWarnsWhenNotSettled) {
  // The spheres are still falling at max_time = 0.02 s (they land after 0.025-0.035 s).
  const auto s = dropScene(settledRun(1e-30, 0.02));
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  sim.executeStage(1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(sim.world().step, 2000);
  EXPECT_NE(err.find("silodem: warning: stage 2: not settled after max_time = 0.02 s"), std::string::npos) << err;
}

// No gravity, particles poured at rest: the kinetic energy is 0 throughout, yet the stage may end only
// once the source is done. One particle per 0.01 s, three in all: the third is poured at step 2000,
// after that step's check, so the stage ends at the next check, step 2100. With a source that is never
// done the stage runs to max_time.
TEST(SettledRun, WaitsForTheSourcesToFinish) {
  for (const std::int64_t count : {3, 1000}) {
    auto s = testing::emptyScene(kDt, Vec3(-0.05, -0.05, -0.05), Vec3(0.05, 0.05, 0.05));
    const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
    testing::addContact(s, m, m, scene::NormalLaw::Linear).normalStiffness = 1000.0;
    scene::SourceAction a;
    a.region = {Vec3(-0.04, -0.04, -0.04), Vec3(0.04, 0.04, 0.04)};
    a.rate = 100.0;
    a.count = count;
    a.radius.min = a.radius.max = 0.002;
    a.interval = 0.01;
    addStage(s, a);
    addStage(s, settledRun(1e-20, 0.05));
    parallel::Context context;
    run::Simulation sim(s, context, {.quiet = true});
    sim.executeStage(0);
    sim.executeStage(1);
    EXPECT_EQ(sim.world().step, count == 3 ? 2100 : 5000) << "count " << count;
    EXPECT_EQ(sim.world().store.owned, count == 3 ? 3u : 5u) << "count " << count;
    EXPECT_EQ(sim.globalKineticEnergy(), 0.0);
  }
}

}  // namespace
}  // namespace silodem
