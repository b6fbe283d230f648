// The particle store's permutation (removal, migration, the spatial sort at each rebuild), done in place
// where it can be: every field must end as a copy through the order would leave it.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include "silodem/particles/store.hpp"

namespace {

using silodem::Vec3;
using silodem::particles::ParticleStore;

ParticleStore numberedStore(std::size_t n) {
  ParticleStore s;
  s.rotates = true;
  for (std::size_t k = 0; k < n; ++k) {
    const double x = static_cast<double>(k);
    s.add(1000 + k, Vec3(x, 2 * x, 3 * x), Vec3(-x, 0, 1), Vec3(0, x, -x), 1e-3 * (1 + x), 2500.0,
          static_cast<std::int32_t>(k % 3));
    s.force[k] = Vec3(x, x, -x);
    s.torque[k] = Vec3(5 * x, 0, 0);
    s.positionAtRebuild[k] = Vec3(x, -x, x);
  }
  return s;
}

void expectPermutedAsACopy(const std::vector<std::uint32_t>& order) {
  const ParticleStore before = numberedStore(1000);
  ParticleStore after = before;
  after.permute(order);
  ASSERT_EQ(after.size(), order.size());
  EXPECT_EQ(after.owned, order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::uint32_t from = order[k];
    EXPECT_EQ(after.id[k], before.id[from]) << "slot " << k;
    EXPECT_EQ(after.position[k], before.position[from]);
    EXPECT_EQ(after.velocity[k], before.velocity[from]);
    EXPECT_EQ(after.radius[k], before.radius[from]);
    EXPECT_EQ(after.material[k], before.material[from]);
    EXPECT_EQ(after.force[k], before.force[from]);
    EXPECT_EQ(after.positionAtRebuild[k], before.positionAtRebuild[from]);
    EXPECT_EQ(after.angularVelocity[k], before.angularVelocity[from]);
    EXPECT_EQ(after.torque[k], before.torque[from]);
  }
}

TEST(ParticleStore, PermutationInPlaceMovesEveryField) {
  // Mostly in place, as after a rebuild's sort: fixed points, swaps and long cycles.
  std::vector<std::uint32_t> order(1000);
  std::iota(order.begin(), order.end(), 0u);
  std::mt19937 random(7);
  for (int k = 0; k < 150; ++k) std::swap(order[random() % 1000], order[random() % 1000]);
  std::shuffle(order.begin() + 600, order.begin() + 900, random);
  expectPermutedAsACopy(order);
}

TEST(ParticleStore, RemovalKeepsTheOthersInOrder) {
  std::vector<std::uint32_t> kept;
  for (std::uint32_t k = 0; k < 1000; ++k)
    if (k % 7 != 3) kept.push_back(k);
  expectPermutedAsACopy(kept);
}

TEST(ParticleStore, SubsetInAnyOrder) {
  std::vector<std::uint32_t> order;
  for (std::uint32_t k = 999; k >= 500; --k) order.push_back(k);
  expectPermutedAsACopy(order);
}

}  // namespace
