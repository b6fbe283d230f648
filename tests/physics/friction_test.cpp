// Frictional motion against closed forms (../shared/reference/validation.md): sliding to rolling on a
// plane (MFIX verification DEM04) and a sphere on an incline.
#include <gtest/gtest.h>

#include <cmath>

#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

using scene::NormalLaw;

constexpr double g = 9.81;
constexpr double radius = 0.01, density = 2500;
const double mass = density * 4.0 / 3.0 * M_PI * radius * radius * radius;

// kt for a stick period of 1 ms; γt at a tenth of critical, to calm the spring's oscillation in rolling.
constexpr double kt = 2.0 / 7.0 * 0.0104720 * M_PI * M_PI / (1e-3 * 1e-3);
const double gammaT = 0.1 * 2 * std::sqrt(kt * 2.0 / 7.0 * mass);

// Hertz overlap that carries load f on a plane: f = kn ξ^{3/2}.
double staticOverlap(double E, double nu, double load) {
  const double kn = 4.0 / 3.0 * E / (1 - nu * nu) * std::sqrt(radius);
  return std::pow(load / kn, 2.0 / 3.0);
}

scene::Scene onPlane(double mu, double tiltDegrees, const Vec3& v0, double dt) {
  const double theta = tiltDegrees * M_PI / 180;
  auto s = testing::emptyScene(dt, Vec3(-3, -1, -3), Vec3(3, 1, 3), Vec3(0, 0, -g));
  const double E = 1e8, nu = 0.2;
  const int m = testing::addMaterial(s, "ball", density, E, nu);
  const int rigid = testing::addMaterial(s, "rigid", 7800, 1e20, 0.3);
  auto& c = testing::addContact(s, m, rigid, NormalLaw::Hkk, 0.5);  // some normal damping, e stays near 1
  testing::addFriction(c, kt, gammaT, mu);
  // A plane through the origin rotated by θ about y: downhill is +x' (x' = (cos θ, 0, -sin θ)).
  const Vec3 along(std::cos(theta), 0, -std::sin(theta)), across(0, 1, 0), normal(std::sin(theta), 0, std::cos(theta));
  const double L = 2.5;
  testing::addWall(s, "plane", rigid,
                   {-L * along - across, L * along - across, L * along + across, -L * along + across});
  const double overlap = staticOverlap(E, nu, mass * g * std::cos(theta));
  testing::addParticles(s, {testing::particle((radius - overlap) * normal - 2.0 * along, v0, radius, m)});
  return s;
}

// A sphere launched at u0 without spin slides with deceleration μg until t_s = 2 u0/(7 μ g), then rolls at
// 5/7 u0 with no creep. Tolerances: t_s within 1 %, rolling speed within 1 %, creep below 1e-4 u0 over 0.2 s.
TEST(SlidingToRolling, SlipEndsAtTsThenRollsAtFiveSevenths) {
  const double u0 = 1.0, mu = 0.3, dt = 1e-5;
  parallel::Context context;
  run::Simulation sim(onPlane(mu, 0.0, Vec3(u0, 0, 0), dt), context);
  sim.executeStage(0);
  auto& st = sim.world().store;
  const double ts = 2 * u0 / (7 * mu * g);
  double slipEnd = -1;
  for (int n = 0; n < 30000; ++n) {
    sim.advanceSteps(1);
    const double slip = st.velocity[0].x() - st.angularVelocity[0].y() * radius;  // contact point speed
    if (slipEnd < 0 && slip < 1e-3 * u0) slipEnd = sim.world().time();
  }
  EXPECT_NEAR(slipEnd / ts, 1.0, 0.01);
  const double rolling = st.velocity[0].x();
  EXPECT_NEAR(rolling / (5.0 / 7.0 * u0), 1.0, 0.01);
  sim.advanceSteps(20000);
  EXPECT_LT(std::abs(st.velocity[0].x() - rolling), 1e-4 * u0) << "the rolling sphere must not creep";
}

struct InclineCase {
  double mu;
  double acceleration;        // m/s²
  double angularTimesRadius;  // m/s², α R
};

// θ = 30°: μ = 0.2 rolls (tan θ ≤ 3.5 μ) at a = 5/7 g sin θ = 3.504; μ = 0.1 slides at
// a = g (sin θ − μ cos θ) = 4.055 with α R = 2.5 μ g cos θ = 2.124. Within 1 %.
TEST(Incline, RollsBelowAndSlidesAboveTheFrictionLimit) {
  for (const InclineCase c : {InclineCase{0.2, 3.504, 3.504}, InclineCase{0.1, 4.055, 2.124}}) {
    SCOPED_TRACE(c.mu);
    parallel::Context context;
    run::Simulation sim(onPlane(c.mu, 30.0, Vec3::Zero(), 1e-5), context);
    sim.executeStage(0);
    auto& st = sim.world().store;
    const Vec3 along(std::cos(M_PI / 6), 0, -std::sin(M_PI / 6));
    sim.advanceSteps(5000);
    const double v1 = st.velocity[0].dot(along), w1 = st.angularVelocity[0].y() * radius;
    sim.advanceSteps(20000);
    const double v2 = st.velocity[0].dot(along), w2 = st.angularVelocity[0].y() * radius;
    EXPECT_NEAR((v2 - v1) / 0.2 / c.acceleration, 1.0, 0.01);
    EXPECT_NEAR((w2 - w1) / 0.2 / c.angularTimesRadius, 1.0, 0.01);
  }
}

// Rolling resistance (constant directional torque M = μr R Fn against the spin): a sphere rolling on a
// level plane slows at a = 5/7 μr g (from m a = F, I α = −F R − M, v = ω R), stops, and stays stopped;
// on an incline it stays put while tan θ <= μr and rolls at a = 5/7 g (sin θ − μr cos θ) above.
// Tolerances: 1 % on the rates (the contact's own compliance and damping), 1e-9 m/s at rest.
scene::Scene rollingOnPlane(double muRolling, double tiltDegrees, double u0) {
  auto s = onPlane(0.5, tiltDegrees, Vec3(u0, 0, 0), 1e-5);
  s.contacts[0].rollingFriction = muRolling;
  auto& list = std::get<std::vector<scene::ParticleInit>>(std::get<scene::CreateAction>(s.stages[0].action).what);
  list[0].angularVelocity = Vec3(0, u0 / radius, 0);
  const double theta = tiltDegrees * M_PI / 180;
  list[0].velocity = u0 * Vec3(std::cos(theta), 0, -std::sin(theta));
  return s;
}

TEST(RollingResistance, SlowsARollingSphereAt5Over7MuRollingG) {
  const double muRolling = 0.05, u0 = 0.5;
  parallel::Context context;
  run::Simulation sim(rollingOnPlane(muRolling, 0.0, u0), context, {.quiet = true});
  EXPECT_STREQ(sim.lawName(), "hkk+cundall+rolling");
  sim.executeStage(0);
  auto& st = sim.world().store;
  sim.advanceSteps(50000);  // 0.5 s
  const double expected = u0 - 5.0 / 7.0 * muRolling * g * 0.5;
  EXPECT_NEAR(st.velocity[0].x() / expected, 1.0, 0.01);
  EXPECT_NEAR(st.angularVelocity[0].y() * radius / st.velocity[0].x(), 1.0, 1e-3) << "it rolls, it does not slide";
  sim.advanceSteps(150000);  // stopped at 1.43 s; 0.57 s at rest
  EXPECT_LT(st.velocity[0].norm(), 1e-9);
  EXPECT_LT(st.angularVelocity[0].norm() * radius, 1e-9);
}

TEST(RollingResistance, HoldsASphereOnAnInclineBelowTanThetaEqualsMuRolling) {
  const double muRolling = 0.1;
  for (const double tanTheta : {0.8 * muRolling, 1.2 * muRolling}) {
    SCOPED_TRACE(tanTheta);
    const double theta = std::atan(tanTheta);
    parallel::Context context;
    run::Simulation sim(rollingOnPlane(muRolling, theta * 180 / M_PI, 0.0), context, {.quiet = true});
    sim.executeStage(0);
    auto& st = sim.world().store;
    // Downhill; the sphere still bounces a little along the normal on its lightly damped contact.
    const Vec3 along(std::cos(theta), 0, -std::sin(theta));
    sim.advanceSteps(10000);  // 0.1 s to take up the load
    const double x1 = st.position[0].dot(along), v1 = st.velocity[0].dot(along);
    sim.advanceSteps(10000);
    const double x2 = st.position[0].dot(along), v2 = st.velocity[0].dot(along);
    if (tanTheta < muRolling) {
      EXPECT_LT(std::abs(x2 - x1), 1e-9) << "held: no creep downhill over 0.1 s";
      EXPECT_LT(std::abs(v2), 1e-9);
    } else {
      const double a = (v2 - v1) / 0.1;
      EXPECT_NEAR(a / (5.0 / 7.0 * g * (std::sin(theta) - muRolling * std::cos(theta))), 1.0, 0.01);
    }
  }
}

// Rounding in the slip can leave a spring exactly along the contact normal. Turning it into the tangent
// plane must drop it (there is no tangential part to keep), not scale 0 by infinity.
TEST(CundallSpring, ASpringAlongTheNormalIsDroppedNotBlownUp) {
  contact::PairParams params;
  params.tangentialStiffness = 4e3;
  params.friction = 0.5;
  Vec3 spring(0.0, 0.0, 1e-12);
  const Vec3 f = contact::CundallTangential::force(params, Vec3(0, 0, 1), Vec3(Vec3::Zero()), 1.0, 1e-5, spring);
  EXPECT_TRUE(f.allFinite());
  EXPECT_TRUE(spring.allFinite());
  EXPECT_EQ(f, Vec3::Zero());
}

// Columns of spheres stacked exactly above each other fall onto a floor with friction: head-on contacts
// (the case above) happen by the hundred. Every sphere must stay in the box, with finite state.
TEST(CundallSpring, AlignedColumnsLandOnAFloorWithFriction) {
  auto s = testing::emptyScene(2.5e-5, Vec3(-0.03, -0.03, -0.05), Vec3(0.03, 0.03, 0.1), Vec3(0, 0, -g));
  const int glass = testing::addMaterial(s, "glass", 2500, 5e6, 0.25);
  auto& c = testing::addContact(s, glass, glass, NormalLaw::Hkk, 10.0);
  testing::addFriction(c, 4e3, 0.0, 0.5);
  testing::addBox(s, glass, Vec3(-0.02, -0.02, 0.0), Vec3(0.02, 0.02, 0.09));
  scene::LatticeFill lattice;
  lattice.box = {Vec3(-0.02, -0.02, 0.002), Vec3(0.02, 0.02, 0.03)};
  lattice.spacing = 0.0045;
  lattice.radius = 0.002;
  lattice.material = glass;
  scene::Stage create;
  create.action = scene::CreateAction{lattice};
  s.stages.insert(s.stages.begin(), create);
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.executeStage(0);
  const std::int64_t created = sim.globalParticleCount();
  ASSERT_EQ(created, 8 * 8 * 6);
  sim.advanceSteps(4000);  // 0.1 s: every layer has landed
  EXPECT_EQ(sim.globalParticleCount(), created);
  for (std::size_t i = 0; i < sim.world().store.owned; ++i) {
    ASSERT_TRUE(sim.world().store.position[i].allFinite()) << "particle " << sim.world().store.id[i];
    EXPECT_GT(sim.world().store.position[i].z(), 0.0) << "particle " << sim.world().store.id[i];
  }
}


// Rolling resistance between the bodies (rolling_model = "epsd", Ai et al. 2011 type C, laws.hpp). At its
// plastic limit the rolling torque is the same μr R Fn against the rolling, so on a level plane a rolling
// sphere slows at 5/7 μr g and on an incline it is held while tan θ <= μr (static: the rolling spring
// takes the load), and rolls at 5/7 g (sin θ − μr cos θ) above. Tolerances as above, the held sphere
// within 1e-7 m over 0.1 s (the rolling spring's give).
scene::Scene rollingBetweenBodies(double muRolling, double tiltDegrees, double u0) {
  auto s = rollingOnPlane(muRolling, tiltDegrees, u0);
  s.contacts[0].rollingModel = scene::RollingModel::Epsd;
  s.contacts[0].rollingDamping = 0.3;
  return s;
}

TEST(PairRollingResistance, SlowsARollingSphereAt5Over7MuRollingG) {
  const double muRolling = 0.05, u0 = 0.5;
  parallel::Context context;
  run::Simulation sim(rollingBetweenBodies(muRolling, 0.0, u0), context, {.quiet = true});
  EXPECT_STREQ(sim.lawName(), "hkk+cundall+epsd");
  sim.executeStage(0);
  auto& st = sim.world().store;
  sim.advanceSteps(50000);  // 0.5 s
  const double expected = u0 - 5.0 / 7.0 * muRolling * g * 0.5;
  EXPECT_NEAR(st.velocity[0].x() / expected, 1.0, 0.01);
  EXPECT_NEAR(st.angularVelocity[0].y() * radius / st.velocity[0].x(), 1.0, 1e-3) << "it rolls, it does not slide";
  sim.advanceSteps(150000);  // stopped at 1.43 s; 0.57 s at rest, the rolling spring's rocking damped
  EXPECT_LT(st.velocity[0].norm(), 1e-6);
}

TEST(PairRollingResistance, HoldsASphereOnAnInclineBelowTanThetaEqualsMuRolling) {
  const double muRolling = 0.1;
  for (const double tanTheta : {0.8 * muRolling, 1.2 * muRolling}) {
    SCOPED_TRACE(tanTheta);
    const double theta = std::atan(tanTheta);
    parallel::Context context;
    run::Simulation sim(rollingBetweenBodies(muRolling, theta * 180 / M_PI, 0.0), context, {.quiet = true});
    sim.executeStage(0);
    auto& st = sim.world().store;
    const Vec3 along(std::cos(theta), 0, -std::sin(theta));
    sim.advanceSteps(20000);  // 0.2 s to take up the load
    const double x1 = st.position[0].dot(along), v1 = st.velocity[0].dot(along);
    sim.advanceSteps(10000);
    const double x2 = st.position[0].dot(along), v2 = st.velocity[0].dot(along);
    if (tanTheta < muRolling) {
      EXPECT_LT(std::abs(x2 - x1), 1e-7) << "held: no creep downhill over 0.1 s";
    } else {
      const double a = (v2 - v1) / 0.1;
      EXPECT_NEAR(a / (5.0 / 7.0 * g * (std::sin(theta) - muRolling * std::cos(theta))), 1.0, 0.01);
    }
  }
}

// Two spheres meet head-on, spinning differently about axes across the line of centres and about it. The
// pair model's torques are equal and opposite, the tangential forces act at the same point with opposite
// signs: the total angular momentum (spins and orbits) is kept to round-off through the collision.
// The spin model resists each sphere's own spin, with no reaction: it loses angular momentum.
double angularMomentumChange(scene::RollingModel model) {
  auto s = testing::emptyScene(1e-6, Vec3(-0.1, -0.1, -0.1), Vec3(0.1, 0.1, 0.1));
  const int m = testing::addMaterial(s, "ball", density, 1e7, 0.3);
  auto& c = testing::addContact(s, m, m, NormalLaw::Hkk, 0.1);
  testing::addFriction(c, 2e3, 0.1, 0.5);
  c.rollingFriction = 0.2;
  c.rollingModel = model;
  testing::addParticles(s, {testing::particle(Vec3(-radius, 0, 0), Vec3(0.2, 0, 0), radius, m, Vec3(40, 30, 0)),
                            testing::particle(Vec3(radius, 0.0005, 0), Vec3(-0.2, 0, 0), radius, m, Vec3(40, -20, 5))});
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.executeStage(0);
  const auto& st = sim.world().store;
  auto momentum = [&] {
    Vec3 l = Vec3::Zero();
    for (std::size_t i = 0; i < st.owned; ++i)
      l += st.angularVelocity[i] / st.inverseInertia(i) + st.position[i].cross(st.velocity[i]) / st.inverseMass(i);
    return l;
  };
  const Vec3 l0 = momentum();
  double largest = 0;
  std::int64_t contactSteps = 0;
  for (int n = 0; n < 3000; ++n) {  // 3 ms: the collision lasts about 1 ms
    sim.advanceSteps(1);
    largest = std::max(largest, (momentum() - l0).norm() / l0.norm());
    contactSteps += sim.world().contactCount;
  }
  EXPECT_GT(contactSteps, 100) << "the spheres must collide";
  return largest;
}

TEST(PairRollingResistance, KeepsAngularMomentumWhereTheSpinModelLosesIt) {
  const double pair = angularMomentumChange(scene::RollingModel::Epsd);
  const double spin = angularMomentumChange(scene::RollingModel::Spin);
  std::printf("[ measured ] largest relative change of the angular momentum: epsd %.2e, spin %.2e\n", pair, spin);
  EXPECT_LT(pair, 1e-12) << "equal and opposite torques";
  EXPECT_GT(spin, 1e-3) << "the spin model has no reaction on the partner";
}

}  // namespace
}  // namespace silodem
