// The kick-drift pass over the store (eight particles at a time on AVX-512, the last pass masked): each
// particle as the leapfrog's formulas give it, and the report's largest step the first largest of all
// particles, a NaN counting as the largest, whatever lane or pass a particle falls in; the moves since the
// rebuild (less a shared move, and their extremes per axis) as the skin's criterion takes them.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include "silodem/integrate/leapfrog.hpp"

namespace {

using silodem::Vec3;
using silodem::particles::ParticleStore;

ParticleStore randomStore(std::size_t n, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec = [&] { return Vec3(u(random), u(random), u(random)); };
  ParticleStore s;
  s.rotates = true;
  for (std::size_t k = 0; k < n; ++k) {
    s.add(k, vec(), vec(), vec(), 1e-3 * (1.5 + u(random)), k % 2 ? 2500.0 : 7800.0, static_cast<std::int32_t>(k % 2));
    s.force[k] = 1e-3 * vec();
    s.torque[k] = 1e-7 * vec();
    s.positionAtRebuild[k] = (s.position[k] + 1e-3 * vec()).cast<float>();
  }
  return s;
}

// Each value within 4 units in the last place of its scale (the pass may fuse other products than a
// formula written out here).
void expectNear(const Vec3& actual, const Vec3& expected, const char* what, std::size_t k) {
  for (int axis = 0; axis < 3; ++axis)
    EXPECT_NEAR(actual[axis], expected[axis], 4 * std::numeric_limits<double>::epsilon() * (1.0 + std::abs(expected[axis])))
        << what << " of particle " << k << ", axis " << axis;
}

// Two passes' velocities, spins, centres and reports, bit for bit.
void expectSameBits(const ParticleStore& a, const silodem::integrate::DriftReport& aReport, const ParticleStore& b,
                    const silodem::integrate::DriftReport& bReport) {
  auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  for (std::size_t k = 0; k < a.owned; ++k)
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_EQ(bits(a.velocity[k][axis]), bits(b.velocity[k][axis])) << "particle " << k;
      EXPECT_EQ(bits(a.angularVelocity[k][axis]), bits(b.angularVelocity[k][axis])) << "particle " << k;
      EXPECT_EQ(bits(a.position[k][axis]), bits(b.position[k][axis])) << "particle " << k;
    }
  EXPECT_EQ(bits(aReport.largestStep2), bits(bReport.largestStep2));
  EXPECT_EQ(bits(aReport.largestRelativeMove2), bits(bReport.largestRelativeMove2));
  EXPECT_EQ(aReport.largestStepParticle, bReport.largestStepParticle);
}

TEST(KickDrift, EachParticleAsTheLeapfrogGivesItInEveryLaneAndRemainder) {
  const Vec3 gravity(0.0, 0.0, -9.81);
  const double dt = 1e-5;
  for (std::size_t n : {1u, 7u, 8u, 9u, 19u}) {
    const ParticleStore before = randomStore(n, 7 + static_cast<unsigned>(n));
    ParticleStore after = before;
    const Vec3 shared(2e-4, -3e-4, 5e-4);  // a move all share, taken off each particle's
    const auto report = silodem::integrate::kickDrift<true>(after, gravity, dt, shared);
    double largestRelativeMove2 = 0.0, largestStep2 = 0.0;
    Vec3 least = Vec3::Constant(1.0), most = Vec3::Constant(-1.0);
    for (std::size_t k = 0; k < n; ++k) {
      const auto inverse = before.inverses(k);
      const Vec3 v = before.velocity[k] + 0.5 * dt * (before.force[k] * inverse.mass + gravity);
      const Vec3 w = before.angularVelocity[k] + 0.5 * dt * inverse.inertia * before.torque[k];
      const Vec3 x = before.position[k] + dt * v;
      expectNear(after.velocity[k], v, "velocity", k);
      expectNear(after.angularVelocity[k], w, "angular velocity", k);
      expectNear(after.position[k], x, "position", k);
      largestStep2 = std::max(largestStep2, (dt * v).squaredNorm());
      const Vec3 moved = x - before.positionAtRebuild[k].cast<double>();
      largestRelativeMove2 = std::max(largestRelativeMove2, (moved - shared).squaredNorm());
      least = least.cwiseMin(moved);
      most = most.cwiseMax(moved);
    }
    EXPECT_NEAR(report.largestStep2, largestStep2, 1e-12 * largestStep2) << n << " particles";
    EXPECT_NEAR(report.largestRelativeMove2, largestRelativeMove2, 1e-12 * largestRelativeMove2) << n << " particles";
    // the moves are of order 1e-3 m; each within rounding of the formula's
    expectNear(1e3 * report.leastMove, 1e3 * least, "least move", n);
    expectNear(1e3 * report.mostMove, 1e3 * most, "most move", n);
  }
}

TEST(KickDrift, ReportsTheFirstLargestStepAndTheFirstNan) {
  ParticleStore s = randomStore(19, 3);
  for (std::size_t k = 0; k < s.size(); ++k) {
    s.velocity[k] = Vec3(0.1, 0.0, 0.0);
    s.force[k].setZero();
  }
  s.velocity[10] = s.velocity[5] = Vec3(0.0, -2.0, 0.0);  // the same largest step, the later in a lower lane
  const auto report = silodem::integrate::kickDrift<false>(s, Vec3::Zero(), 1e-3);
  EXPECT_EQ(report.largestStepParticle, 5u);
  EXPECT_DOUBLE_EQ(report.largestStep2, 4e-6);

  s.velocity[17] = Vec3(std::nan(""), 0.0, 0.0);
  s.velocity[13] = Vec3(0.0, 0.0, std::nan(""));
  const auto withNan = silodem::integrate::kickDrift<false>(s, Vec3::Zero(), 1e-3);
  EXPECT_EQ(withNan.largestStepParticle, 13u);
  EXPECT_TRUE(std::isnan(withNan.largestStep2));
  // the skin's criterion skips it; the step reports it
  EXPECT_FALSE(std::isnan(withNan.largestRelativeMove2));
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_FALSE(std::isnan(withNan.leastMove[axis]));
    EXPECT_FALSE(std::isnan(withNan.mostMove[axis]));
  }
}

// A step's closing half-kick, deferred to the next kick-drift pass, gives bit for bit what it gives as a
// pass of its own before that step's kick-drift (closingKicks, as at the end of a run of steps): a run
// split anywhere, or restarted, ends the same. And closingKicks is each particle's halfKick.
TEST(KickDrift, DeferredClosingKickBitForBitAsAPassOfItsOwn) {
  const Vec3 gravity(0.3, -0.2, -9.81);
  const double dt = 1e-5;
  auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  for (std::size_t n : {1u, 7u, 8u, 9u, 19u}) {
    const ParticleStore before = randomStore(n, 23 + static_cast<unsigned>(n));
    ParticleStore fused = before, apart = before, kicked = before;
    const Vec3 shared(1e-4, 2e-4, -3e-4);
    const auto fusedReport = silodem::integrate::kickDrift<true, true>(fused, gravity, dt, shared);
    silodem::integrate::closingKicks<true>(apart, gravity, dt);
    for (std::size_t k = 0; k < n; ++k) {
      silodem::integrate::halfKick<true>(kicked, k, gravity, 0.5 * dt);
      expectNear(apart.velocity[k], kicked.velocity[k], "closing kick's velocity", k);
      expectNear(apart.angularVelocity[k], kicked.angularVelocity[k], "closing kick's angular velocity", k);
      EXPECT_NE(bits(apart.velocity[k][2]), bits(before.velocity[k][2])) << "particle " << k << " not kicked";
    }
    const auto apartReport = silodem::integrate::kickDrift<true>(apart, gravity, dt, shared);
    expectSameBits(fused, fusedReport, apart, apartReport);
  }
}

// Spheres all of one radius and one material: the passes that form the inverse mass and inertia once
// (sameSpheres) give bit for bit what they give forming them per particle, for every lane and remainder.
TEST(KickDrift, OneSphereFormedOnceBitForBitAsPerParticle) {
  const Vec3 gravity(0.3, -0.2, -9.81);
  const double dt = 1e-5;
  for (std::size_t n : {1u, 7u, 8u, 9u, 19u}) {
    ParticleStore before = randomStore(n, 41 + static_cast<unsigned>(n));
    for (std::size_t k = 0; k < n; ++k) {
      before.radius[k] = 1.37e-3;
      before.material[k] = 1;
    }
    ParticleStore once = before, each = before;
    const Vec3 shared(1e-4, 2e-4, -3e-4);
    silodem::integrate::closingKicks<true>(once, gravity, dt, true);
    silodem::integrate::closingKicks<true>(each, gravity, dt, false);
    const auto onceReport = silodem::integrate::kickDrift<true, true>(once, gravity, dt, shared, true);
    const auto eachReport = silodem::integrate::kickDrift<true, true>(each, gravity, dt, shared, false);
    expectSameBits(once, onceReport, each, eachReport);
  }
}

// Grains in flight (their blocks of eight flagged, forces and torques zero) are kicked without reading
// those zeros or their spins, bit for bit as the whole kick gives them, closing kick included: with spins
// and velocities of −0 components (a kick by zeros makes them +0: clearInFlight does it for the spins,
// g + 0 for the velocities, here against a gravity with a −0 component) and with some blocks flagged,
// others not, over two steps.
TEST(KickDrift, GrainsInFlightBitForBitWithoutTheirForces) {
  const Vec3 gravity(0.0, -0.0, -9.81);
  const double dt = 1e-5;
  for (std::size_t n : {8u, 19u, 40u}) {
    ParticleStore before = randomStore(n, 61 + static_cast<unsigned>(n));
    for (std::size_t k = 0; k < n; ++k) {
      before.force[k].setZero();
      before.torque[k].setZero();
      if (k % 3 == 0) before.angularVelocity[k] = Vec3(-0.0, 0.5, -0.0);
      if (k % 4 == 0) before.velocity[k].y() = -0.0;
    }
    const std::size_t blocks = (n + 7) / 8;
    for (const std::uint64_t flagged :
         {(std::uint64_t{1} << blocks) - 1, std::uint64_t{0b101} & ((std::uint64_t{1} << blocks) - 1)}) {
      ParticleStore light = before, whole = before;
      for (std::size_t b = 0; b < blocks; ++b)
        if (flagged >> b & 1) silodem::integrate::clearInFlight<true>(light, 8 * b, std::min(n, 8 * b + 8));
      const std::uint64_t words[1] = {flagged};
      for (int step = 0; step < 2; ++step) {
        const auto lightReport =
            silodem::integrate::kickDrift<true, true>(light, gravity, dt, Vec3::Zero(), false, words);
        const auto wholeReport = silodem::integrate::kickDrift<true, true>(whole, gravity, dt);
        expectSameBits(light, lightReport, whole, wholeReport);
      }
    }
  }
}

}  // namespace
