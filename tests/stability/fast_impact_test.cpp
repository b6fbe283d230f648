// Fast impacts at 20 m/s: a sphere (R = 10 mm, 2500 kg/m³) onto a rigid wall, and two such spheres
// head-on, each at 20 m/s (closing speed v = 40 m/s). The stiffness is chosen for a largest overlap
// of 10 % of R: linear kn = m* v² / (0.1 R)² (from ξmax = v/ω0, ω0 = √(kn/m*)); Hertz
// E* = 15 m* v² / (16 √R* (0.1 R)^{5/2}) (from ξmax = (15 m* v² / (16 E* √R*))^{2/5}). Wall: m* = m,
// R* = R; pair: m* = m/2, R* = R/2. dt = t_c/100 (linear t_c = π/ω; Hertz t_c = 2.868 (m*²/(R* E*² v))^{1/5}).
//
// "Stable": no tunnelling (the centre never crosses the wall's plane and leaves on the active side; the
// spheres never pass each other and leave apart), the largest overlap and the restitution e (separating
// over closing speed) as the closed forms say, within 1 % (leapfrog at t_c/100: ~1e-4 when elastic,
// (π/100)²/8 from sampling the peak at whole steps; ~3e-3 with the dashpot, which sees the half-step
// velocity, an O(dt) lag).
// Closed forms: undamped linear ξmax = v/ω0, e = 1; Hertz (elastic) e = 1. Damped linear (γn = 2 m* β,
// β = 0.1 ω0, ω = √(ω0² - β²)): ξ(t) = (v/ω) e^{-βt} sin ωt peaks at ξmax = (v/ω0) exp(-(β/ω) atan(ω/β));
// the law F = max(0, kn ξ + γn ξ̇) lets go when the force reaches 0, at ω t = π - 2 atan(β/ω), where
// ξ̇ = -v e^{-βt}, so e = exp(-(β/ω)(π - 2 atan(β/ω))). (exp(-βπ/ω) is the value for a dashpot that
// may pull, which this law does not; the two differ by 2 % here.)
// About 0.01 s in all.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

using scene::NormalLaw;

constexpr double R = 0.01, density = 2500, nu = 0.3, speed = 20.0, rigidE = 1e20, rigidNu = 0.3;
constexpr double target = 0.1 * R;  // the largest overlap the stiffness is chosen for
const double mass = density * 4.0 / 3.0 * std::numbers::pi * R * R * R;

struct Impact {
  double maxOverlap = 0, restitution = 0;
  bool tunnelled = false, separated = false;
};

// `wall`: one sphere falling onto the floor z = 0 at `speed`; otherwise two spheres on the x axis.
Impact measure(const scene::Scene& s, bool wall) {
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.executeStage(0);
  const auto& st = sim.world().store;
  Impact r;
  bool touched = false;
  for (int n = 0; n < 10000 && !r.separated; ++n) {
    sim.advanceSteps(1);
    double overlap;
    if (wall) {
      overlap = R - st.position[0].z();
      r.tunnelled |= !(st.position[0].z() > 0);  // the centre behind the wall's plane: no contact any more
    } else {
      const std::size_t a = st.id[0] == 0 ? 0 : 1, b = 1 - a;
      const double gap = st.position[b].x() - st.position[a].x();
      overlap = 2 * R - gap;
      r.tunnelled |= !(gap > 0);
    }
    r.maxOverlap = std::max(r.maxOverlap, overlap);
    touched |= overlap > 0;
    r.separated = touched && overlap <= 0;
  }
  if (wall) {
    r.restitution = st.velocity[0].z() / speed;
  } else {
    const std::size_t a = st.id[0] == 0 ? 0 : 1, b = 1 - a;
    r.restitution = (st.velocity[b].x() - st.velocity[a].x()) / (2 * speed);
  }
  return r;
}

// Particle material first; for the wall case a rigid floor material as well.
scene::Scene impactScene(bool wall, NormalLaw law, double youngs, double kn, double damping, double dt) {
  auto s = testing::emptyScene(dt, Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const int ball = testing::addMaterial(s, "ball", density, youngs, nu);
  const double gap = 1e-9;
  if (wall) {
    const int rigid = testing::addMaterial(s, "rigid", 7800, rigidE, rigidNu);
    testing::addContact(s, ball, rigid, law, damping).normalStiffness = kn;
    testing::addWall(s, "floor", rigid, {{-0.5, -0.5, 0}, {0.5, -0.5, 0}, {0.5, 0.5, 0}, {-0.5, 0.5, 0}});
    testing::addParticles(s, {testing::particle(Vec3(0, 0, R + gap), Vec3(0, 0, -speed), R, ball)});
  } else {
    testing::addContact(s, ball, ball, law, damping).normalStiffness = kn;
    testing::addParticles(s, {testing::particle(Vec3(-R - gap, 0, 0), Vec3(speed, 0, 0), R, ball),
                              testing::particle(Vec3(R + gap, 0, 0), Vec3(-speed, 0, 0), R, ball)});
  }
  return s;
}

void expectNoTunnelling(const Impact& r) {
  EXPECT_FALSE(r.tunnelled);
  EXPECT_TRUE(r.separated) << "the bodies must come apart on the side they came from";
  EXPECT_GT(r.restitution, 0.0) << "and move apart";
}

void linearImpact(bool wall) {
  const double mStar = wall ? mass : mass / 2, v = wall ? speed : 2 * speed;
  const double kn = mStar * v * v / (target * target);
  const double omega0 = std::sqrt(kn / mStar);
  {
    SCOPED_TRACE("undamped");
    const auto r = measure(impactScene(wall, NormalLaw::Linear, 1e7, kn, 0.0, std::numbers::pi / omega0 / 100), wall);
    expectNoTunnelling(r);
    EXPECT_NEAR(r.maxOverlap / (v / omega0), 1.0, 0.01);
    EXPECT_NEAR(r.restitution, 1.0, 0.01);
    std::printf("[ measured ] linear %s undamped: overlap %.6f of v/w0 (%.4f R), e = %.6f\n", wall ? "wall" : "pair",
                r.maxOverlap / (v / omega0), r.maxOverlap / R, r.restitution);
  }
  {
    SCOPED_TRACE("damped");
    const double beta = 0.1 * omega0, omega = std::sqrt(omega0 * omega0 - beta * beta);
    const double peak = v / omega0 * std::exp(-beta / omega * std::atan(omega / beta));
    const double e = std::exp(-beta / omega * (std::numbers::pi - 2 * std::atan(beta / omega)));
    const double dt = std::numbers::pi / omega / 100;
    const auto r = measure(impactScene(wall, NormalLaw::Linear, 1e7, kn, 2 * mStar * beta, dt), wall);
    expectNoTunnelling(r);
    EXPECT_NEAR(r.maxOverlap / peak, 1.0, 0.01);
    EXPECT_NEAR(r.restitution / e, 1.0, 0.01);
    std::printf(
        "[ measured ] linear %s damped: overlap %.6f of closed form, e = %.6f (closed form %.6f; "
        "exp(-beta pi/omega) = %.6f)\n",
        wall ? "wall" : "pair", r.maxOverlap / peak, r.restitution, e, std::exp(-beta * std::numbers::pi / omega));
  }
}

void hertzImpact(bool wall) {
  const double mStar = wall ? mass : mass / 2, rStar = wall ? R : R / 2, v = wall ? speed : 2 * speed;
  const double wanted = 15 * mStar * v * v / (16 * std::sqrt(rStar) * std::pow(target, 2.5));
  // E* of the pair of materials: 1/E* = Σ (1 - ν²)/E; solve for the ball's E.
  const double rigidTerm = (1 - rigidNu * rigidNu) / rigidE;
  const double youngs = wall ? (1 - nu * nu) / (1 / wanted - rigidTerm) : 2 * (1 - nu * nu) * wanted;
  const double eStar = wall ? 1 / ((1 - nu * nu) / youngs + rigidTerm) : youngs / (2 * (1 - nu * nu));
  const double peak = std::pow(15 * mStar * v * v / (16 * eStar * std::sqrt(rStar)), 0.4);
  const double tc = 2.868 * std::pow(mStar * mStar / (rStar * eStar * eStar * v), 0.2);
  const auto r = measure(impactScene(wall, NormalLaw::Hertz, youngs, 0.0, 0.0, tc / 100), wall);
  expectNoTunnelling(r);
  EXPECT_NEAR(r.maxOverlap / peak, 1.0, 0.01);
  EXPECT_NEAR(r.restitution, 1.0, 0.01);
  std::printf("[ measured ] hertz %s: overlap %.6f of closed form (%.4f R), e = %.6f\n", wall ? "wall" : "pair",
              r.maxOverlap / peak, r.maxOverlap / R, r.restitution);
}

TEST(FastImpact, LinearSphereOnAWall) { linearImpact(true); }
TEST(FastImpact, LinearSpheresHeadOn) { linearImpact(false); }
TEST(FastImpact, HertzSphereOnAWall) { hertzImpact(true); }
TEST(FastImpact, HertzSpheresHeadOn) { hertzImpact(false); }

}  // namespace
}  // namespace silodem
