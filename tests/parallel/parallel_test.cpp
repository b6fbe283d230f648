// The decomposition's plan (owners, halo ranks, neighbours), migration with springs and the halo's
// ghosts, each against what brute force over the global particle set says. Written for any rank count.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <set>
#include <vector>

#include "silodem/contact/contact_lists.hpp"
#include "silodem/geometry/cell_grid.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/parallel/decomposition.hpp"
#include "silodem/parallel/halo.hpp"
#include "silodem/particles/store.hpp"

namespace silodem {
namespace {

// A box of 16 x 8 x 4 cells of 1 cm: blocks of 4 cells make 4 x 2 x 1 blocks to share.
constexpr int blockEdge = 4;
const Vec3 lo(0, 0, 0), hi(0.16, 0.08, 0.04);

geometry::CellGrid grid() { return geometry::CellGrid(lo, hi, 0.01); }

// visit(cell index) for the cells within one cell of c (c among them), inside the grid.
template <class Visit>
void forEachCellAround(const geometry::CellGrid& cells, const std::array<int, 3>& c, Visit&& visit) {
  const auto& dims = cells.dims();
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const std::array<int, 3> n{c[0] + dx, c[1] + dy, c[2] + dz};
        if (n[0] < 0 || n[1] < 0 || n[2] < 0 || n[0] >= dims[0] || n[1] >= dims[1] || n[2] >= dims[2]) continue;
        visit(cells.cellIndex(n));
      }
}

// The global particle set: n particles spread over the box, their state a function of the id.
constexpr int particleCount = 600;
Vec3 positionOf(ParticleId id) {
  const double u = (id * 0.618034) - static_cast<int>(id * 0.618034);
  const double v = (id * 0.414214) - static_cast<int>(id * 0.414214);
  const double w = (id * 0.732051) - static_cast<int>(id * 0.732051);
  return Vec3(0.001 + 0.158 * u, 0.001 + 0.078 * v, 0.001 + 0.038 * w);
}
Vec3 velocityOf(ParticleId id, int step) { return Vec3(1.0 * id, -2.0 * step, 0.5 + id * step); }
Vec3 spinOf(ParticleId id, int step) { return Vec3(-3.0 * id, step, 7.0); }

// Every rank starts with the particles of ids k with k % size == rank: mostly not its own.
particles::ParticleStore misplacedStore(const parallel::Context& context) {
  particles::ParticleStore store;
  store.rotates = true;
  for (int m = 0; m < 2; ++m) store.setDensity(m, 2500.0);  // the particles that arrive may be of either
  for (int k = context.rank(); k < particleCount; k += context.size())
    store.add(k, positionOf(k), velocityOf(k, 0), spinOf(k, 0), 0.002 + 1e-5 * k, 2500.0, k % 2);
  return store;
}

TEST(Decomposition, EveryCellHasOneOwnerAndHaloRanksAreTheOtherOwnersAround) {
  const parallel::Context context;
  const auto cells = grid();
  const parallel::Decomposition domains(context, cells, blockEdge);
  const auto& dims = cells.dims();
  std::set<int> owners, neighbours;
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x) {
        const std::uint32_t c = cells.cellIndex({x, y, z});
        const int owner = domains.rankOfCell(c);
        ASSERT_GE(owner, 0);
        ASSERT_LT(owner, context.size());
        owners.insert(owner);
        std::set<int> around;
        forEachCellAround(cells, {x, y, z}, [&](std::uint32_t n) {
          if (domains.rankOfCell(n) != owner) around.insert(domains.rankOfCell(n));
        });
        const auto halo = domains.haloRanksOfCell(c);
        EXPECT_EQ(std::set<int>(halo.begin(), halo.end()), around) << "cell " << x << " " << y << " " << z;
        if (owner == context.rank()) neighbours.insert(around.begin(), around.end());
      }
  EXPECT_EQ(static_cast<int>(owners.size()), context.size()) << "every rank owns some cells";
  EXPECT_EQ(std::set<int>(domains.neighbours().begin(), domains.neighbours().end()), neighbours);
  if (context.size() == 1) {
    EXPECT_TRUE(domains.neighbours().empty()) << "one rank sends to no one";
  }
}

TEST(Migration, EveryParticleEndsWithItsOwnerWithItsSprings) {
  const parallel::Context context;
  const auto cells = grid();
  const parallel::Decomposition domains(context, cells, blockEdge);
  auto store = misplacedStore(context);
  // A spring for each pair (k, k + 1) held by the rank of k, and one on wall 3 for each particle, each
  // with a rolling spring beside it.
  contact::SavedSprings springs;
  for (std::size_t i = 0; i < store.owned; ++i) {
    const ParticleId k = store.id[i];
    if (k + 1 < particleCount) {
      springs.pairs.push_back({k, k + 1, Vec3(k, 1, 2)});
      springs.pairRolling.push_back(Vec3(k, 3, 4));
    }
    springs.walls.push_back({k, 3, Vec3(0, k, 0)});
    springs.wallRolling.push_back(Vec3(k, 5, 6));
  }
  contact::sortSprings(springs);
  const std::int64_t left = parallel::migrate(store, springs, domains);
  if (context.size() > 1) {
    EXPECT_GT(context.sum(left), particleCount / 4) << "a test of migration needs migrants";
  }

  std::set<ParticleId> expected;
  for (int k = 0; k < particleCount; ++k)
    if (domains.rankOf(positionOf(k)) == context.rank()) expected.insert(k);
  ASSERT_EQ(store.owned, store.size());
  EXPECT_EQ(std::set<ParticleId>(store.id.begin(), store.id.end()), expected);
  EXPECT_EQ(context.sum(static_cast<std::int64_t>(store.owned)), particleCount) << "no particle lost or doubled";
  for (std::size_t i = 0; i < store.owned; ++i) {
    const ParticleId k = store.id[i];
    EXPECT_EQ(store.position[i], positionOf(k));
    EXPECT_EQ(store.velocity[i], velocityOf(k, 0));
    EXPECT_EQ(store.angularVelocity[i], spinOf(k, 0));
    EXPECT_EQ(store.radius[i], 0.002 + 1e-5 * k);
    EXPECT_EQ(store.material[i], static_cast<std::int32_t>(k % 2));
    EXPECT_NEAR(store.mass(i), sphereMass(2500.0, store.radius[i]), 1e-14 * store.mass(i));
  }
  // Each particle's springs are where it is: its wall spring, and the pair springs it is part of; each
  // rolling spring still beside its spring.
  ASSERT_EQ(springs.pairRolling.size(), springs.pairs.size());
  ASSERT_EQ(springs.wallRolling.size(), springs.walls.size());
  for (std::size_t n = 0; n < springs.pairs.size(); ++n)
    EXPECT_EQ(springs.pairRolling[n], Vec3(springs.pairs[n].a, 3, 4)) << "rolling spring of pair " << n;
  for (std::size_t n = 0; n < springs.walls.size(); ++n)
    EXPECT_EQ(springs.wallRolling[n], Vec3(springs.walls[n].particle, 5, 6)) << "rolling spring of wall contact " << n;
  for (const ParticleId k : expected) {
    EXPECT_TRUE(std::any_of(springs.walls.begin(), springs.walls.end(),
                            [&](const auto& s) { return s.particle == k && s.wall == 3 && s.spring == Vec3(0, k, 0); }))
        << "wall spring of " << k;
    if (k + 1 < particleCount) {
      EXPECT_TRUE(std::any_of(springs.pairs.begin(), springs.pairs.end(),
                              [&](const auto& s) { return s.a == k && s.b == k + 1 && s.spring == Vec3(k, 1, 2); }))
          << "pair spring of " << k;
    }
  }
  EXPECT_TRUE(std::is_sorted(springs.pairs.begin(), springs.pairs.end(),
                             [](const auto& l, const auto& r) { return std::tie(l.a, l.b) < std::tie(r.a, r.b); }));
}

TEST(Halo, GhostsAreTheOtherRanksParticlesBesideMineAndFollowThemEveryStep) {
  const parallel::Context context;
  const auto cells = grid();
  const parallel::Decomposition domains(context, cells, blockEdge);
  auto store = misplacedStore(context);
  contact::SavedSprings none;
  parallel::migrate(store, none, domains);
  parallel::Halo halo;
  halo.build(store, domains);

  // Brute force: another rank's particle is my ghost when its cell touches one of my cells.
  auto beside = [&](const Vec3& x) {
    bool mine = false;
    forEachCellAround(cells, cells.cellCoordinates(x),
                      [&](std::uint32_t n) { mine = mine || domains.rankOfCell(n) == context.rank(); });
    return mine;
  };
  std::multiset<ParticleId> expected;
  for (int k = 0; k < particleCount; ++k)
    if (domains.rankOf(positionOf(k)) != context.rank() && beside(positionOf(k))) expected.insert(k);
  EXPECT_EQ(std::multiset<ParticleId>(store.id.begin() + store.owned, store.id.end()), expected);
  if (context.size() == 1) {
    EXPECT_EQ(store.size(), store.owned) << "one rank has no ghosts";
  } else {
    EXPECT_GT(expected.size(), 20u) << "a test of ghosts needs some";
  }

  // The owners move their particles; one exchange later every ghost has the new state, the fields
  // that do not travel every step keep theirs.
  for (int step = 1; step <= 2; ++step) {
    for (std::size_t i = 0; i < store.owned; ++i) {
      const ParticleId k = store.id[i];
      store.position[i] = positionOf(k) + Vec3(1e-4 * step, 0, 0);
      store.velocity[i] = velocityOf(k, step);
      store.angularVelocity[i] = spinOf(k, step);
    }
    halo.start(store);
    halo.finish(store);
    for (std::size_t g = store.owned; g < store.size(); ++g) {
      const ParticleId k = store.id[g];
      EXPECT_EQ(store.position[g], positionOf(k) + Vec3(1e-4 * step, 0, 0));
      EXPECT_EQ(store.velocity[g], velocityOf(k, step));
      EXPECT_EQ(store.angularVelocity[g], spinOf(k, step));
      EXPECT_EQ(store.radius[g], 0.002 + 1e-5 * k);
      EXPECT_NEAR(store.mass(g), sphereMass(2500.0, store.radius[g]), 1e-14 * store.mass(g));
      EXPECT_EQ(store.force[g], Vec3::Zero()) << "forces are the owner's business";
    }
  }
}

}  // namespace
}  // namespace silodem
