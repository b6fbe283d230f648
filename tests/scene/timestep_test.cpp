// Time-step estimates against closed forms and the published numbers in
// /work/shared/reference/validation.md (Chung & Ooi 2011, Granular Matter 13:643-656).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "scene/scene_test_support.hpp"
#include "silodem/scene/parse.hpp"
#include "silodem/scene/timestep.hpp"

namespace silodem::scene {
namespace {

int addMaterial(Scene& s, const std::string& name, double density, double youngs, double poisson) {
  Material m;
  m.name = name;
  m.density = density;
  m.youngsModulus = youngs;
  m.poissonRatio = poisson;
  s.materials.push_back(m);
  return static_cast<int>(s.materials.size()) - 1;
}

void addParticles(Scene& s, std::vector<ParticleInit> particles) {
  Stage st;
  st.action = CreateAction{std::move(particles)};
  s.stages.push_back(std::move(st));
}

ParticleInit sphere(int material, double radius, const Vec3& velocity = Vec3::Zero()) {
  ParticleInit p;
  p.material = material;
  p.radius = radius;
  p.velocity = velocity;
  return p;
}

Contact& addContact(Scene& s, int a, int b, NormalLaw law) {
  Contact c;
  c.materialA = a;
  c.materialB = b;
  c.normal = law;
  s.contacts.push_back(c);
  return s.contacts.back();
}

void addWall(Scene& s, int material) {
  Wall w;
  w.name = "w" + std::to_string(s.walls.size());
  w.material = material;
  w.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  s.walls.push_back(w);
}

Scene emptyScene() {
  Scene s;
  s.simulation.domain.min = Vec3(-1, -1, -1);
  s.simulation.domain.max = Vec3(1, 1, 1);
  return s;
}

// Chung & Ooi Test 1: two R = 10 mm spheres head-on at v0 = 20 m/s (one moving, one at rest).
TEST(TimeStep, HertzContactTimeMatchesChungOoiTwoSpheres) {
  struct Case {
    const char* name;
    double e, nu, rho, tc;
  };
  for (const Case& c : {Case{"glass", 48e9, 0.20, 2800, 40.3e-6}, Case{"limestone", 20e9, 0.25, 2500, 54.2e-6}}) {
    Scene s = emptyScene();
    const int m = addMaterial(s, c.name, c.rho, c.e, c.nu);
    addContact(s, m, m, NormalLaw::Hertz);
    addParticles(s, {sphere(m, 0.010, Vec3(20, 0, 0)), sphere(m, 0.010)});
    const TimeStepEstimate est = estimateTimeStep(s);
    EXPECT_DOUBLE_EQ(est.characteristicSpeed, 20.0);
    EXPECT_NEAR(est.contactTime, c.tc, 0.01 * c.tc) << c.name;
    // The spring linearised at the impact's largest overlap ξ = (5 m* v² / (4 kn))^(2/5):
    // k = 1.5 kn √ξ, limit 2/√(k/m*); within 1 % of t_c/2, where leapfrog on Hertz is known to turn
    // unstable (validation.md "Time step").
    const double r = 0.010, mass = c.rho * 4.0 / 3.0 * std::numbers::pi * r * r * r, mStar = mass / 2;
    const double kn = 4.0 / 3.0 * (c.e / (2 * (1 - c.nu * c.nu))) * std::sqrt(r / 2);
    const double overlap = std::pow(5 * mStar * 20.0 * 20.0 / (4 * kn), 0.4);
    const double limit = 2 / std::sqrt(1.5 * kn * std::sqrt(overlap) / mStar);
    EXPECT_NEAR(est.stabilityLimit, limit, 1e-9 * limit) << c.name;
    EXPECT_NEAR(est.stabilityLimit / (est.contactTime / 2), 1.0, 0.01) << c.name;
    // Undamped, the dense packing's fastest mode is twice as fast: half the step.
    EXPECT_NEAR(est.denseLimit, est.stabilityLimit / 2, 1e-12 * limit) << c.name;
  }
}

// The same glass case read from a scene file, with hkk (same contact time as Hertz).
TEST(TimeStep, HertzContactTimeFromAParsedScene) {
  const Scene s = parseSceneText(testing::kHead + R"(normal_damping = 1.0
[[stage]]
create = { particles = [ { position = [-0.02, 0, 0], velocity = [20, 0, 0], radius = 0.01, material = "glass" },
                         { position = [0.02, 0, 0], radius = 0.01, material = "glass" } ] }
)",
                                 "scene.toml");
  const TimeStepEstimate est = estimateTimeStep(s);
  EXPECT_NEAR(est.contactTime, 40.3e-6, 0.01 * 40.3e-6);
  EXPECT_NE(est.limitingContact.find("normal contact of glass–glass at 20 m/s"), std::string::npos)
      << est.limitingContact;
}

// Chung & Ooi Test 2: R = 0.1 m sphere on a rigid wall at v0 = 0.2 m/s (m* = m, R* = R).
TEST(TimeStep, HertzContactTimeMatchesChungOoiSphereOnWall) {
  struct Case {
    const char* name;
    double e, nu, rho, tc;
  };
  for (const Case& c : {Case{"aluminium", 70e9, 0.30, 2699, 731.6e-6}, Case{"magnesium", 40e9, 0.35, 1800, 767.0e-6}}) {
    Scene s = emptyScene();
    const int m = addMaterial(s, c.name, c.rho, c.e, c.nu);
    const int rigid = addMaterial(s, "rigid", 1000, 1e20, 0.3);
    addContact(s, m, rigid, NormalLaw::Hertz);
    addWall(s, rigid);
    addParticles(s, {sphere(m, 0.1, Vec3(0, 0, -0.2))});
    const TimeStepEstimate est = estimateTimeStep(s);
    EXPECT_NEAR(est.contactTime, c.tc, 0.01 * c.tc) << c.name;
    EXPECT_NE(est.limitingContact.find(std::string(c.name) + " on a rigid wall"), std::string::npos)
        << est.limitingContact;
  }
}

TEST(TimeStep, TwoMaterialsUseReducedMassAndRadiusOfTheSmallestSpheres) {
  Scene s = emptyScene();
  const int glass = addMaterial(s, "glass", 2800, 4.8e10, 0.2);
  const int steel = addMaterial(s, "steel", 7800, 2.1e11, 0.3);
  addContact(s, glass, steel, NormalLaw::Hkk);
  // Larger spheres of each material are present too; the smallest set the estimate.
  addParticles(s, {sphere(glass, 0.01, Vec3(1, 0, 0)), sphere(glass, 0.05), sphere(steel, 0.02), sphere(steel, 0.1)});
  const TimeStepEstimate est = estimateTimeStep(s);
  // m* = m1 m2/(m1+m2), R* = r1 r2/(r1+r2) for r = 10 mm glass and 20 mm steel at 1 m/s (closed form).
  EXPECT_NEAR(est.contactTime, 7.368031854671776e-05, 1e-9 * 7.37e-5);
}

TEST(TimeStep, RayleighStepFormula) {
  Scene s = emptyScene();
  const int glass = addMaterial(s, "glass", 2800, 4.8e10, 0.2);
  addContact(s, glass, glass, NormalLaw::Hertz);
  addParticles(s, {sphere(glass, 0.02)});
  Stage random;
  RandomFill fill;
  fill.material = glass;
  fill.radiusMin = 0.01;
  fill.radiusMax = 0.03;
  fill.count = 10;
  random.action = CreateAction{fill};
  s.stages.push_back(random);
  // t_R = π R sqrt(ρ/G)/(0.1631 ν + 0.8766), G = E/(2(1+ν)) = 20 GPa, at the smallest radius 10 mm.
  const double expected = std::numbers::pi * 0.01 * std::sqrt(2800 / 2e10) / (0.1631 * 0.2 + 0.8766);
  const TimeStepEstimate est = estimateTimeStep(s);
  EXPECT_NEAR(est.rayleighStep, expected, 1e-12 * expected);
  EXPECT_NEAR(est.rayleighStep, 1.29284e-5, 1e-9);
}

TEST(TimeStep, LinearSpringLimitIsTwoOverOmega) {
  Scene s = emptyScene();
  const int glass = addMaterial(s, "glass", 2800, 4.8e10, 0.2);
  Contact& c = addContact(s, glass, glass, NormalLaw::Linear);
  c.normalStiffness = 1e5;
  c.normalDamping = 0.5;
  addParticles(s, {sphere(glass, 0.01)});
  const TimeStepEstimate est = estimateTimeStep(s);
  const double mStar = 2800 * 4.0 / 3.0 * std::numbers::pi * 1e-6 / 2;
  const double omega0 = std::sqrt(1e5 / mStar);
  const double beta = 0.5 / (2 * mStar);
  // Damped: ω0 dt <= 2(√(1+ζ²) − ζ), ζ = γ/(2√(k m*)) (leapfrog with the damping half a step behind).
  const double zeta = 0.5 / (2 * std::sqrt(1e5 * mStar));
  EXPECT_NEAR(est.stabilityLimit, 2 * (std::sqrt(1 + zeta * zeta) - zeta) / omega0, 1e-12);
  EXPECT_NEAR(est.stabilityLimit, 4.843266e-4 * (std::sqrt(1 + zeta * zeta) - zeta), 1e-9);
  const double dense = 2 * (std::sqrt(1 + 4 * zeta * zeta) - 2 * zeta) / (2 * omega0);
  EXPECT_NEAR(est.denseLimit, dense, 1e-12);
  EXPECT_NEAR(est.contactTime, std::numbers::pi / std::sqrt(omega0 * omega0 - beta * beta), 1e-12);
  // 2/ω0 = (2/π) t_c undamped: the 0.637 t_c of validation.md; damped a little less.
  EXPECT_NEAR(est.stabilityLimit / (std::numbers::pi / omega0), 2 / std::numbers::pi * (std::sqrt(1 + zeta * zeta) - zeta),
              1e-12);
  EXPECT_NE(est.limitingContact.find("linear normal spring of glass–glass"), std::string::npos) << est.limitingContact;

  // Overdamped: t_c falls back to π/ω0.
  c.normalDamping = 100;  // > 2 m* ω0 ≈ 48 kg/s
  EXPECT_NEAR(estimateTimeStep(s).contactTime, std::numbers::pi / omega0, 1e-12);
}

TEST(TimeStep, StiffTangentialSpringCanLimit) {
  Scene s = emptyScene();
  const int glass = addMaterial(s, "glass", 2800, 4.8e10, 0.2);
  Contact& c = addContact(s, glass, glass, NormalLaw::Hertz);
  c.tangential = TangentialLaw::Cundall;
  c.tangentialStiffness = 1e9;
  c.friction = 0.3;
  addParticles(s, {sphere(glass, 0.01)});
  const TimeStepEstimate est = estimateTimeStep(s);
  const double mStar = 2800 * 4.0 / 3.0 * std::numbers::pi * 1e-6 / 2;
  EXPECT_NEAR(est.stabilityLimit, 2 * std::sqrt(2.0 / 7.0 * mStar / 1e9), 1e-15);
  EXPECT_LT(est.stabilityLimit, est.contactTime / 2);
  EXPECT_NE(est.limitingContact.find("tangential spring"), std::string::npos) << est.limitingContact;
}

TEST(TimeStep, CharacteristicSpeed) {
  Scene s = emptyScene();
  const int glass = addMaterial(s, "glass", 2800, 4.8e10, 0.2);
  addContact(s, glass, glass, NormalLaw::Hertz);
  // Resting particle, no gravity: the 0.01 m/s floor.
  addParticles(s, {sphere(glass, 0.01)});
  EXPECT_DOUBLE_EQ(estimateTimeStep(s).characteristicSpeed, 0.01);

  // Free fall across the domain along gravity: sqrt(2 |g| H), H = 2 m here.
  s.simulation.gravity = Vec3(0, 0, -9.81);
  EXPECT_NEAR(estimateTimeStep(s).characteristicSpeed, std::sqrt(2 * 9.81 * 2), 1e-12);
  // Oblique gravity: H = |g·(max-min)|/|g|.
  s.simulation.gravity = Vec3(3, 0, -4);
  EXPECT_NEAR(estimateTimeStep(s).characteristicSpeed, std::sqrt(2 * 5 * (std::abs(3 * 2 - 4 * 2) / 5.0)), 1e-12);
  s.simulation.gravity = Vec3::Zero();

  // Lattice: |v| + sqrt(3) spread.
  LatticeFill lattice;
  lattice.material = glass;
  lattice.radius = 0.01;
  lattice.spacing = 0.05;
  lattice.velocity = Vec3(3, 4, 0);
  lattice.velocitySpread = 1;
  Stage st;
  st.action = CreateAction{lattice};
  s.stages.push_back(st);
  EXPECT_NEAR(estimateTimeStep(s).characteristicSpeed, 5 + std::sqrt(3.0), 1e-12);

  // A listed particle faster still.
  addParticles(s, {sphere(glass, 0.01, Vec3(0, 0, -9))});
  EXPECT_DOUBLE_EQ(estimateTimeStep(s).characteristicSpeed, 9.0);
}

TEST(TimeStep, NoParticlesMeansNoLimit) {
  Scene s = emptyScene();
  const int steel = addMaterial(s, "steel", 7800, 2.1e11, 0.3);
  addContact(s, steel, steel, NormalLaw::Hertz);
  addWall(s, steel);
  const TimeStepEstimate est = estimateTimeStep(s);
  EXPECT_EQ(est.contactTime, std::numeric_limits<double>::infinity());
  EXPECT_EQ(est.stabilityLimit, std::numeric_limits<double>::infinity());
  EXPECT_EQ(est.rayleighStep, std::numeric_limits<double>::infinity());
  // And such a scene parses with any dt.
  EXPECT_NO_THROW((void)parseSceneText(R"([simulation]
dt = 10
domain = { min = [0, 0, 0], max = [1, 1, 1] }
)",
                                       "scene.toml"));
}

TEST(TimeStep, DtExactlyAtTheLimitIsAccepted) {
  const std::string scene = testing::kHead +
                            "[[stage]]\ncreate = { particles = [ { position = [0, 0, 0], velocity = [0, 0, -3], "
                            "radius = 0.01, material = \"glass\" } ] }\n";
  const double limit = estimateTimeStep(parseSceneText(scene, "scene.toml")).stabilityLimit;
  char dt[64];
  std::snprintf(dt, sizeof dt, "dt = %.17g", limit);
  const std::string atLimit = scene.substr(0, scene.find("dt = 1e-6")) + dt +
                              scene.substr(scene.find("dt = 1e-6") + std::string("dt = 1e-6").size());
  EXPECT_NO_THROW((void)parseSceneText(atLimit, "scene.toml"));
}

}  // namespace
}  // namespace silodem::scene
