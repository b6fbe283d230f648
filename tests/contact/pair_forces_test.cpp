// The pair pass eight pairs at a time (AVX-512) against the same laws one pair at a time, and that a
// pair's result does not depend on the lanes or blocks it falls in.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>

#include "silodem/contact/kernels.hpp"
#include "silodem/core/random.hpp"
#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

using scene::NormalLaw;

// A random packing of two materials (their pairs have three parameter sets), moving and spinning, with
// springs of every kind: small and large turns out of the tangent plane (the series and the square
// root of turnedIntoPlane), some nearly along the normal, some beyond the Coulomb cap.
struct Packing {
  run::Simulation sim;
  // `radius` > 0: every particle has it; else radii from 0.5 to 1 mm.
  explicit Packing(NormalLaw law, bool friction, bool rolling, double radius = 0.0)
      : sim(makeScene(law, friction, rolling, radius), context()) {
    sim.executeStage(0);
    sim.world().rebuild();
    auto& w = sim.world();
    for (std::size_t i = 0; i < w.store.size() && w.store.rotates; ++i)
      w.store.angularVelocity[i] = Vec3(u(i, 10) - 0.5, u(i, 11) - 0.5, u(i, 12) - 0.5) * 200.0;
    if (friction) w.pairs.spring.assign(w.pairs.size(), Vec3::Zero());
    for (std::size_t p = 0; p < w.pairs.spring.size(); ++p) {
      const Vec3 d = w.store.position[w.pairs.b[p]] - w.store.position[w.pairs.a[p]];
      const Vec3 random(u(p, 20) - 0.5, u(p, 21) - 0.5, u(p, 22) - 0.5);
      const double kind = u(p, 23);
      // Mostly along the normal, not wholly: what is left in the plane of a spring wholly along it is
      // rounding, its direction noise that two orders of operations do not share.
      // The rest in the tangent plane's neighbourhood, 1e-6 m, or 1e-5 to 1e-3 m (some within the cap, some
      // beyond it, for the softer and the stiffer laws alike).
      w.pairs.spring[p] = kind < 0.1   ? Vec3(d.normalized() * 1e-5 + random * 1e-8)
                          : kind < 0.5 ? Vec3(random * 1e-6)
                                       : Vec3(random * (1e-5 * std::pow(100.0, 2.0 * (kind - 0.5))));
    }
  }
  static double u(std::uint64_t k, std::uint64_t d) { return randomUniform(5, RandomPurpose::RandomFill, k, d); }
  static parallel::Context& context() {
    static parallel::Context c;
    return c;
  }
  static scene::Scene makeScene(NormalLaw law, bool friction, bool rolling, double radius) {
    auto s = testing::emptyScene(1e-6, Vec3(0, 0, 0), Vec3(0.02, 0.02, 0.02));
    const int m0 = testing::addMaterial(s, "a", 2500, 1e7, 0.3);
    const int m1 = testing::addMaterial(s, "b", 1500, 3e7, 0.25);
    int k = 0;
    for (auto [a, b] : {std::pair{m0, m0}, {m0, m1}, {m1, m1}}) {
      auto& c = testing::addContact(s, a, b, law, law == NormalLaw::Linear ? 0.01 + 0.01 * k : 2.0 + k);
      if (friction) testing::addFriction(c, 800.0 + 300.0 * k, 0.001 * k, 0.2 + 0.1 * k);
      if (rolling) c.rollingFriction = 0.05 + 0.05 * k;
      if (law == NormalLaw::Linear) c.normalStiffness = 2e3 * (1 + k);
      ++k;
    }
    std::vector<scene::ParticleInit> ps;
    for (std::uint64_t i = 0; i < 1200; ++i) {
      const Vec3 x(0.02 * u(i, 0), 0.02 * u(i, 1), 0.02 * u(i, 2));
      const Vec3 v(u(i, 4) - 0.5, u(i, 5) - 0.5, u(i, 6) - 0.5);
      ps.push_back(testing::particle(x, v, radius > 0.0 ? radius : 0.5e-3 + 0.5e-3 * u(i, 3), u(i, 7) < 0.4 ? m1 : m0));
    }
    testing::addParticles(s, ps);
    return s;
  }
};

// What the pass leaves per pair, for comparison.
template <class Law>
std::vector<double> results(const contact::PairList& pairs) {
  std::vector<double> out;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    if constexpr (contact::keepsLever<Law>) {
      const auto l = pairs.leversKept() ? pairs.lever[p] : contact::PairList::Lever{pairs.force[p], 0.0};
      out.insert(out.end(), {l.force.x(), l.force.y(), l.force.z(), l.lopsided});
    } else {
      out.insert(out.end(), {pairs.force[p].x(), pairs.force[p].y(), pairs.force[p].z()});
    }
    if constexpr (Law::hasHistory) out.insert(out.end(), {pairs.spring[p].x(), pairs.spring[p].y(), pairs.spring[p].z()});
    if constexpr (Law::Rolling::onOwnSpin) out.push_back(pairs.rollingLimit[p]);
    out.push_back(pairs.touches(p) ? 1.0 : 0.0);
  }
  return out;
}

// Without AVX-512 (SILODEM_WIDE undefined) both passes are one by one and the comparison is trivial;
// the splits are still checked.
template <class Law>
void checkLaw(NormalLaw law) {
#if defined(SILODEM_WIDE)
  static_assert(contact::evaluatesEightAtOnce<Law>, "the laws tested here run eight at a time");
#endif
  Packing packing(law, Law::hasHistory, Law::Rolling::active);
  auto& w = packing.sim.world();
  ASSERT_EQ(w.pairs.oneRadius, 0.0);  // mixed sizes: R* and kn per pair
  contact::clearPairActions<Law>(w.pairs);
  const contact::PairList start = w.pairs;
  const double dt = 1e-6;

  contact::ForceReport oneByOneReport;
  contact::computePairForcesOneByOne<Law, true>(w.store, w.pairs, w.params, dt, oneByOneReport, 0, w.pairs.size());
  const auto oneByOne = results<Law>(w.pairs);
  if constexpr (Law::hasHistory) {
    // The packing has the cases the comparison is meant to cover. Slip over dt adds at most about 1.5e-6 m
    // to a spring: one of 2e-5 m or more that comes out shorter by a fifth was cut back by the Coulomb
    // cap; a spring within 8° of the normal is turned by the square root, not the series.
    int capped = 0, nearlyNormal = 0;
    for (std::size_t p = 0; p < w.pairs.size(); ++p) {
      if (!w.pairs.touches(p)) continue;
      const Vec3& before = start.spring[p];
      capped += before.norm() > 2e-5 && w.pairs.spring[p].norm() < 0.8 * before.norm();
      const Vec3 d = w.store.position[w.pairs.b[p]] - w.store.position[w.pairs.a[p]];
      nearlyNormal += std::abs(before.normalized().dot(d.normalized())) > 0.99;
    }
    EXPECT_GT(capped, 50);
    EXPECT_GT(nearlyNormal, 20);
    std::printf("touching pairs cut back by the cap: %d, springs nearly along the normal: %d\n", capped, nearlyNormal);
  }

  w.pairs = start;
  contact::ForceReport report;
  contact::computePairForces<Law>(w.store, w.pairs, w.params, dt, report);
  const auto all = results<Law>(w.pairs);
  ASSERT_GT(report.pairContacts, 500);
  EXPECT_EQ(report.pairContacts, oneByOneReport.pairContacts);
  EXPECT_EQ(report.deepestParticle, oneByOneReport.deepestParticle);
  EXPECT_NEAR(report.deepestRatio, oneByOneReport.deepestRatio, 1e-14 * oneByOneReport.deepestRatio);

  // The same laws: equal within rounding. Each value against the largest of its kind in the packing
  // (a force component near zero is the difference of larger terms): 1e-12 of it, some thousand
  // roundings of the order the two passes take differently (fused multiply–adds, sums of products).
  const std::size_t stride = all.size() / w.pairs.size();
  std::vector<double> scale(stride, 0.0);
  for (std::size_t k = 0; k < all.size(); ++k) scale[k % stride] = std::max(scale[k % stride], std::abs(oneByOne[k]));
  for (std::size_t k = 0; k < all.size(); ++k)
    ASSERT_NEAR(all[k], oneByOne[k], 1e-12 * scale[k % stride]) << "pair " << k / stride << ", value " << k % stride;

  // The same pass split at other places (other lanes, other blocks): the same bits.
  for (std::size_t split : {std::size_t{1}, std::size_t{3}, std::size_t{7}, std::size_t{100}, std::size_t{257},
                            w.pairs.size() / 2}) {
    w.pairs = start;
    contact::ForceReport first, second;
    contact::computePairForces<Law>(w.store, w.pairs, w.params, dt, first, 0, split);
    contact::computePairForces<Law>(w.store, w.pairs, w.params, dt, second, split);
    EXPECT_EQ(first.pairContacts + second.pairContacts, report.pairContacts);
    EXPECT_TRUE(results<Law>(w.pairs) == all) << "split at " << split;
  }

  // Moved apart: every pair's force and spring go to zero, and it is no longer touching.
  for (auto& x : w.store.position) x *= 100.0;
  contact::ForceReport apart;
  contact::computePairForces<Law>(w.store, w.pairs, w.params, dt, apart);
  EXPECT_EQ(apart.pairContacts, 0);
  for (double v : results<Law>(w.pairs)) ASSERT_EQ(v, 0.0);
}

// The per-particle sum forms each side's torque from the pair's force and the two centres (pairTorque):
// it must be each particle's lever arm r − ξ/2 times n × f_t, summed over its pairs, for spheres of
// different sizes (rounding apart: 1e-12 of the largest torque).
TEST(PairForces, EachSidesTorqueIsItsLeverArmTimesTheFrictionForce) {
  using Law = contact::Law<contact::HkkNormal, contact::CundallTangential>;
  Packing packing(NormalLaw::Hkk, true, false);
  auto& w = packing.sim.world();
  const auto& s = w.store;
  const double dt = 1e-6;
  contact::clearPairActions<Law>(w.pairs);
  contact::ForceReport report;
  contact::computePairForces<Law>(w.store, w.pairs, w.params, dt, report);
  contact::gatherForces<Law>(w.store, w.pairs, w.wallContacts, w.walls, w.params, dt, dt, &w.wallForceSums, report);
  std::vector<Vec3> expected(s.size(), Vec3::Zero());
  int lopsided = 0;
  for (std::size_t p = 0; p < w.pairs.size(); ++p) {
    if (!w.pairs.touches(p)) continue;
    const std::uint32_t a = w.pairs.a[p], b = w.pairs.b[p];
    const Vec3 d = s.position[b] - s.position[a];
    const Vec3 n = d.normalized();
    const double overlap = s.radius[a] + s.radius[b] - d.norm();
    const Vec3& onA = w.pairs.lever[p].force;
    const Vec3 turning = n.cross(Vec3(onA - onA.dot(n) * n));
    expected[a] += (s.radius[a] - 0.5 * overlap) * turning;
    expected[b] += (s.radius[b] - 0.5 * overlap) * turning;
    lopsided += std::abs(s.radius[a] - s.radius[b]) > 0.2 * std::min(s.radius[a], s.radius[b]);
  }
  ASSERT_GT(lopsided, 100) << "the packing must have pairs of quite different sizes";
  double scale = 0.0;
  for (const Vec3& t : expected) scale = std::max(scale, t.cwiseAbs().maxCoeff());
  ASSERT_GT(scale, 0.0);
  int checked = 0;
  for (std::size_t i = 0; i < s.owned; ++i) {
    if (w.wallContacts.start[i] != w.wallContacts.start[i + 1]) continue;  // walls add torques of their own
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(s.torque[i][k], expected[i][k], 1e-12 * scale) << "particle " << i;
    ++checked;
  }
  EXPECT_GT(checked, 500);
}

// Each particle's force and torque from the pairs' actions (the per-particle sum), bit for bit.
template <class Law>
std::vector<double> sums(run::World& w, double dt) {
  contact::ForceReport report;
  contact::gatherForces<Law>(w.store, w.pairs, w.wallContacts, w.walls, w.params, dt, dt, &w.wallForceSums, report);
  std::vector<double> out;
  for (std::size_t i = 0; i < w.store.owned; ++i) {
    out.insert(out.end(), w.store.force[i].data(), w.store.force[i].data() + 3);
    if constexpr (Law::needsRotation) out.insert(out.end(), w.store.torque[i].data(), w.store.torque[i].data() + 3);
  }
  return out;
}

// Spheres of one radius: the pass that forms R* and kn once (PairList::oneRadius) gives every pair the
// bits of the pass that forms them per pair; laws with levers keep the force alone there in a large
// list (here any size), and the sum gives each particle the bits it gives from levers of lopsidedness 0.
template <class Law>
void checkOneRadius(NormalLaw law) {
  Packing packing(law, Law::hasHistory, Law::Rolling::active, 0.8e-3);
  auto& w = packing.sim.world();
  ASSERT_EQ(w.pairs.oneRadius, 0.8e-3);
  EXPECT_TRUE(w.pairs.leversKept()) << "a list this small keeps levers";
  w.pairs.forceAloneFrom = 0;
  contact::clearPairActions<Law>(w.pairs);
  if constexpr (contact::keepsLever<Law>) {
    EXPECT_EQ(w.pairs.lever.capacity(), 0u);
    EXPECT_EQ(w.pairs.force.size(), w.pairs.size());
  }
  const contact::PairList start = w.pairs;
  const double dt = 1e-6;
  contact::ForceReport formedOnce, formedPerPair;
  contact::computePairForces<Law>(w.store, w.pairs, w.params, dt, formedOnce);
  const auto once = results<Law>(w.pairs);
  const auto summedOnce = sums<Law>(w, dt);
  w.pairs = start;
  w.pairs.oneRadius = 0.0;
  contact::clearPairActions<Law>(w.pairs);
  contact::computePairForces<Law>(w.store, w.pairs, w.params, dt, formedPerPair);
  ASSERT_GT(formedOnce.pairContacts, 500);
  EXPECT_EQ(formedOnce.pairContacts, formedPerPair.pairContacts);
  EXPECT_TRUE(once == results<Law>(w.pairs));
  const auto summedPerPair = sums<Law>(w, dt);
  ASSERT_EQ(summedOnce.size(), summedPerPair.size());
  for (std::size_t k = 0; k < summedOnce.size(); ++k)
    ASSERT_EQ(std::bit_cast<std::uint64_t>(summedOnce[k]), std::bit_cast<std::uint64_t>(summedPerPair[k])) << k;
}

TEST(PairForces, OneRadiusFormedOnceGivesEachPairsOwnBits) {
  checkOneRadius<contact::Law<contact::HkkNormal, contact::CundallTangential, contact::SpinFrictionRolling>>(
      NormalLaw::Hkk);
  checkOneRadius<contact::Law<contact::HertzNormal, contact::NoTangential>>(NormalLaw::Hertz);
  checkOneRadius<contact::Law<contact::LinearNormal, contact::CundallTangential>>(NormalLaw::Linear);
}

// Particles of one material: the pair pass that reads no materials (PairList::oneMaterial) gives every
// pair the bits of the pass that reads each pair's two.
template <class Law>
void checkOneMaterial(NormalLaw law) {
  Packing packing(law, Law::hasHistory, Law::Rolling::active);
  auto& w = packing.sim.world();
  ASSERT_EQ(w.pairs.oneMaterial, -1) << "the packing mixes two materials";
  const std::int32_t second = w.store.material[0] == 0 ? 1 : 0;
  std::fill(w.store.material.begin(), w.store.material.end(), second);  // the second row and column
  w.pairs.oneMaterial = second;
  contact::clearPairActions<Law>(w.pairs);
  const contact::PairList start = w.pairs;
  const double dt = 1e-6;
  contact::ForceReport read, notRead;
  contact::computePairForces<Law>(w.store, w.pairs, w.params, dt, notRead);
  const auto once = results<Law>(w.pairs);
  w.pairs = start;
  w.pairs.oneMaterial = -1;
  contact::computePairForces<Law>(w.store, w.pairs, w.params, dt, read);
  ASSERT_GT(read.pairContacts, 500);
  EXPECT_EQ(read.pairContacts, notRead.pairContacts);
  EXPECT_TRUE(once == results<Law>(w.pairs));
}

TEST(PairForces, OneMaterialReadsNoMaterialsWithTheSameBits) {
  checkOneMaterial<contact::Law<contact::HkkNormal, contact::CundallTangential, contact::SpinFrictionRolling>>(
      NormalLaw::Hkk);
  checkOneMaterial<contact::Law<contact::LinearNormal, contact::NoTangential>>(NormalLaw::Linear);
}

TEST(PairForces, EightAtOnceMatchesOneByOneHkkFriction) {
  checkLaw<contact::Law<contact::HkkNormal, contact::CundallTangential>>(NormalLaw::Hkk);
}
TEST(PairForces, EightAtOnceMatchesOneByOneHkkFrictionRolling) {
  checkLaw<contact::Law<contact::HkkNormal, contact::CundallTangential, contact::SpinFrictionRolling>>(NormalLaw::Hkk);
}
TEST(PairForces, EightAtOnceMatchesOneByOneHertzFrictionless) {
  checkLaw<contact::Law<contact::HertzNormal, contact::NoTangential>>(NormalLaw::Hertz);
}
TEST(PairForces, EightAtOnceMatchesOneByOneLinearFriction) {
  checkLaw<contact::Law<contact::LinearNormal, contact::CundallTangential>>(NormalLaw::Linear);
}

}  // namespace
}  // namespace silodem
