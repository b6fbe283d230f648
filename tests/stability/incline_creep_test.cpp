// A sphere (R = 10 mm) at rest on an incline of θ = 10° for 1e6 steps (10 s at dt = 1e-5 s), held by
// Coulomb friction (μ = 0.5) with its rolling blocked by rolling resistance (μr = 0.3).
//
// Closed form: holding it takes a tangential force m g sin θ at the contact, within the Coulomb cap
// μ m g cos θ since tan θ = 0.18 < μ, so the Cundall spring settles at ζs = m g sin θ / kt and is
// never cut back (no slip builds up); that force's torque R m g sin θ is within the rolling capacity
// μr R m g cos θ since tan θ < μr, so the spin is stopped every step. The sphere has an exact
// equilibrium, reached once the damped tangential and normal oscillations have died out (0.1 s is
// some 50 e-foldings of each). "Stable" (no creep): after that, the displacement along the slope over
// 1e6 steps divided by 1e6 is below 1e-9 m per step (the requested bound) and in total below 1e-9 m
// (held, the sphere moves by rounding only); the settled spring carries the load: kt |ζ| = m g sin θ
// within 1e-6. About 0.4 s.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

constexpr double g = 9.81, R = 0.01, density = 2500, E = 1e8, nu = 0.2;
constexpr double mu = 0.5, muRolling = 0.3, thetaDegrees = 10.0;
constexpr double dt = 1e-5;
const double mass = density * 4.0 / 3.0 * std::numbers::pi * R * R * R;
const double kt = 2.0 / 7.0 * mass * 4 * std::numbers::pi * std::numbers::pi / (1e-3 * 1e-3);  // 1 ms stick period
const double gammaT = 0.1 * 2 * std::sqrt(kt * 2.0 / 7.0 * mass);                              // 0.1 of critical
constexpr double gammaN = 5000;  // hkk: damping ratio about 0.25 at the resting overlap

TEST(InclineCreep, HeldSphereDoesNotCreepOverAMillionSteps) {
  const auto started = std::chrono::steady_clock::now();
  const double theta = thetaDegrees * std::numbers::pi / 180;
  ASSERT_LT(std::tan(theta), mu);
  ASSERT_LT(std::tan(theta), muRolling);
  auto s = testing::emptyScene(dt, Vec3(-1, -1, -1), Vec3(1, 1, 1), Vec3(0, 0, -g));
  const int ball = testing::addMaterial(s, "ball", density, E, nu);
  const int rigid = testing::addMaterial(s, "rigid", 7800, 1e20, 0.3);
  auto& c = testing::addContact(s, ball, rigid, scene::NormalLaw::Hkk, gammaN);
  testing::addFriction(c, kt, gammaT, mu);
  c.rollingFriction = muRolling;
  // The plane through the origin tilted by θ about y; downhill is `along`.
  const Vec3 along(std::cos(theta), 0, -std::sin(theta)), across(0, 1, 0), normal(std::sin(theta), 0, std::cos(theta));
  const double L = 0.5;
  testing::addWall(s, "incline", rigid,
                   {-L * along - across, L * along - across, L * along + across, -L * along + across});
  // Released at rest at the Hertz overlap that carries m g cos θ: ξ = (m g cos θ / kn)^{2/3}.
  const double kn = 4.0 / 3.0 / ((1 - nu * nu) / E + (1 - 0.3 * 0.3) / 1e20) * std::sqrt(R);
  const double overlap = std::pow(mass * g * std::cos(theta) / kn, 2.0 / 3.0);
  const Vec3 start = (R - overlap) * normal;
  testing::addParticles(s, {testing::particle(start, Vec3::Zero(), R, ball)});
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  EXPECT_STREQ(sim.lawName(), "hkk+cundall+rolling");
  sim.executeStage(0);
  const auto& st = sim.world().store;

  sim.advanceSteps(10000);  // 0.1 s: the spring takes up the load
  const double x1 = (st.position[0] - start).dot(along);
  const double springStretch = mass * g * std::sin(theta) / kt;
  ASSERT_EQ(sim.world().wallContacts.spring.size(), 1u);
  EXPECT_NEAR(sim.world().wallContacts.spring[0].norm() / springStretch, 1.0, 1e-6) << "ζs = m g sin θ / kt";

  const std::int64_t steps = 1000000;
  sim.advanceSteps(steps);
  ASSERT_EQ(sim.world().step, 10000 + steps);
  ASSERT_TRUE(st.position[0].allFinite());
  const double x2 = (st.position[0] - start).dot(along);
  const double creep = std::abs(x2 - x1);
  EXPECT_LT(creep / static_cast<double>(steps), 1e-9) << "m per step";
  EXPECT_LT(creep, 1e-9) << "m in all";
  EXPECT_LT(std::abs(st.velocity[0].dot(along)), 1e-9);
  EXPECT_LT(st.angularVelocity[0].norm() * R, 1e-9);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::printf(
      "[ measured ] spring %.9f of zeta_s; offset from the release %.4g m; creep %.3g m over 1e6 steps "
      "(%.3g m per step); %.1f s\n",
      sim.world().wallContacts.spring[0].norm() / springStretch, x1, creep, creep / static_cast<double>(steps),
      seconds);
}

}  // namespace
}  // namespace silodem
