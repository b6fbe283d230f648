// Walls that move, against closed forms: a floor pulled sideways under a sphere (sliding, then rolling at
// 2V/7), a floor oscillating vertically (the sphere takes off where the floor's downward acceleration
// reaches g), and a servo piston holding its force on a column of spheres.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

using scene::NormalLaw;
using scene::WallMotion;

constexpr double g = 9.81;
constexpr double radius = 0.01, density = 2500;
const double mass = density * 4.0 / 3.0 * M_PI * radius * radius * radius;
constexpr double E = 1e8, nu = 0.2;

// hkk's γn for about half the critical damping of a sphere resting on the floor (ζ = γn √ξ / (2 √(k m)),
// k = 1.5 kn √ξ at the static overlap ξ): the contact follows the floor quasi-statically.
constexpr double criticalDamping = 1e4;

double staticOverlap(double load) {
  const double kn = 4.0 / 3.0 * E / (1 - nu * nu) * std::sqrt(radius);
  return std::pow(load / kn, 2.0 / 3.0);
}

// A sphere resting on a wide floor (its centre at the static overlap).
scene::Scene sphereOnFloor(double dt, double mu, double damping) {
  auto s = testing::emptyScene(dt, Vec3(-1, -1, -0.5), Vec3(1, 1, 0.5), Vec3(0, 0, -g));
  const int ball = testing::addMaterial(s, "ball", density, E, nu);
  const int rigid = testing::addMaterial(s, "rigid", 7800, 1e20, 0.3);
  auto& c = testing::addContact(s, ball, rigid, NormalLaw::Hkk, damping);
  if (mu > 0) {
    const double kt = 2.0 / 7.0 * 0.0104720 * M_PI * M_PI / (1e-3 * 1e-3);  // a stick period of 1 ms
    testing::addFriction(c, kt, 0.1 * 2 * std::sqrt(kt * 2.0 / 7.0 * mass), mu);
  }
  testing::addWall(s, "floor", rigid, {{-0.9, -0.9, 0}, {0.9, -0.9, 0}, {0.9, 0.9, 0}, {-0.9, 0.9, 0}});
  testing::addParticles(s, {testing::particle(Vec3(0, 0, radius - staticOverlap(mass * g)), Vec3::Zero(), radius, ball)});
  return s;
}

WallMotion motionOf(const std::vector<int>& walls, WallMotion::Kind kind, double start) {
  WallMotion m;
  m.walls = walls;
  m.kind = kind;
  m.start = start;
  m.duration = std::numeric_limits<double>::infinity();
  return m;
}

// The floor starts moving at V along x: the sphere slides, friction μ m g accelerates it at μ g (and
// spins it) until its contact point moves with the floor, at t = 2V/(7 μ g); then it rolls at 2V/7
// (relative to the ground) for ever. Tolerances: t and 2V/7 within 1 %.
TEST(MovingFloor, SphereOnAFloorPulledSidewaysRollsAtTwoSeventhsOfItsSpeed) {
  const double V = 0.5, mu = 0.3, dt = 1e-5, start = 0.01;
  auto s = sphereOnFloor(dt, mu, 0.5);
  auto m = motionOf({0}, WallMotion::Kind::Translation, start);
  m.velocity = TimeTable<Vec3>::constant(Vec3(V, 0, 0));
  m.fastestPoint = V;
  s.motions.push_back(m);
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  const auto& st = sim.world().store;
  const double rollsAfter = 2 * V / (7 * mu * g);
  double slipEnd = -1, accelerationEarly = 0;
  const int steps = static_cast<int>((start + 3 * rollsAfter) / dt);
  for (int n = 0; n < steps; ++n) {
    sim.advanceSteps(1);
    const double t = sim.world().time() - start;
    if (std::abs(t - 0.5 * rollsAfter) < 0.5 * dt) accelerationEarly = st.velocity[0].x() / t;
    const double slip = V - (st.velocity[0].x() - st.angularVelocity[0].y() * radius);  // floor minus contact point
    if (t > 0 && slipEnd < 0 && slip < 1e-3 * V) slipEnd = t;
  }
  EXPECT_NEAR(accelerationEarly / (mu * g), 1.0, 0.01);
  EXPECT_NEAR(slipEnd / rollsAfter, 1.0, 0.01);
  EXPECT_NEAR(st.velocity[0].x() / (2.0 / 7.0 * V), 1.0, 0.01);
  EXPECT_NEAR(sim.world().walls[0].centroid().x(), V * (sim.world().time() - start), 1e-12);
}

// A floor oscillating vertically, z = A (sin(2π f τ + φ) − sin φ) with φ = −90° (starting at rest at its
// lowest point): the sphere stays while the floor's downward acceleration A (2πf)² sin(2πfτ + φ) stays
// below g, and leaves at the phase ψ = 2πfτ + φ = asin(g / (A (2πf)²)) where it first reaches g.
// Γ = A (2πf)²/g: 0.8 stays in contact over 5 periods; 2.0 takes off at ψ = 30° (within 2 %).
int stepOfTakeoff(double gamma, double f, double periods, double* phaseAtTakeoff) {
  const double dt = 1e-5, omega = 2 * M_PI * f, start = 0.02;
  auto s = sphereOnFloor(dt, 0.0, criticalDamping);
  auto m = motionOf({0}, WallMotion::Kind::Oscillation, start);
  m.amplitude = Vec3(0, 0, gamma * g / (omega * omega));
  m.frequency = f;
  m.phase = -M_PI / 2;
  m.fastestPoint = m.amplitude.norm() * omega;
  s.motions.push_back(m);
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  const int steps = static_cast<int>((start + periods / f) / dt);
  for (int n = 0; n < steps; ++n) {
    sim.advanceSteps(1);
    if (!(sim.world().wallForces()[0].z() < 0.0)) {  // the floor carries nothing
      *phaseAtTakeoff = omega * (sim.world().time() - start) - M_PI / 2;
      return n;
    }
  }
  return -1;
}

TEST(OscillatingFloor, SphereStaysBelowOneGAndTakesOffWhereTheFloorFallsFasterThanG) {
  double phase = 0;
  EXPECT_EQ(stepOfTakeoff(0.8, 5.0, 5.0, &phase), -1) << "at Γ = 0.8 the sphere left the floor at phase " << phase;
  ASSERT_GE(stepOfTakeoff(2.0, 5.0, 1.0, &phase), 0) << "at Γ = 2 the sphere never left the floor";
  EXPECT_NEAR(phase / std::asin(1.0 / 2.0), 1.0, 0.02) << "takeoff phase " << phase * 180 / M_PI << "°";
}

// A servo piston pressing down with F on a column of 5 frictionless spheres in a frictionless box just
// wider than a sphere: at rest, the piston carries F and the floor F plus the weight. With gain k_s, the
// load approaches F like exp(−t k_s K) (K the column's stiffness, lower at small loads); the settling
// time stated: from 0.6 s on it stays within 1 % of F and the floor's load within 1 % of F + W.
TEST(ServoPiston, HoldsItsTargetForceOnAColumn) {
  const double dt = 1e-5, F = 2.0, side = 2.02 * radius, count = 5;
  auto s = testing::emptyScene(dt, Vec3(-0.05, -0.05, -0.01), Vec3(0.05, 0.05, 0.2), Vec3(0, 0, -g));
  const int ball = testing::addMaterial(s, "ball", density, E, nu);
  const int rigid = testing::addMaterial(s, "rigid", 7800, 1e20, 0.3);
  testing::addContact(s, ball, ball, NormalLaw::Hkk, criticalDamping);
  testing::addContact(s, ball, rigid, NormalLaw::Hkk, criticalDamping);
  const double h = 0.1005;  // 0.6 mm above the settled column
  testing::addBox(s, rigid, Vec3(-side / 2, -side / 2, 0), Vec3(side / 2, side / 2, h));  // walls 0-5, z1 the piston
  std::vector<scene::ParticleInit> column;
  for (int k = 0; k < count; ++k)
    column.push_back(testing::particle(Vec3(0, 0, radius * (1 + 2.02 * k)), Vec3::Zero(), radius, ball));
  testing::addParticles(s, column);
  auto m = motionOf({5}, WallMotion::Kind::Servo, 0.0);
  m.direction = Vec3(0, 0, -1);
  m.targetForce = TimeTable<double>::constant(F);
  // Stable while gain × c < 1 for the contact damping c = γn √ξ ≈ 50 kg/s (the piston's own speed enters
  // the damping force: above it the speed flips sign each step) and gain × K dt < 2.
  m.gain = 0.002;     // m/s per N: a time constant 1/(gain K) ≈ 0.05 s for the column's K ≈ 1e4 N/m
  m.maxSpeed = 0.01;  // m/s
  m.fastestPoint = m.maxSpeed;
  s.motions.push_back(m);
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  const double weight = count * mass * g;
  double worstPiston = 0, worstFloor = 0;
  for (int n = 0; n < static_cast<int>(0.8 / dt); ++n) {
    sim.advanceSteps(1);
    const auto forces = sim.world().wallForces();
    if (sim.world().time() < 0.6) continue;
    worstPiston = std::max(worstPiston, std::abs(forces[5].z() - F) / F);
    worstFloor = std::max(worstFloor, std::abs(-forces[4].z() - (F + weight)) / (F + weight));
  }
  EXPECT_LT(worstPiston, 0.01);
  EXPECT_LT(worstFloor, 0.01);
}

// A wall's place is a pure function of time: a quad turned about z at an angular velocity rising
// linearly from 0 to 4 rad/s over 0.1 s (a table), ω = 40 t, stands at θ = ∫ω = 20 t² for t <= 0.1 s,
// then θ(0.1) + 4 (t − 0.1); its points move at ω(t − dt/2) × (x − p).
// Tolerances: vertices to 1e-12 m, velocities to 1e-12 m/s.
TEST(RotatingWall, StandsAtTheIntegratedAngleAndMovesAtOmegaCrossR) {
  const double dt = 1e-4;
  auto s = testing::emptyScene(dt, Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const int rigid = testing::addMaterial(s, "rigid", 7800, 1e9, 0.3);
  const Vec3 pivot(0.1, 0.0, 0.0);
  testing::addWall(s, "paddle", rigid, {{0.1, 0, 0}, {0.3, 0, 0}, {0.3, 0, 0.1}, {0.1, 0, 0.1}});
  auto m = motionOf({0}, WallMotion::Kind::Rotation, 0.0);
  m.axis = Vec3::UnitZ();
  m.point = pivot;
  m.angularVelocity = {{0.0, 0.1}, {0.0, 4.0}};
  m.fastestPoint = 4.0 * 0.2;
  s.motions.push_back(m);
  parallel::Context context;
  run::Simulation sim(s, context);
  for (const int steps : {500, 1500}) {  // t = 0.05 s on the ramp, then t = 0.2 s beyond it
    sim.advanceSteps(steps - sim.world().step);
    const double t = sim.world().time(), middle = t - 0.5 * dt;
    const double angle = t <= 0.1 ? 20 * t * t : 0.2 + 4 * (t - 0.1);
    const double omega = middle <= 0.1 ? 40 * middle : 4.0;
    const Vec3 corner = sim.world().walls[0].vertices()[2];
    const Vec3 expected = pivot + Vec3(0.2 * std::cos(angle), 0.2 * std::sin(angle), 0.1);
    EXPECT_LT((corner - expected).norm(), 1e-12) << "t = " << t;
    const Vec3 velocity = sim.world().motions.velocities()[0].at(corner);
    EXPECT_LT((velocity - Vec3(0, 0, omega).cross(corner - pivot)).norm(), 1e-12) << "t = " << t;
  }
}

}  // namespace
}  // namespace silodem
