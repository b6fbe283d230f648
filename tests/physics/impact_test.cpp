// Normal impacts against closed-form Hertz results and published benchmarks
// (../shared/reference/validation.md: Chung & Ooi 2011, Granular Matter 13:643–656; HKK restitution table).
#include <gtest/gtest.h>

#include <cmath>

#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

using scene::NormalLaw;

struct Impact {
  double maxOverlap = 0, maxForce = 0, contactTime = 0, restitution = 0;
  std::int64_t maxContacts = 0;
};

// Runs until the bodies separate and measures the impact. `wall` selects a sphere–wall impact along -z.
Impact measure(const scene::Scene& s, bool wall, double approachSpeed) {
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  auto& w = sim.world();
  Impact result;
  std::int64_t firstStep = -1, lastStep = -1;
  for (int n = 0; n < 200000; ++n) {
    sim.advanceSteps(1);
    const auto& st = w.store;
    double overlap, force;
    if (wall) {
      overlap = st.radius[0] - st.position[0].z();
      force = st.force[0].norm();
    } else {
      overlap = st.radius[0] + st.radius[1] - (st.position[1] - st.position[0]).norm();
      force = st.force[0].norm();
    }
    result.maxContacts = std::max(result.maxContacts, w.contactCount);
    if (overlap > 0) {
      if (firstStep < 0) firstStep = w.step;
      lastStep = w.step;
      result.maxOverlap = std::max(result.maxOverlap, overlap);
      result.maxForce = std::max(result.maxForce, force);
    } else if (firstStep >= 0) {
      break;
    }
  }
  // Overlap is positive at steps firstStep..lastStep; the contact lasted about (lastStep - firstStep + 1) dt.
  result.contactTime = static_cast<double>(lastStep - firstStep + 1) * s.simulation.dt;
  const auto& st = w.store;
  const double separating = wall ? st.velocity[0].z() : (st.velocity[1] - st.velocity[0]).x();
  result.restitution = separating / approachSpeed;
  return result;
}

scene::Scene twoSpheres(double E, double nu, double rho, double radius, double v, NormalLaw law, double dt,
                        double damping = 0.0) {
  auto s = testing::emptyScene(dt, Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const int m = testing::addMaterial(s, "m", rho, E, nu);
  testing::addContact(s, m, m, law, damping);
  const double gap = 1e-9;
  testing::addParticles(s, {testing::particle(Vec3(-radius - gap, 0, 0), Vec3(v, 0, 0), radius, m),
                            testing::particle(Vec3(radius + gap, 0, 0), Vec3(-v, 0, 0), radius, m)});
  return s;
}

struct ChungOoiTwoSpheres {
  const char* name;
  double E, nu, rho, overlap, force, time;
};

// Test 1: R = 10 mm, each at 10 m/s (v0 = 20 m/s); tolerance 1 % (published DEM solutions agree to 0.3 %).
TEST(ChungOoi, Test1TwoSpheresElastic) {
  for (const ChungOoiTwoSpheres c : {ChungOoiTwoSpheres{"glass", 4.8e10, 0.20, 2800, 274.1e-6, 10.70e3, 40.3e-6},
                                     ChungOoiTwoSpheres{"limestone", 2.0e10, 0.25, 2500, 368.3e-6, 7.108e3, 54.2e-6}}) {
    SCOPED_TRACE(c.name);
    const double dt = c.time / 2000;
    const auto r = measure(twoSpheres(c.E, c.nu, c.rho, 0.010, 10.0, NormalLaw::Hertz, dt), false, 20.0);
    EXPECT_NEAR(r.maxOverlap / c.overlap, 1.0, 0.01);
    EXPECT_NEAR(r.maxForce / c.force, 1.0, 0.01);
    EXPECT_NEAR(r.contactTime / c.time, 1.0, 0.01);
    EXPECT_NEAR(r.restitution, 1.0, 1e-4);  // elastic law
    EXPECT_EQ(r.maxContacts, 1);
  }
}

// Test 2: R = 0.10 m at 0.2 m/s onto a rigid wall (E = 1e20 Pa, so E* = E/(1 - ν²) to 1e-9), on a face,
// on an edge shared by two triangles and on a vertex shared by four: one contact, same Fmax within 1e-3.
enum class Target { Face, SharedEdge, SharedVertex };

scene::Scene sphereOnWall(double E, double nu, double rho, Target target, double dt) {
  const double R = 0.10, v = 0.2;
  auto s = testing::emptyScene(dt, Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const int m = testing::addMaterial(s, "sphere", rho, E, nu);
  const int rigid = testing::addMaterial(s, "rigid", 7800, 1e20, 0.3);
  testing::addContact(s, m, rigid, NormalLaw::Hertz);
  const double a = 0.5;
  Vec3 hit(0.2, 0.1, 0.0);  // inside one face
  switch (target) {
    case Target::Face: testing::addWall(s, "floor", rigid, {{-a, -a, 0}, {a, -a, 0}, {a, a, 0}, {-a, a, 0}}); break;
    case Target::SharedEdge:  // a square split along its diagonal; hit the diagonal
      testing::addWall(s, "t0", rigid, {{-a, -a, 0}, {a, -a, 0}, {a, a, 0}});
      testing::addWall(s, "t1", rigid, {{-a, -a, 0}, {a, a, 0}, {-a, a, 0}});
      hit = Vec3(0.1, 0.1, 0);
      break;
    case Target::SharedVertex:  // four triangles around the centre; hit the centre
      testing::addWall(s, "t0", rigid, {{0, 0, 0}, {-a, -a, 0}, {a, -a, 0}});
      testing::addWall(s, "t1", rigid, {{0, 0, 0}, {a, -a, 0}, {a, a, 0}});
      testing::addWall(s, "t2", rigid, {{0, 0, 0}, {a, a, 0}, {-a, a, 0}});
      testing::addWall(s, "t3", rigid, {{0, 0, 0}, {-a, a, 0}, {-a, -a, 0}});
      hit = Vec3(0, 0, 0);
      break;
  }
  testing::addParticles(s, {testing::particle(hit + Vec3(0, 0, R + 1e-9), Vec3(0, 0, -v), R, m)});
  return s;
}

TEST(ChungOoi, Test2SphereOnWallFaceEdgeVertex) {
  for (const ChungOoiTwoSpheres c :
       {ChungOoiTwoSpheres{"aluminium", 7.0e10, 0.30, 2699, 49.72e-6, 11.37e3, 731.6e-6},
        ChungOoiTwoSpheres{"magnesium", 4.0e10, 0.35, 1800, 52.12e-6, 7.233e3, 767.0e-6}}) {
    SCOPED_TRACE(c.name);
    const double dt = c.time / 2000;
    const auto face = measure(sphereOnWall(c.E, c.nu, c.rho, Target::Face, dt), true, 0.2);
    EXPECT_NEAR(face.maxOverlap / c.overlap, 1.0, 0.01);
    EXPECT_NEAR(face.maxForce / c.force, 1.0, 0.01);
    EXPECT_NEAR(face.contactTime / c.time, 1.0, 0.01);
    EXPECT_NEAR(face.restitution, 1.0, 1e-4);
    for (Target t : {Target::SharedEdge, Target::SharedVertex}) {
      const auto shared = measure(sphereOnWall(c.E, c.nu, c.rho, t, dt), true, 0.2);
      EXPECT_EQ(shared.maxContacts, 1) << "a shared edge or vertex must give one contact";
      EXPECT_NEAR(shared.maxForce / face.maxForce, 1.0, 1e-3);
      EXPECT_NEAR(shared.restitution, 1.0, 1e-4);
    }
  }
}

// HKK restitution depends only on D = γn v0^{1/5} m*^{-2/5} kn^{-3/5}; table within 0.003.
TEST(HkkRestitution, MatchesTable) {
  const double E = 1e9, nu = 0.3, rho = 2500, R = 0.005, v = 1.0;  // v each, v0 = 2 m/s
  const double Estar = E / (2 * (1 - nu * nu)), Rstar = R / 2;
  const double kn = 4.0 / 3.0 * Estar * std::sqrt(Rstar);
  const double m = rho * 4.0 / 3.0 * M_PI * R * R * R, mstar = m / 2, v0 = 2 * v;
  const double tc = 3.2181 * std::pow(mstar / kn, 0.4) * std::pow(v0, -0.2);
  const double table[][2] = {{0.02, 0.9773}, {0.05, 0.9444}, {0.08, 0.9130}, {0.10, 0.8929}, {0.12, 0.8733},
                             {0.15, 0.8451}, {0.20, 0.8010}, {0.30, 0.7221}, {0.50, 0.5953}};
  for (const auto& [D, e] : table) {
    const double gamma = D * std::pow(v0, -0.2) * std::pow(mstar, 0.4) * std::pow(kn, 0.6);
    const auto r = measure(twoSpheres(E, nu, rho, R, v, NormalLaw::Hkk, tc / 2000, gamma), false, v0);
    EXPECT_NEAR(r.restitution, e, 0.003) << "D = " << D;
  }
}

TEST(HkkRestitution, FallsWithImpactSpeed) {
  const double E = 1e9, nu = 0.3, rho = 2500, R = 0.005, gamma = 60.0;  // D ≈ 0.045 at v0 = 2 m/s
  double previous = 1.0;
  for (double v : {0.1, 1.0, 10.0}) {
    const double dt = 2e-7 * std::pow(v, -0.2);  // about t_c/500 at each speed
    const auto r = measure(twoSpheres(E, nu, rho, R, v, NormalLaw::Hkk, dt, gamma), false, 2 * v);
    EXPECT_LT(r.restitution, previous - 0.01) << "v = " << v;
    previous = r.restitution;
  }
}

}  // namespace
}  // namespace silodem
