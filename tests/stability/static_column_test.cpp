// A static column: 10 × 10 × 100 = 10,000 spheres stacked simple-cubic in a box of walls, started at
// their closed-form equilibrium under gravity and stirred with small random velocities (about 12 s).
//
// Equilibrium (closed form): the contacts in a column are vertical and those in a layer horizontal, so
// each column is a Hertz chain: the contact under the k-th sphere from the top carries k m g, overlap
// ξ = (k m g / kn)^{2/3}, kn = 4/3 E* √R* (R* = R/2 between spheres, R on the floor). The rows are
// squeezed sideways by δ between spheres; a side wall (kn larger by √2) balances that at δ 2^{-1/3}.
// Friction is needed: without it the stack is not stable (the squeezed rows let whole columns slide up
// and down past each other; without the squeeze a sphere balanced on another falls off).
//
// "Stable": with damping, E = KE + Σ m g z + Σ (2/5) kn ξ^{5/2} + Σ ½ kt |ζ|² can only fall
// (dE/dt = -Σ γn ξ^{1/2} ξ̇² - Σ γt |slip|² <= 0). The start is the potential's minimum U0, so
// E - U0 >= 0 and KE <= E - U0 <= KE(0): the kinetic energy never exceeds its starting value, and after
// settling never exceeds the excitation E - U0 at the start of the window. A jitter (energy fed in by the
// scheme) shows as E rising or KE above those bounds. KE itself is not monotonic here: energy swings
// between kinetic and elastic twice per period of the slow modes, which damping does not remove within
// the run; E is the quantity that falls monotonically.
// Tolerances. Leapfrog conserves a modified energy within (ω dt)²/4 of the excitation (harmonic
// oscillator, velocities at whole steps), so the true E may rise by (ω dt)²/2 (E - U0) above its lowest
// value so far; allowed: (ω_max dt)² (E - U0), ω_max from Gershgorin (0.049). Rounding: E is an exact
// sum of terms each good to a few ulp, their magnitudes summing to |U0| ≈ 0.1 J; allowed 1e-15 |U0|
// ≈ 1e-16 J (10× that). 20 samples of 100 steps to settle, then a window of 60.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "silodem/core/exact_sum.hpp"
#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

constexpr int nx = 10, ny = 10, nz = 100;
constexpr double R = 1e-3, density = 2500, youngs = 1e7, poisson = 0.3, g = 9.81;
constexpr double gammaN = 10.0;              // hkk: damping ratio 0.1 (top) to 0.3 (bottom)
constexpr double kt = 200.0, gammaT = 3e-3;  // about 2/7 of the normal stiffness; 0.1 of critical
constexpr double mu = 0.5;
constexpr double dt = 5e-6;  // ω_max dt = 0.22 (below)
const double mass = density * 4.0 / 3.0 * std::numbers::pi * R * R * R;
// Spheres and walls are both "ball": E* = E / (2 (1 - ν²)) for every contact.
const double eStar = youngs / (2 * (1 - poisson * poisson));
const double knPair = 4.0 / 3.0 * eStar * std::sqrt(R / 2), knWall = 4.0 / 3.0 * eStar * std::sqrt(R);
const double delta = 0.01 * R, deltaWall = delta * std::pow(2.0, -1.0 / 3.0);
const double spacing = 2 * R - delta;
const double xWall = 2 * (R - deltaWall) + (nx - 1) * spacing, yWall = 2 * (R - deltaWall) + (ny - 1) * spacing;

// Height of the k-th sphere from the bottom.
std::vector<double> equilibriumHeights() {
  std::vector<double> z(nz);
  z[0] = R - std::pow(nz * mass * g / knWall, 2.0 / 3.0);
  for (int k = 1; k < nz; ++k) z[k] = z[k - 1] + 2 * R - std::pow((nz - k) * mass * g / knPair, 2.0 / 3.0);
  return z;
}

int siteId(int i, int j, int k) { return i + nx * (j + ny * k); }  // creation order

struct Energy {
  double kinetic, total;
};

// Normal contacts: lattice neighbours (diagonal ones are 2.8 R apart) and the box faces.
Energy energy(run::Simulation& sim) {
  const auto& w = sim.world();
  const auto& st = w.store;
  std::vector<std::size_t> slot(st.owned);
  for (std::size_t s = 0; s < st.owned; ++s) slot[st.id[s]] = s;
  ExactSum u;
  auto hertz = [&](double kn, double overlap) {
    if (overlap > 0) u.add(0.4 * kn * overlap * overlap * std::sqrt(overlap));
  };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Vec3& x = st.position[slot[siteId(i, j, k)]];
        u.add(mass * g * x.z());
        hertz(knWall, R - x.z());
        if (i == 0) hertz(knWall, R - x.x());
        if (i == nx - 1) hertz(knWall, R - (xWall - x.x()));
        if (j == 0) hertz(knWall, R - x.y());
        if (j == ny - 1) hertz(knWall, R - (yWall - x.y()));
        if (i + 1 < nx) hertz(knPair, 2 * R - (st.position[slot[siteId(i + 1, j, k)]] - x).norm());
        if (j + 1 < ny) hertz(knPair, 2 * R - (st.position[slot[siteId(i, j + 1, k)]] - x).norm());
        if (k + 1 < nz) hertz(knPair, 2 * R - (st.position[slot[siteId(i, j, k + 1)]] - x).norm());
      }
  // Springs of contacts that are apart are zero.
  for (const auto& z : w.pairs.spring) u.add(0.5 * kt * z.squaredNorm());
  for (const auto& z : w.wallContacts.spring) u.add(0.5 * kt * z.squaredNorm());
  const double kinetic = sim.globalKineticEnergy();  // translation and rotation
  u.add(kinetic);
  return {kinetic, u.value()};
}

TEST(StaticColumn, TenThousandSpheresShowNoJitterGrowth) {
  const auto started = std::chrono::steady_clock::now();
  const double top = 2 * R * nz + 2 * R;
  auto s = testing::emptyScene(dt, Vec3(-R, -R, -R), Vec3(xWall + R, yWall + R, top + R), Vec3(0, 0, -g));
  const int ball = testing::addMaterial(s, "ball", density, youngs, poisson);
  auto& c = testing::addContact(s, ball, ball, scene::NormalLaw::Hkk, gammaN);
  testing::addFriction(c, kt, gammaT, mu);
  testing::addBox(s, ball, Vec3(0, 0, 0), Vec3(xWall, yWall, top));
  const std::vector<double> z = equilibriumHeights();
  // Moves the contacts by about v0 / ω ~ 1e-8 m, a few % of the smallest overlap (7e-7 m, at the top):
  // no contact opens and none slides (tangential forces ~1e-6 N against μ Fn >= 5e-5 N).
  const double v0 = 1e-4;
  std::mt19937_64 random(12345);
  std::uniform_real_distribution<double> uniform(-v0, v0);
  std::vector<scene::ParticleInit> spheres;
  std::vector<Vec3> sites;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        sites.emplace_back(R - deltaWall + i * spacing, R - deltaWall + j * spacing, z[k]);
        const Vec3 v(uniform(random), uniform(random), uniform(random));
        spheres.push_back(testing::particle(sites.back(), v, R, ball));
      }
  testing::addParticles(s, spheres);
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.executeStage(0);
  ASSERT_EQ(sim.globalParticleCount(), nx * ny * nz);
  const std::int64_t contacts = nz * ny * (nx + 1) + nz * nx * (ny + 1) + nx * ny * nz;  // rows, columns

  // Gershgorin on M^-1/2 K M^-1/2: a translation row has 2 kn' per contact along the normal plus
  // 5.2 kt (tangential coupling to both bodies' spins), a spin row 8.2 kt (I = 0.4 m R²); kn' = 3/2 kn √ξ
  // linearised. The bottom sphere has the stiffest set: floor, one above, four sideways.
  const double floorK = 1.5 * knWall * std::sqrt(R - z[0]);
  const double aboveK = 1.5 * knPair * std::sqrt(2 * R - (z[1] - z[0]));
  const double sideK = 1.5 * knPair * std::sqrt(delta);
  const double omegaMax = std::sqrt((2 * (floorK + aboveK + 4 * sideK) + 8.2 * 6 * kt) / mass);
  const double rise = omegaMax * dt * omegaMax * dt;

  const Energy first = energy(sim);
  const double u0 = first.total - first.kinetic;  // the start is the minimum: E - U0 = KE(0)
  const double rounding = 1e-15 * std::abs(u0);
  const int settleSamples = 20, windowSamples = 60;  // of 100 steps each
  double previous = first.total, lowest = first.total, windowStart = 0, worstRise = -1.0, largestKinetic = 0,
         largestInWindow = 0;
  for (int n = 1; n <= settleSamples + windowSamples; ++n) {
    sim.advanceSteps(100);
    const Energy e = energy(sim);
    const double excitation = e.total - u0;
    EXPECT_LE(e.total - lowest, rise * (lowest - u0) + rounding) << "E rose at sample " << n;
    EXPECT_GE(excitation, -rounding) << "below the closed-form minimum at sample " << n;
    EXPECT_LE(e.kinetic, first.kinetic * (1 + rise)) << "KE above KE(0) at sample " << n;
    if (n > settleSamples) {
      EXPECT_LE(e.kinetic, windowStart * (1 + rise) + rounding) << "KE above the window's start at sample " << n;
      worstRise = std::max(worstRise, (e.total - previous) / (previous - u0));
      largestInWindow = std::max(largestInWindow, e.kinetic);
    }
    if (n == settleSamples) windowStart = excitation;
    largestKinetic = std::max(largestKinetic, e.kinetic);
    previous = e.total;
    lowest = std::min(lowest, e.total);
  }
  const auto& st = sim.world().store;
  double moved = 0;
  for (std::size_t i = 0; i < st.owned; ++i) {
    ASSERT_TRUE(st.position[i].allFinite()) << "particle " << st.id[i];
    moved = std::max(moved, (st.position[i] - sites[st.id[i]]).norm());
  }
  EXPECT_LT(moved, 1e-3 * R) << "a sphere left its site";  // loose: the stir moves them by ~1e-8 m
  EXPECT_EQ(sim.world().contactCount, contacts);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::printf(
      "[ measured ] KE(0) = %.4g J, largest KE %.4g J; window: E - U0 from %.4g to %.4g J, largest KE "
      "%.4g J, worst change of E between samples %+.3g of E - U0 (allowed +%.3g); largest displacement "
      "%.3g m; %.1f s\n",
      first.kinetic, largestKinetic, windowStart, previous - u0, largestInWindow, worstRise, rise, moved, seconds);
}

}  // namespace
}  // namespace silodem
