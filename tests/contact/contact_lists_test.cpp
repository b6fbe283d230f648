// Link-cell contact search against brute force, wall features, and what a frictionless scene stores.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <tuple>

#include "silodem/core/random.hpp"
#include "silodem/run/simulation.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

using scene::NormalLaw;

// Random polydisperse packings (radii 1:5 and 1:1.2, some overlapping): the touching pairs the kernel
// counts and the candidate list must equal a brute-force O(N²) search, pair for pair; the link cells of
// 1:1.2 also in a wide flat box, whose x-y layers are numbered in bands (CellGrid::cellIndex).
TEST(ContactSearch, MatchesBruteForceOnPolydispersePackings) {
  struct Box {
    Vec3 size;
    std::uint64_t count;
    bool banded;
  };
  for (const Box box : {Box{Vec3(0.03, 0.02, 0.025), 1500, false}, Box{Vec3(0.2, 0.06, 0.004), 4800, true}})
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    for (double smallest : {0.2e-3, 0.83e-3}) {
      if (box.banded && smallest < 0.5e-3) continue;  // levels of cells, numbered on their own
      auto s = testing::emptyScene(1e-6, Vec3(0, 0, 0), box.size);
      const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
      testing::addContact(s, m, m, NormalLaw::Hertz);
      std::vector<scene::ParticleInit> ps;
      for (std::uint64_t k = 0; k < box.count; ++k) {
        auto u = [&](std::uint64_t d) { return randomUniform(seed, RandomPurpose::RandomFill, k, d); };
        const Vec3 x(box.size.x() * u(0), box.size.y() * u(1), box.size.z() * u(2));
        ps.push_back(testing::particle(x, Vec3::Zero(), smallest + (1e-3 - smallest) * u(3), m));
      }
      testing::addParticles(s, ps);
      parallel::Context context;
      run::Simulation sim(s, context);
      sim.executeStage(0);
      sim.world().rebuild();
      const auto& w = sim.world();
      const auto& st = w.store;
      ASSERT_EQ(w.grid.rowsPerBand() < w.grid.dims()[1], box.banded) << w.grid.dims()[0] << " x " << w.grid.dims()[1];
      std::set<std::pair<ParticleId, ParticleId>> touching, candidates;
      for (std::size_t i = 0; i < st.size(); ++i)
        for (std::size_t j = i + 1; j < st.size(); ++j) {
          const double d = (st.position[i] - st.position[j]).norm();
          const auto key = std::minmax(st.id[i], st.id[j]);
          if (d < st.radius[i] + st.radius[j]) touching.insert(key);
          if (d < st.radius[i] + st.radius[j] + w.skin) candidates.insert(key);
        }
      std::set<std::pair<ParticleId, ParticleId>> found;
      for (std::size_t p = 0; p < w.pairs.size(); ++p) {
        const auto key = std::make_pair(st.id[w.pairs.a[p]], st.id[w.pairs.b[p]]);
        EXPECT_LT(key.first, key.second) << "pairs are stored lower id first";
        found.insert(key);
      }
      EXPECT_EQ(found, candidates);
      EXPECT_EQ(found.size(), w.pairs.size()) << "no pair twice";
      ASSERT_GT(touching.size(), 100u);
      // The force pass counts exactly the touching pairs (called directly: random packings overlap
      // deeper than the run's safety check allows).
      contact::ForceReport report;
      contact::clearPairActions<contact::Law<contact::HertzNormal, contact::NoTangential>>(sim.world().pairs);
      contact::computePairForces<contact::Law<contact::HertzNormal, contact::NoTangential>>(
          sim.world().store, sim.world().pairs, sim.world().params, 0.0, report);
      EXPECT_EQ(static_cast<std::size_t>(report.pairContacts), touching.size());
    }
  }
}

// The per-particle partner lists are in partner-id order: the canonical summation order. Among 800
// spheres a few of 2.5 times the radius have more partners than the few sorted by counting (16).
TEST(ContactSearch, PartnersAreSortedById) {
  auto s = testing::emptyScene(1e-6, Vec3(0, 0, 0), Vec3(0.02, 0.02, 0.02));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  testing::addContact(s, m, m, NormalLaw::Hertz);
  std::vector<scene::ParticleInit> ps;
  for (std::uint64_t k = 0; k < 800; ++k) {
    auto u = [&](std::uint64_t d) { return randomUniform(7, RandomPurpose::RandomFill, k, d); };
    ps.push_back(
        testing::particle(Vec3(0.02 * u(0), 0.02 * u(1), 0.02 * u(2)), Vec3::Zero(), k % 80 == 0 ? 2.5e-3 : 1e-3, m));
  }
  testing::addParticles(s, ps);
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  sim.world().rebuild();
  const auto& w = sim.world();
  std::size_t many = 0, few = 0;
  for (std::size_t i = 0; i < w.store.size(); ++i) {
    ++(w.pairs.start[i + 1] - w.pairs.start[i] > 16 ? many : few);
    ParticleId previous = 0;
    for (std::uint32_t k = w.pairs.start[i]; k < w.pairs.start[i + 1]; ++k) {
      const contact::PairSide side = w.pairs.entries[k];
      const ParticleId partner = w.store.id[w.pairs.partnerOf(side)];
      EXPECT_TRUE(k == w.pairs.start[i] || partner > previous);
      previous = partner;
    }
  }
  EXPECT_GT(many, 0u) << "no particle with more than 16 partners";
  EXPECT_GT(few, 0u);
}

// The per-particle sum reads only the active parts of the entries (PairList::activeEnd). A gas of
// spheres (a lattice 2.2 radii apart, velocities up to 0.5 m/s each way) collides for 4,000 steps, so
// that pairs begin and stop touching between rebuilds; every 100 steps: each active part in partner-id
// order, every touching pair's two entries in active parts, each particle's entries its own, some
// entries left out (what the sum saves) and, at some check, more active than at the last (pairs moved
// in); and each particle's force the same bits as the sum over all its entries in partner-id order.
TEST(ContactSearch, ActivePartsHoldEveryTouchingPairInPartnerOrder) {
  const double R = 1e-3;
  auto s = testing::emptyScene(2e-7, Vec3(-0.01, -0.01, -0.01), Vec3(0.03, 0.03, 0.03));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  testing::addContact(s, m, m, NormalLaw::Hertz);
  std::vector<scene::ParticleInit> ps;
  std::uint64_t k = 0;
  for (int x = 0; x < 9; ++x)
    for (int y = 0; y < 9; ++y)
      for (int z = 0; z < 9; ++z, ++k) {
        auto u = [&](std::uint64_t d) { return randomUniform(5, RandomPurpose::RandomFill, k, d) - 0.5; };
        ps.push_back(testing::particle(Vec3(x, y, z) * 2.2 * R, Vec3(u(0), u(1), u(2)), R, m));
      }
  testing::addParticles(s, ps);
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  auto& w = sim.world();
  std::size_t lastActive = 0, grewAt = 0, leftOut = 0;
  const std::int64_t rebuildsBefore = w.rebuildCount;
  for (int check = 1; check <= 40; ++check) {
    sim.advanceSteps(100);
    const auto& pairs = w.pairs;
    const auto& st = w.store;
    std::vector<std::uint8_t> sidesActive(pairs.size(), 0);
    std::size_t active = 0;
    for (std::uint32_t x = 0; x < st.size(); ++x) {
      ASSERT_LE(pairs.activeEnd[x], pairs.start[x + 1]);
      for (std::uint32_t e = pairs.start[x]; e < pairs.start[x + 1]; ++e) {
        const contact::PairSide side = pairs.entries[e];
        ASSERT_EQ(side.isSecond() ? pairs.b[side.pair()] : pairs.a[side.pair()], x) << "an entry of another particle";
        if (e < pairs.activeEnd[x]) {
          ++sidesActive[side.pair()];
          ++active;
          if (e > pairs.start[x])
            EXPECT_LT(st.id[pairs.partnerOf(pairs.entries[e - 1])], st.id[pairs.partnerOf(side)]) << "out of partner order";
        }
      }
    }
    for (std::size_t p = 0; p < pairs.size(); ++p)
      if (pairs.touches(p)) EXPECT_EQ(sidesActive[p], 2) << "a touching pair outside an active part";
    leftOut += pairs.entries.size() - active;
    if (active > lastActive && lastActive > 0) grewAt = static_cast<std::size_t>(check);
    lastActive = active;
    // The force: the sum over all entries, in partner-id order, gives the same bits.
    for (std::uint32_t i = 0; i < st.owned; ++i) {
      std::vector<contact::PairSide> all(pairs.entries.begin() + pairs.start[i], pairs.entries.begin() + pairs.start[i + 1]);
      std::sort(all.begin(), all.end(), [&](auto l, auto r) { return st.id[pairs.partnerOf(l)] < st.id[pairs.partnerOf(r)]; });
      Vec3 f = Vec3::Zero();
      for (const auto side : all) f += side.sign() * pairs.force[side.pair()];
      ASSERT_EQ(f, st.force[i]) << "particle " << st.id[i];
    }
  }
  EXPECT_GT(w.rebuildCount, rebuildsBefore + 2) << "the lists were rebuilt between checks";
  EXPECT_GT(leftOut, 0u) << "no entry was ever left out";
  EXPECT_GT(grewAt, 0u) << "no pair was ever moved into an active part";
}

// Springs saved by particle id come out sorted by (lower id, higher id) and (particle, wall), and are
// restored onto the same contacts after the store is reordered and the lists rebuilt; contacts without
// a spring get zero.
TEST(Springs, SavedByIdAndRestoredOntoTheSameContactsAfterReordering) {
  auto s = testing::emptyScene(1e-6, Vec3(0, 0, 0), Vec3(0.02, 0.02, 0.02));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  testing::addContact(s, m, m, NormalLaw::Hertz);
  testing::addBox(s, m, Vec3(0, 0, 0), Vec3(0.02, 0.02, 0.02));
  std::vector<scene::ParticleInit> ps;
  for (std::uint64_t k = 0; k < 900; ++k) {
    auto u = [&](std::uint64_t d) { return randomUniform(11, RandomPurpose::RandomFill, k, d); };
    ps.push_back(testing::particle(Vec3(0.02 * u(0), 0.02 * u(1), 0.02 * u(2)), Vec3::Zero(), 0.8e-3, m));
  }
  testing::addParticles(s, ps);
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  auto& w = sim.world();
  w.rebuild();
  auto& st = w.store;
  // A spring for two pairs in three and every other wall contact, each a function of its ids.
  auto pairSpring = [](ParticleId a, ParticleId b) {
    return (a + b) % 3 == 0 ? Vec3(Vec3::Zero()) : Vec3(double(a), double(b), 1.0);
  };
  auto wallSpring = [](ParticleId i, std::uint32_t wall) {
    return (i + wall) % 2 == 0 ? Vec3(Vec3::Zero()) : Vec3(double(i), double(wall), 2.0);
  };
  w.pairs.spring.resize(w.pairs.size());
  std::size_t pairSprings = 0, wallSprings = 0;
  for (std::size_t p = 0; p < w.pairs.size(); ++p) {
    w.pairs.spring[p] = pairSpring(st.id[w.pairs.a[p]], st.id[w.pairs.b[p]]);
    pairSprings += !w.pairs.spring[p].isZero(0.0);
  }
  w.wallContacts.spring.resize(w.wallContacts.wall.size());
  for (std::size_t i = 0; i < st.size(); ++i)
    for (std::uint32_t k = w.wallContacts.start[i]; k < w.wallContacts.start[i + 1]; ++k) {
      w.wallContacts.spring[k] = wallSpring(st.id[i], w.wallContacts.wall[k]);
      wallSprings += !w.wallContacts.spring[k].isZero(0.0);
    }
  ASSERT_GT(pairSprings, 500u);
  ASSERT_GT(wallSprings, 20u);

  const auto saved = contact::saveSprings(st, w.pairs, w.wallContacts);
  ASSERT_EQ(saved.pairs.size(), pairSprings);
  ASSERT_EQ(saved.walls.size(), wallSprings);
  for (std::size_t k = 0; k < saved.pairs.size(); ++k) {
    EXPECT_EQ(saved.pairs[k].spring, pairSpring(saved.pairs[k].a, saved.pairs[k].b));
    if (k > 0) {
      EXPECT_LT(std::tie(saved.pairs[k - 1].a, saved.pairs[k - 1].b), std::tie(saved.pairs[k].a, saved.pairs[k].b));
    }
  }
  for (std::size_t k = 0; k < saved.walls.size(); ++k) {
    EXPECT_EQ(saved.walls[k].spring, wallSpring(saved.walls[k].particle, saved.walls[k].wall));
    if (k > 0) {
      EXPECT_LT(std::tie(saved.walls[k - 1].particle, saved.walls[k - 1].wall),
                std::tie(saved.walls[k].particle, saved.walls[k].wall));
    }
  }

  // The store reversed, the lists rebuilt, the springs restored: each contact gets its own back.
  std::vector<std::uint32_t> reversed(st.owned);
  for (std::uint32_t k = 0; k < st.owned; ++k) reversed[k] = static_cast<std::uint32_t>(st.owned - 1 - k);
  st.permute(reversed);
  w.grid.bin(st.position);
  contact::buildPairList(st, w.grid, w.skin, w.pairs);
  contact::buildWallList(st, w.grid, w.walls, w.skin, w.wallContacts);
  contact::restoreSprings(st, saved, w.pairs, w.wallContacts);
  for (std::size_t p = 0; p < w.pairs.size(); ++p)
    EXPECT_EQ(w.pairs.spring[p], pairSpring(st.id[w.pairs.a[p]], st.id[w.pairs.b[p]])) << "pair " << p;
  for (std::size_t i = 0; i < st.size(); ++i)
    for (std::uint32_t k = w.wallContacts.start[i]; k < w.wallContacts.start[i + 1]; ++k)
      EXPECT_EQ(w.wallContacts.spring[k], wallSpring(st.id[i], w.wallContacts.wall[k])) << "particle " << st.id[i];

  // Ids far apart (as after many removals), in the same order: the saved springs are then found by a
  // binary search, not a table over the ids' range; the same springs again.
  constexpr ParticleId spread = 1000;
  auto sparse = saved;
  for (auto& spring : sparse.pairs) spring.a *= spread, spring.b *= spread;
  for (auto& spring : sparse.walls) spring.particle *= spread;
  for (auto& id : st.id) id *= spread;
  contact::restoreSprings(st, sparse, w.pairs, w.wallContacts);
  for (std::size_t p = 0; p < w.pairs.size(); ++p)
    EXPECT_EQ(w.pairs.spring[p], pairSpring(st.id[w.pairs.a[p]] / spread, st.id[w.pairs.b[p]] / spread)) << "pair " << p;
  for (std::size_t i = 0; i < st.size(); ++i)
    for (std::uint32_t k = w.wallContacts.start[i]; k < w.wallContacts.start[i + 1]; ++k)
      EXPECT_EQ(w.wallContacts.spring[k], wallSpring(st.id[i] / spread, w.wallContacts.wall[k]))
          << "particle " << st.id[i];
}

// Springs that migrated in are appended after a rank's own, which are in order: sorting with that
// head merges the tail in, and gives what sorting them all gives, with and without rolling springs
// beside them (heads of none, some and all; ties between head and tail included).
TEST(Springs, SortedWithASortedHeadAsSortedWhole) {
  for (const bool rolling : {false, true})
    for (const std::size_t head : {0u, 1u, 300u, 999u, 1000u}) {
      contact::SavedSprings saved;
      for (std::uint64_t k = 0; k < 1000; ++k) {
        auto u = [&](std::uint64_t d) { return static_cast<ParticleId>(200 * randomUniform(5, RandomPurpose::RandomFill, k, d)); };
        const ParticleId a = u(0), b = a + 1 + u(1);
        saved.pairs.push_back({a, b, Vec3(double(k), 0, 0)});
        saved.walls.push_back({a, static_cast<std::uint32_t>(u(2) % 6), Vec3(0, double(k), 0)});
        if (rolling) {
          saved.pairRolling.push_back(Vec3(double(k), 1, 0));
          saved.wallRolling.push_back(Vec3(double(k), 2, 0));
        }
      }
      contact::SavedSprings whole = saved;
      contact::sortSprings(whole);
      contact::SavedSprings headFirst = saved;
      // the head sorted on its own, as a rank's saved springs are
      contact::SavedSprings ownHead;
      ownHead.pairs.assign(saved.pairs.begin(), saved.pairs.begin() + head);
      ownHead.walls.assign(saved.walls.begin(), saved.walls.begin() + head);
      if (rolling) {
        ownHead.pairRolling.assign(saved.pairRolling.begin(), saved.pairRolling.begin() + head);
        ownHead.wallRolling.assign(saved.wallRolling.begin(), saved.wallRolling.begin() + head);
      }
      contact::sortSprings(ownHead);
      std::copy(ownHead.pairs.begin(), ownHead.pairs.end(), headFirst.pairs.begin());
      std::copy(ownHead.walls.begin(), ownHead.walls.end(), headFirst.walls.begin());
      std::copy(ownHead.pairRolling.begin(), ownHead.pairRolling.end(), headFirst.pairRolling.begin());
      std::copy(ownHead.wallRolling.begin(), ownHead.wallRolling.end(), headFirst.wallRolling.begin());
      contact::sortSprings(headFirst, head, head);
      ASSERT_EQ(headFirst.pairs.size(), whole.pairs.size());
      for (std::size_t k = 0; k < whole.pairs.size(); ++k) {
        EXPECT_EQ(std::tie(headFirst.pairs[k].a, headFirst.pairs[k].b), std::tie(whole.pairs[k].a, whole.pairs[k].b))
            << "head " << head << ", pair " << k;
        EXPECT_EQ(std::tie(headFirst.walls[k].particle, headFirst.walls[k].wall),
                  std::tie(whole.walls[k].particle, whole.walls[k].wall))
            << "head " << head << ", wall spring " << k;
        if (rolling) {  // each rolling spring beside its own spring (k in its first coefficient)
          EXPECT_EQ(headFirst.pairRolling[k][0], headFirst.pairs[k].spring[0]);
          EXPECT_EQ(headFirst.wallRolling[k][0], headFirst.walls[k].spring[1]);
        }
      }
    }
}

// A frictionless scene stores no tangential history and no rotation state, even with contacts.
TEST(OnlyWhatTheSceneCallsFor, FrictionlessSceneAllocatesNoHistoryOrRotation) {
  auto s = testing::emptyScene(1e-5, Vec3(-0.05, -0.05, -0.01), Vec3(0.05, 0.05, 0.1), Vec3(0, 0, -9.81));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  testing::addContact(s, m, m, NormalLaw::Hkk, 0.1);
  testing::addWall(s, "floor", m, {{-0.05, -0.05, 0}, {0.05, -0.05, 0}, {0.05, 0.05, 0}, {-0.05, 0.05, 0}});
  std::vector<scene::ParticleInit> ps;
  for (int k = 0; k < 200; ++k)
    ps.push_back(testing::particle(Vec3(-0.04 + 0.0039 * (k % 20), -0.02 + 0.0039 * (k / 20 % 10), 0.00195),
                                   Vec3::Zero(), 0.002, m, Vec3(1, 2, 3)));
  testing::addParticles(s, ps);
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  sim.advanceSteps(10);
  const auto& w = sim.world();
  ASSERT_GT(w.contactCount, 300) << "the test needs pair and wall contacts";
  EXPECT_EQ(w.pairs.spring.capacity(), 0u);
  EXPECT_EQ(w.wallContacts.spring.capacity(), 0u);
  EXPECT_EQ(w.pairs.action.capacity(), 0u);
  EXPECT_EQ(w.pairs.lever.capacity(), 0u);
  EXPECT_EQ(w.store.angularVelocity.capacity(), 0u);
  EXPECT_EQ(w.store.torque.capacity(), 0u);
  EXPECT_STREQ(sim.lawName(), "hkk+none");
}

// A sphere pressed onto the shared vertex of a pyramid's apex region gets one contact; one pressed
// on a concave corner (floor and side wall) gets two.
// The wall candidates against every particle and wall tested alike (centre less than r + skin from the
// wall, not farther behind its plane than the skin): tilted walls (the cells visited are a slab across
// each wall's box), walls along the axes, particles beyond the grid (in its border cells), and both
// ways of visiting a wall's cells (its box's rows, or the occupied cells when there are fewer), on a
// grid numbered x, y, z and on one numbered in bands.
TEST(WallContacts, CandidatesMatchBruteForce) {
  const Vec3 low(0, 0, 0), high(0.1, 0.08, 0.12);
  const double skin = 0.4e-3;
  std::vector<geometry::Wall> walls;
  walls.emplace_back(std::vector<Vec3>{{0, 0, 0}, {0.1, 0, 0}, {0.1, 0.08, 0}, {0, 0.08, 0}}, 0, true);  // floor
  walls.emplace_back(std::vector<Vec3>{{0, 0, 0}, {0, 0.08, 0}, {0, 0.08, 0.12}, {0, 0, 0.12}}, 0, true);  // x = 0
  walls.emplace_back(std::vector<Vec3>{{0, 0.01, 0.02}, {0.1, 0.01, 0.02}, {0.1, 0.07, 0.1}}, 0, true);  // n_x = 0
  walls.emplace_back(std::vector<Vec3>{{0.01, 0, 0.11}, {0.09, 0.08, 0.01}, {0.02, 0.07, 0.09}}, 0, true);
  walls.emplace_back(std::vector<Vec3>{{0.1, 0, 0}, {0, 0.08, 0.05}, {0.1, 0.08, 0.12}, {0.1, 0, 0.12}}, 0, true);
  walls.emplace_back(std::vector<Vec3>{{0.03, 0.03, 0.03}, {0.06, 0.03, 0.03}, {0.06, 0.06, 0.06}}, 0, true);
  std::size_t byBoxes = 0, byOccupied = 0;  // walls visited each way, over the beds and grids
  for (const std::size_t count : {60u, 100000u}) {
    particles::ParticleStore st;
    st.setDensity(0, 2500.0);
    for (std::uint64_t k = 0; k < count; ++k) {
      auto u = [&](std::uint64_t d) { return randomUniform(9, RandomPurpose::RandomFill, k, d); };
      Vec3 x(-0.003 + 0.106 * u(0), -0.003 + 0.086 * u(1), -0.003 + 0.126 * u(2));  // a few beyond the grid
      if (k % 20 == 0) x = Vec3(-0.03 + 0.16 * u(0), -0.03 + 0.14 * u(1), -0.03 + 0.18 * u(2));
      if (k % 5 >= 2) {  // most near a wall: a point of it, moved off its plane by up to 4 mm either way
        const auto& v = walls[k % walls.size()].vertices();
        const double a = u(4), b = u(5) * (1.0 - a);
        x = v[0] + a * (v[1] - v[0]) + b * (v[2] - v[0]) + (8e-3 * u(6) - 4e-3) * walls[k % walls.size()].normal();
      }
      st.add(k, x, Vec3::Zero(), Vec3::Zero(), 1e-3 + 1e-3 * u(3), 2500.0, 0);
    }
    for (const double edge : {4e-3 + skin, 1.5e-3}) {  // the finer grid's x-y layers numbered in bands
    geometry::CellGrid grid(low, high, edge);
    ASSERT_EQ(grid.rowsPerBand() < grid.dims()[1], edge < 4e-3) << edge;
    grid.bin(st.position);
    // As buildWallList chooses: a wall's box of cells, or the occupied cells when fewer than its rows.
    std::size_t byBox = 0;
    for (const auto& wall : walls) {
      const Vec3 reach = Vec3::Constant(2e-3 + skin);
      const auto lo = grid.cellCoordinates(wall.boundsMin() - reach), hi = grid.cellCoordinates(wall.boundsMax() + reach);
      byBox += std::size_t(hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1) <= grid.occupiedCount();
    }
    // the dense bed visits every wall by its box's rows (the particles beyond the grid in the border cells
    // with them); the sparse one mostly by the occupied cells
    if (count > 1000) EXPECT_EQ(byBox, walls.size());
    byBoxes += byBox;
    byOccupied += walls.size() - byBox;
    contact::WallList list;
    contact::buildWallList(st, grid, walls, skin, list);
    std::set<std::pair<std::uint32_t, std::uint32_t>> expected, found;
    for (std::uint32_t i = 0; i < st.size(); ++i) {
      for (std::uint32_t w = 0; w < walls.size(); ++w) {
        const auto closest = walls[w].closestPoint(st.position[i]);
        const double limit = st.radius[i] + skin;
        if (closest.signedHeight > -skin && (closest.point - st.position[i]).squaredNorm() < limit * limit)
          expected.insert({i, w});
      }
      for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k) found.insert({i, list.wall[k]});
    }
    EXPECT_EQ(found, expected) << count << " particles";
    EXPECT_EQ(found.size(), list.wall.size()) << "no candidate twice";
    EXPECT_GT(expected.size(), count / 20) << "walls within reach of some particles";
    }
  }
  EXPECT_GT(byBoxes, walls.size());
  EXPECT_GT(byOccupied, 0u);
}

TEST(WallContacts, SharedFeaturesGiveOneContactCornersTwo) {
  auto s = testing::emptyScene(1e-6, Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  testing::addContact(s, m, m, NormalLaw::Hertz);
  // A convex ridge: two quads meeting at x = 0 like a roof, plus a floor and a side wall elsewhere.
  testing::addWall(s, "roofA", m, {{-0.2, -0.2, 0.3}, {0, -0.2, 0.4}, {0, 0.2, 0.4}, {-0.2, 0.2, 0.3}});
  testing::addWall(s, "roofB", m, {{0, -0.2, 0.4}, {0.2, -0.2, 0.3}, {0.2, 0.2, 0.3}, {0, 0.2, 0.4}});
  testing::addWall(s, "floor", m, {{0.5, -0.2, 0}, {0.9, -0.2, 0}, {0.9, 0.2, 0}, {0.5, 0.2, 0}});
  testing::addWall(s, "side", m, {{0.5, -0.2, 0}, {0.5, 0.2, 0}, {0.5, 0.2, 0.4}, {0.5, -0.2, 0.4}});
  const double r = 0.01;
  testing::addParticles(s,
                        {testing::particle(Vec3(0, 0, 0.4 + 0.99 * r), Vec3::Zero(), r, m),           // on the ridge
                         testing::particle(Vec3(0.5 + 0.99 * r, 0, 0.99 * r), Vec3::Zero(), r, m)});  // in the corner
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  sim.advanceSteps(0);
  EXPECT_EQ(sim.world().contactCount, 3);
  const auto wf = sim.world().wallForces();
  EXPECT_GT(wf[0].norm() + wf[1].norm(), 0.0);
  EXPECT_TRUE(wf[0].isZero(0.0) || wf[1].isZero(0.0)) << "the ridge contact must count once";
  EXPECT_GT(wf[2].norm(), 0.0);
  EXPECT_GT(wf[3].norm(), 0.0);
}

// Right-hand rule: the active side is where the normal of the vertex order points; a sphere behind a
// wall does not touch it.
TEST(WallContacts, OneSided) {
  auto s = testing::emptyScene(1e-6, Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  testing::addContact(s, m, m, NormalLaw::Hertz);
  testing::addWall(s, "floor", m, {{-0.2, -0.2, 0}, {0.2, -0.2, 0}, {0.2, 0.2, 0}, {-0.2, 0.2, 0}});
  testing::addParticles(s, {testing::particle(Vec3(0, 0, 0.009), Vec3::Zero(), 0.01, m),
                            testing::particle(Vec3(0.1, 0, -0.009), Vec3::Zero(), 0.01, m)});
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  sim.advanceSteps(0);
  const auto& st = sim.world().store;
  const std::size_t front = st.id[0] == 0 ? 0 : 1, behind = 1 - front;  // slots change at rebuild
  EXPECT_EQ(sim.world().contactCount, 1);
  EXPECT_GT(st.force[front].z(), 0.0);
  EXPECT_TRUE(st.force[behind].isZero(0.0));
}

}  // namespace
}  // namespace silodem

namespace silodem {
namespace {

// Switching a wall off ends its contacts (and drops their springs); a particle leaving the domain is
// removed and counted.
TEST(Timeline, SwitchingAWallOffEndsItsContactsAndLeaversAreCounted) {
  auto s = testing::emptyScene(1e-5, Vec3(-0.1, -0.1, -0.05), Vec3(0.1, 0.1, 0.1), Vec3(0, 0, -9.81));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  auto& c = testing::addContact(s, m, m, scene::NormalLaw::Hkk, 0.5);
  testing::addFriction(c, 500, 0.0, 0.5);
  testing::addWall(s, "floor", m, {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}});
  testing::addParticles(s, {testing::particle(Vec3(0, 0, 0.00499), Vec3(0.1, 0, 0), 0.005, m)});
  scene::Stage off;
  off.action = scene::SwitchWallsAction{{0}, false};
  s.stages.push_back(off);
  parallel::Context context;
  run::Simulation sim(s, context);
  sim.executeStage(0);
  sim.advanceSteps(1000);
  auto& w = sim.world();
  ASSERT_EQ(w.contactCount, 1);
  ASSERT_FALSE(w.wallContacts.spring[0].isZero(0.0)) << "the sliding sphere has a stretched spring";
  sim.executeStage(1);
  sim.advanceSteps(1);
  EXPECT_EQ(w.contactCount, 0);
  EXPECT_TRUE(w.wallForces()[0].isZero(0.0));
  EXPECT_TRUE(w.wallContacts.spring.empty()) << "no spring survives the wall";
  // Falling from z = 0 to below -0.05 takes about 0.1 s.
  sim.advanceSteps(15000);
  EXPECT_EQ(w.store.size(), 0u);
  EXPECT_EQ(w.removedCount, 1);
}

}  // namespace
}  // namespace silodem
