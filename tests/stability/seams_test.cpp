// Contacts across wall seams. A sphere rolling down a slope made of one quad, of two quads (a seam
// across the slope) and of a fan of triangles around a vertex it rolls over ends with the same velocity
// and spin to 1e-9 (relative) and never slips: the tangential spring passes to the next wall with the
// contact (before: dropped at the seam, the sphere slipped at 1e-3 m/s). And walls whose shared vertices
// were typed 1e-6 of their size apart still give a sphere one contact.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "silodem/core/sphere.hpp"
#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

constexpr double R = 0.01, density = 2500, g = 9.81, mu = 0.5;
constexpr double tilt = 10 * std::numbers::pi / 180;  // rolls: tan θ <= 7/2 μ
const double mass = sphereMass(density, R);
// kt for a stick period of 1 ms, γt a tenth of critical (as the friction tests).
const double kt = 2.0 / 7.0 * mass * std::numbers::pi * std::numbers::pi / (1e-3 * 1e-3);
const double gammaT = 0.1 * 2 * std::sqrt(kt * 2.0 / 7.0 * mass);

using Polygon = std::vector<Vec3>;

// The slope's frame: down the slope, across, its normal.
const Vec3 along(std::cos(tilt), 0, -std::sin(tilt)), across(0, 1, 0), normal(std::sin(tilt), 0, std::cos(tilt));
Vec3 onSlope(double u, double v) { return u * along + v * across; }

std::vector<Polygon> oneQuad() {
  return {{onSlope(-0.2, -0.05), onSlope(0.2, -0.05), onSlope(0.2, 0.05), onSlope(-0.2, 0.05)}};
}
// Cut across the slope at u = 0, where the sphere rolls over the seam.
std::vector<Polygon> twoQuads() {
  return {{onSlope(-0.2, -0.05), onSlope(0, -0.05), onSlope(0, 0.05), onSlope(-0.2, 0.05)},
          {onSlope(0, -0.05), onSlope(0.2, -0.05), onSlope(0.2, 0.05), onSlope(0, 0.05)}};
}
// Eight triangles around the slope's centre; the sphere rolls straight over that vertex.
std::vector<Polygon> fan() {
  const std::vector<Vec3> rim{onSlope(0.2, 0),     onSlope(0.2, 0.05),  onSlope(0, 0.05),  onSlope(-0.2, 0.05),
                              onSlope(-0.2, 0),    onSlope(-0.2, -0.05), onSlope(0, -0.05), onSlope(0.2, -0.05)};
  std::vector<Polygon> walls;
  for (std::size_t k = 0; k < rim.size(); ++k) walls.push_back({onSlope(0, 0), rim[k], rim[(k + 1) % rim.size()]});
  return walls;
}

scene::Scene slope(const std::vector<Polygon>& walls) {
  auto s = testing::emptyScene(1e-5, Vec3(-0.3, -0.1, -0.1), Vec3(0.3, 0.1, 0.1), Vec3(0, 0, -g));
  const int ball = testing::addMaterial(s, "ball", density, 1e8, 0.2);
  const int rigid = testing::addMaterial(s, "rigid", 7800, 1e20, 0.3);
  auto& c = testing::addContact(s, ball, rigid, scene::NormalLaw::Hkk, 0.5);
  testing::addFriction(c, kt, gammaT, mu);
  for (std::size_t k = 0; k < walls.size(); ++k) testing::addWall(s, "w" + std::to_string(k), rigid, walls[k]);
  // At rest on the slope at its static overlap, 2 cm above the seam or vertex at u = 0.
  const double kn = 4.0 / 3.0 * 1e8 / (1 - 0.2 * 0.2) * std::sqrt(R);
  const double overlap = std::pow(mass * g * std::cos(tilt) / kn, 2.0 / 3.0);
  testing::addParticles(s, {testing::particle(onSlope(-0.02, 0) + (R - overlap) * normal, Vec3::Zero(), R, ball)});
  return s;
}

struct Roll {
  Vec3 velocity, spin;
  double largestSlip = 0;      // m/s, the contact point's speed over the slope
  double largestFriction = 0;  // the largest tangential force over the normal force on the walls
  std::int64_t mostContacts = 0;
};

Roll roll(const std::vector<Polygon>& walls) {
  parallel::Context context;
  run::Simulation sim(slope(walls), context, {.quiet = true});
  sim.executeStage(0);
  const auto& st = sim.world().store;
  Roll r;
  for (int n = 0; n < 30000; ++n) {  // 0.3 s: 5.5 cm down the slope, over u = 0 at 0.18 s
    sim.advanceSteps(1);
    const Vec3 slip = st.velocity[0] + st.angularVelocity[0].cross(-R * normal);
    if (n > 1000) r.largestSlip = std::max(r.largestSlip, slip.norm());  // after the first touch settles
    Vec3 onWalls = Vec3::Zero();
    for (const Vec3& f : sim.world().wallForces()) onWalls += f;
    const double pressing = -onWalls.dot(normal);
    if (pressing > 0) r.largestFriction = std::max(r.largestFriction, (onWalls + pressing * normal).norm() / pressing);
    r.mostContacts = std::max(r.mostContacts, sim.world().contactCount);
  }
  r.velocity = st.velocity[0];
  r.spin = st.angularVelocity[0];
  return r;
}

TEST(Seams, ASphereRollsOverSeamsAsOverOneWall) {
  const Roll one = roll(oneQuad());
  // It rolls at 5/7 g sin θ (validation.md "Sphere on an incline"), within 1 %.
  EXPECT_NEAR(one.velocity.dot(along) / (5.0 / 7.0 * g * std::sin(tilt) * 0.3), 1.0, 0.01);
  for (const auto& [name, walls] : {std::pair{"two quads", twoQuads()}, std::pair{"a fan of eight triangles", fan()}}) {
    SCOPED_TRACE(name);
    const Roll r = roll(walls);
    EXPECT_EQ(r.mostContacts, 1) << "one contact, also on the seam";
    EXPECT_LT((r.velocity - one.velocity).norm(), 1e-9 * one.velocity.norm());
    EXPECT_LT((r.spin - one.spin).norm(), 1e-9 * one.spin.norm());
    EXPECT_LT(r.largestSlip, 1.01 * one.largestSlip) << "no slip at the seam (the spring's own give only)";
    EXPECT_LT(r.largestFriction, 0.99 * mu) << "it never slides";
    std::printf("[ measured ] %s: velocity differs by %.2e, spin by %.2e (relative); largest slip %.2e m/s "
                "(one quad %.2e)\n",
                name, (r.velocity - one.velocity).norm() / one.velocity.norm(),
                (r.spin - one.spin).norm() / one.spin.norm(), r.largestSlip, one.largestSlip);
  }
  // Rolling: the friction stays below the Coulomb limit (the contact point moves only by the spring's
  // give, a stick oscillation of period 1 ms).
  EXPECT_LT(one.largestFriction, 0.99 * mu);
}

// Four quads around a vertex, typed by hand: each vertex moved by half of 1e-6 of a quad's size (its
// diagonal, 0.14 m), so the copies of a shared vertex differ by up to 1e-6 of it. A sphere pressed onto
// the vertex, and onto a shared edge, gets one contact.
TEST(Seams, NearDuplicateVerticesGiveOneContact) {
  const double L = 0.1, e = 0.5e-6 * std::sqrt(2.0) * L;
  const auto jitter = [&](double x, double y, int k) {
    return Vec3(x + e * std::cos(1.7 * k + 0.3), y + e * std::sin(1.7 * k + 0.3), 0);
  };
  const std::vector<Polygon> quads{{jitter(0, 0, 0), jitter(L, 0, 1), jitter(L, L, 2), jitter(0, L, 3)},
                                   {jitter(-L, 0, 4), jitter(0, 0, 5), jitter(0, L, 6), jitter(-L, L, 7)},
                                   {jitter(-L, -L, 8), jitter(0, -L, 9), jitter(0, 0, 10), jitter(-L, 0, 11)},
                                   {jitter(0, -L, 12), jitter(L, -L, 13), jitter(L, 0, 14), jitter(0, 0, 15)}};
  for (const Vec3& at : {Vec3(0, 0, 0), Vec3(0.03, 0, 0), Vec3(0, -0.04, 0)}) {
    auto s = testing::emptyScene(1e-6, Vec3(-0.2, -0.2, -0.1), Vec3(0.2, 0.2, 0.1));
    const int ball = testing::addMaterial(s, "ball", density, 1e8, 0.2);
    testing::addContact(s, ball, ball, scene::NormalLaw::Hertz);
    for (std::size_t k = 0; k < quads.size(); ++k) testing::addWall(s, "q" + std::to_string(k), ball, quads[k]);
    testing::addParticles(s, {testing::particle(at + Vec3(0, 0, R - 1e-5), Vec3::Zero(), R, ball)});
    parallel::Context context;
    run::Simulation sim(s, context, {.quiet = true});
    sim.executeStage(0);
    sim.advanceSteps(0);
    EXPECT_EQ(sim.world().contactCount, 1) << "at " << at.transpose();
  }
}

}  // namespace
}  // namespace silodem
