// Source stages on one rank: the count the insertion rule gives (insertions at t0, t0 + Δ, t0 + 2Δ, ...,
// each topping the count up to rate × (t − t0 + Δ)), exactly while the region has room; the count and
// mass limits; radii from the distribution; no overlap at insertion; the same particles when run again;
// and the warning when the region cannot keep up with the rate. All counts are compared exactly: the
// rule is integer arithmetic once the due amounts are kept away from whole numbers (checked below).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

constexpr double kDensity = 2500.0;

// A material with a soft linear contact (kn = 1000 N/m, restitution about 0.3), no walls, and a domain
// large enough that nothing leaves it in these runs (so the particles present are the ones poured).
scene::Scene pourScene(double dt, const Vec3& gravity) {
  auto s = testing::emptyScene(dt, Vec3(-0.2, -0.2, -1.0), Vec3(0.3, 0.3, 1.0), gravity);
  const int m = testing::addMaterial(s, "m", kDensity, 1e7, 0.3);
  const double mass = kDensity * 4.0 / 3.0 * std::numbers::pi * std::pow(0.002, 3);
  auto& c = testing::addContact(s, m, m, scene::NormalLaw::Linear, 2 * 0.358 * std::sqrt(1000.0 * mass / 2));
  c.normalStiffness = 1000.0;
  return s;
}

scene::SourceAction source(const Vec3& lo, const Vec3& hi, double rate, std::int64_t count,
                           scene::RadiusDistribution radius) {
  scene::SourceAction a;
  a.name = "feed";
  a.region = {lo, hi};
  a.rate = rate;
  a.count = count;
  a.radius = std::move(radius);
  return a;
}

scene::RadiusDistribution fixedRadius(double r) {
  scene::RadiusDistribution d;
  d.min = d.max = r;
  return d;
}

void addStage(scene::Scene& s, decltype(scene::Stage::action) action) {
  scene::Stage stage;
  stage.action = std::move(action);
  s.stages.push_back(std::move(stage));
}

scene::RunAction runFor(double seconds, double settledEnergy = 0.0) {
  scene::RunAction r;
  r.duration = seconds;
  r.settledEnergy = settledEnergy;
  return r;
}

struct Particle {
  Vec3 x;
  double r, mass;
};

// The particles by id.
std::map<ParticleId, Particle> particlesOf(const run::World& w) {
  std::map<ParticleId, Particle> out;
  for (std::size_t i = 0; i < w.store.owned; ++i)
    out[w.store.id[i]] = {w.store.position[i], w.store.radius[i], w.store.mass(i)};
  return out;
}

// The smallest surface gap over all pairs (O(N²)).
double smallestGap(const run::World& w) {
  double gap = std::numeric_limits<double>::infinity();
  const auto& s = w.store;
  for (std::size_t i = 0; i < s.owned; ++i)
    for (std::size_t j = i + 1; j < s.owned; ++j)
      gap = std::min(gap, (s.position[i] - s.position[j]).norm() - s.radius[i] - s.radius[j]);
  return gap;
}

// The rule: after a run stage that ended at `step` (the source having started at `start`, inserting
// every `interval` steps), the insertions at start, start + interval, ... before `step` have happened.
std::int64_t dueCount(double rate, double dt, std::int64_t start, std::int64_t interval, std::int64_t step,
                      std::int64_t limit) {
  const std::int64_t insertions = step <= start ? 1 : (step - start - 1) / interval + 1;
  const double due = rate * static_cast<double>(insertions * interval) * dt;
  // The test keeps the due amounts away from whole numbers, so that the expected count is unambiguous.
  EXPECT_GT(std::abs(due - std::round(due)), 1e-6) << "choose a rate whose due amounts are not whole numbers";
  return std::min<std::int64_t>(limit, static_cast<std::int64_t>(std::ceil(due)));
}

// A rate of 1234/s with Δ = 0.01 s: 12.34 particles per interval (never a whole number within the
// run), radii from a two-size table; the source starts at t0 = 3.7 ms, after a first run stage, and the
// run stages end on and off the insertion times.
scene::Scene countScene() {
  auto s = pourScene(1e-5, Vec3(0, 0, -9.81));
  scene::RadiusDistribution table;
  table.kind = scene::RadiusDistribution::Kind::Table;
  table.sizes = {0.0015, 0.002};
  table.cumulative = {0.5, 1.0};
  table.min = 0.0015;
  table.max = 0.002;
  auto a = source(Vec3(0, 0, 0.40), Vec3(0.1, 0.1, 0.45), 1234.0, 100, table);
  a.interval = 0.01;
  addStage(s, runFor(0.0037));
  addStage(s, a);
  for (double t : {0.004, 0.0123, 0.01, 0.01, 0.0277, 0.01, 0.03, 0.02}) addStage(s, runFor(t));
  return s;
}

TEST(SourcePour, CountFollowsTheRateUntilTheCountLimit) {
  const scene::Scene s = countScene();
  const auto& a = std::get<scene::SourceAction>(s.stages[1].action);
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  const auto& w = sim.world();
  sim.executeStage(0);
  const std::int64_t start = w.step;
  ASSERT_EQ(start, 370);
  sim.executeStage(1);
  EXPECT_EQ(static_cast<std::int64_t>(w.store.owned), 13) << "the first insertion, at once: ceil(12.34)";
  bool reachedLimit = false;
  for (std::size_t k = 2; k < s.stages.size(); ++k) {
    sim.executeStage(k);
    const std::int64_t expected = dueCount(a.rate, s.simulation.dt, start, 1000, w.step, a.count);
    EXPECT_EQ(static_cast<std::int64_t>(w.store.owned), expected) << "after stage " << k + 1 << ", t = " << w.time();
    reachedLimit |= expected == a.count;
  }
  EXPECT_TRUE(reachedLimit) << "the run must reach the count limit";
  EXPECT_EQ(w.removedCount, 0);
  // Radii come from the table, both sizes.
  std::map<double, int> sizes;
  for (const auto& [id, p] : particlesOf(w)) ++sizes[p.r];
  ASSERT_EQ(sizes.size(), 2u);
  EXPECT_GT(sizes[0.0015], 20);
  EXPECT_GT(sizes[0.002], 20);
}

TEST(SourcePour, SameParticlesWhenRunAgain) {
  const scene::Scene s = countScene();
  std::map<ParticleId, Particle> first;
  for (int run = 0; run < 2; ++run) {
    parallel::Context context;
    run::Simulation sim(s, context, {.quiet = true});
    for (std::size_t k = 0; k < s.stages.size(); ++k) sim.executeStage(k);
    const auto now = particlesOf(sim.world());
    ASSERT_EQ(now.size(), 100u);
    if (run == 0) {
      first = now;
      continue;
    }
    for (const auto& [id, p] : now) {
      ASSERT_TRUE(first.count(id)) << "id " << id;
      EXPECT_EQ(first[id].x, p.x) << "id " << id;  // bit for bit
      EXPECT_EQ(first[id].r, p.r) << "id " << id;
    }
  }
}

// 300 grains of 2 mm poured into a 4 cm box, with friction and rolling resistance; the source's stage only.
scene::Scene frictionalPourIntoBox() {
  auto s = testing::emptyScene(2e-5, Vec3(-0.01, -0.01, -0.01), Vec3(0.05, 0.05, 0.2), Vec3(0, 0, -9.81));
  const int m = testing::addMaterial(s, "m", kDensity, 1e7, 0.3);
  auto& c = testing::addContact(s, m, m, scene::NormalLaw::Hkk, 2.0);
  testing::addFriction(c, 1000.0, 0.0, 0.4);
  c.rollingFriction = 0.1;
  testing::addBox(s, m, Vec3(0, 0, 0), Vec3(0.04, 0.04, 0.19));
  addStage(s, source(Vec3(0.003, 0.003, 0.1), Vec3(0.037, 0.037, 0.15), 3000.0, 300, fixedRadius(0.002)));
  return s;
}

// The skin decides only which pairs and walls are candidates, and when the lists are rebuilt, not the
// forces: grains poured into a box with friction and rolling resistance end bit for bit the same with a
// skin a tenth of the default, the default (0.4 mm) and five times it (more apart candidates, grains in
// flight with candidates or without, rebuilds at other steps). Nothing leaves the domain, which would go
// at a rebuild.
TEST(SourcePour, TheSkinChangesNoBits) {
  std::map<ParticleId, std::array<Vec3, 3>> first;
  for (const double skin : {0.04e-3, 0.4e-3, 2e-3}) {
    auto s = frictionalPourIntoBox();
    s.simulation.skin = skin;
    addStage(s, runFor(0.5));
    parallel::Context context;
    run::Simulation sim(s, context, {.quiet = true});
    for (std::size_t k = 0; k < s.stages.size(); ++k) sim.executeStage(k);
    const auto& st = sim.world().store;
    ASSERT_EQ(st.owned, 300u);
    ASSERT_GT(sim.world().pairContactCount, 300) << "a bed";
    for (std::size_t i = 0; i < st.owned; ++i) {
      const std::array<Vec3, 3> state{st.position[i], st.velocity[i], st.angularVelocity[i]};
      if (skin == 0.04e-3) {
        first[st.id[i]] = state;
        continue;
      }
      ASSERT_TRUE(first.count(st.id[i]));
      EXPECT_EQ(first[st.id[i]][0], state[0]) << "skin " << skin << ", id " << st.id[i];
      EXPECT_EQ(first[st.id[i]][1], state[1]) << "skin " << skin << ", id " << st.id[i];
      EXPECT_EQ(first[st.id[i]][2], state[2]) << "skin " << skin << ", id " << st.id[i];
    }
  }
}

// The blocks of eight the sum flags as in flight (kicked without reading their forces: PairList::
// inFlightBlocks) hold only grains in flight (no pair touched since the build, no wall candidate) whose
// forces and torques are zero, through a pour into a box with friction and rolling resistance: while the
// grains fall (many flagged) and once a bed has formed.
TEST(SourcePour, GrainsFlaggedInFlightHaveNoForce) {
  auto s = frictionalPourIntoBox();
  for (int k = 0; k < 25; ++k) addStage(s, runFor(0.02));
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  std::size_t mostFlagged = 0;
  for (std::size_t k = 0; k < s.stages.size(); ++k) {
    sim.executeStage(k);
    const auto& w = sim.world();
    std::size_t flagged = 0;
    for (std::size_t b = 0; 8 * b < w.store.owned; ++b) {
      if (b / 64 >= w.pairs.inFlightBlocks.size() || !(w.pairs.inFlightBlocks[b / 64] >> (b % 64) & 1)) continue;
      ++flagged;
      for (std::size_t i = 8 * b; i < std::min<std::size_t>(8 * b + 8, w.store.owned); ++i) {
        EXPECT_EQ(w.pairs.start[i], w.pairs.activeEnd[i]) << "stage " << k << ", slot " << i;
        EXPECT_EQ(w.wallContacts.start[i], w.wallContacts.start[i + 1]) << "stage " << k << ", slot " << i;
        EXPECT_EQ(w.store.force[i], Vec3::Zero()) << "stage " << k << ", slot " << i;
        EXPECT_EQ(w.store.torque[i], Vec3::Zero()) << "stage " << k << ", slot " << i;
      }
    }
    mostFlagged = std::max(mostFlagged, flagged);
  }
  EXPECT_GE(mostFlagged, 10u) << "grains in flight";
  EXPECT_GT(sim.world().pairContactCount, 300) << "a bed";
}

// Round numbers, as scenes write them: 100/s with Δ = 0.01 s is one particle per insertion, exactly.
// (rate × elapsed is not exact in binary: 100 × (3000 × 1e-5) = 3.0000000000000004, which must not
// count as a fourth particle due.)
TEST(SourcePour, WholeParticlesPerIntervalAreNotRoundedUp) {
  auto s = pourScene(1e-5, Vec3(0, 0, -9.81));
  auto a = source(Vec3(0, 0, 0.40), Vec3(0.1, 0.1, 0.45), 100.0, 1000, fixedRadius(0.002));
  a.interval = 0.01;
  addStage(s, a);
  for (int k = 0; k < 12; ++k) addStage(s, runFor(0.01));
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.executeStage(0);
  EXPECT_EQ(sim.world().store.owned, 1u);
  for (std::size_t k = 1; k < s.stages.size(); ++k) {
    sim.executeStage(k);
    EXPECT_EQ(sim.world().store.owned, std::max<std::size_t>(1, k)) << "after stage " << k + 1;
  }
}

// Without gravity every particle keeps the source's velocity and no two ever touch, so the distances
// between particles stay what they were at insertion (up to rounding, about 1e-13 m over these steps:
// far below any gap placement leaves, which is continuous random). A smallest gap >= 0 at the end thus
// means no insertion overlapped. The region is crowded: 30 particles of 1-2 mm radius per insertion in
// a 2 cm cube (6 % by volume), with the previous insertion's particles, moved down 1 cm, still in its
// lower half: candidates are rejected, by new and by earlier particles, and the check has teeth.
TEST(SourcePour, NoOverlapAtInsertion) {
  auto s = pourScene(1e-5, Vec3::Zero());
  scene::RadiusDistribution uniform;
  uniform.kind = scene::RadiusDistribution::Kind::Uniform;
  uniform.min = 0.001;
  uniform.max = 0.002;
  auto a = source(Vec3(0, 0, 0), Vec3(0.02, 0.02, 0.02), 1500.0, 150, uniform);
  a.velocity = Vec3(0, 0, -0.5);
  a.interval = 0.02;
  addStage(s, a);
  addStage(s, runFor(0.1));
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.executeStage(0);
  const auto& w = sim.world();
  EXPECT_EQ(w.store.owned, 30u);
  EXPECT_GE(smallestGap(w), 0.0) << "at the first insertion";
  for (const auto& [id, p] : particlesOf(w))
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(p.x[k] - p.r, a.region.min[k]) << "whole spheres inside the region";
      EXPECT_LE(p.x[k] + p.r, a.region.max[k]) << "whole spheres inside the region";
    }
  ::testing::internal::CaptureStderr();
  sim.executeStage(1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  // Insertions at 0, 0.02, ..., 0.08 s: 30 each, all placed at once (no warning).
  EXPECT_EQ(w.store.owned, 150u);
  EXPECT_GE(smallestGap(w), 0.0);
  EXPECT_EQ(w.contactCount, 0) << "no contact ever formed";
  for (const auto& [id, p] : particlesOf(w)) {
    EXPECT_GE(p.r, uniform.min);
    EXPECT_LE(p.r, uniform.max);
  }
}

// mass_rate 0.05 kg/s, Δ = 0.01 s, a 2.2 g limit: each insertion tops the poured mass up to
// 0.05 × (t − t0 + Δ) kg, the last particle crossing it; the limit stops the pour at the first particle
// that reaches 2.2 g (during the fifth insertion, due 2.5 g).
TEST(SourcePour, MassRateAndMassLimit) {
  auto s = pourScene(1e-5, Vec3(0, 0, -9.81));
  scene::RadiusDistribution uniform;
  uniform.kind = scene::RadiusDistribution::Kind::Uniform;
  uniform.min = 0.0015;
  uniform.max = 0.002;
  auto a = source(Vec3(0, 0, 0.40), Vec3(0.1, 0.1, 0.45), 0.05, 0, uniform);
  a.rateIsMass = true;
  a.mass = 0.0022;
  a.interval = 0.01;
  addStage(s, a);
  for (int k = 0; k < 6; ++k) addStage(s, runFor(0.01));
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  const auto& w = sim.world();
  auto check = [&](int insertions) {
    const auto ps = particlesOf(w);
    ASSERT_FALSE(ps.empty());
    double total = 0;
    for (const auto& [id, p] : ps) total += p.mass;
    const double lastMass = ps.rbegin()->second.mass;  // the highest id: the last one poured
    const double target = std::min(a.mass, a.rate * insertions * a.interval);
    EXPECT_GE(total, target) << insertions << " insertions";
    EXPECT_LT(total - lastMass, target) << insertions << " insertions: one particle too many";
    for (const auto& [id, p] : ps) {
      EXPECT_GE(p.r, uniform.min);
      EXPECT_LE(p.r, uniform.max);
    }
  };
  // The source inserts at once, then at the start of each run stage after the first (each stage ends
  // at the step the next insertion is due): after stage k, max(1, k) insertions.
  sim.executeStage(0);
  check(1);
  for (int k = 1; k <= 6; ++k) {
    sim.executeStage(static_cast<std::size_t>(k));
    check(std::max(1, k));
  }
  EXPECT_EQ(w.removedCount, 0);
}

// A 4.5 mm cube holds one sphere of radius 2 mm (centres within a 0.5 mm cube), and a sphere falls
// clear of it only after about 0.03 s: a rate of 1000/s cannot be met. The source warns once and the
// count falls behind the rule's 10 per insertion.
TEST(SourcePour, WarnsWhenBehindItsRate) {
  auto s = pourScene(1e-5, Vec3(0, 0, -9.81));
  auto a = source(Vec3(0, 0, 0.4), Vec3(0.0045, 0.0045, 0.4045), 1000.0, 50, fixedRadius(0.002));
  a.name = "tiny";
  a.interval = 0.01;
  addStage(s, runFor(0.001));
  addStage(s, a);
  addStage(s, runFor(0.05));
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.executeStage(0);
  ::testing::internal::CaptureStderr();
  sim.executeStage(1);
  sim.executeStage(2);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("silodem: warning: t = 0.001 s: source 'tiny' (stage 2) is behind its rate"), std::string::npos)
      << err;
  EXPECT_EQ(err.find("behind its rate", err.find("behind its rate") + 1), std::string::npos) << "warned once: " << err;
  const auto n = static_cast<std::int64_t>(sim.world().store.owned);
  EXPECT_GE(n, 1);
  EXPECT_LE(n, 5) << "at most one per insertion (5 insertions)";
}

}  // namespace
}  // namespace silodem
