// The particle store's permutation (removal, migration, the spatial sort at each rebuild), done in place
// where it can be: every field must end as a copy through the order would leave it; which slots stay;
// how the columns grow.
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
    s.positionAtRebuild[k] = Vec3(x, -x, x).cast<float>();
  }
  return s;
}

// Without the recomputed fields (a rebuild's sort) those stay in their slots.
void expectPermutedAsACopy(const std::vector<std::uint32_t>& order, bool withRecomputed) {
  const ParticleStore before = numberedStore(1000);
  ParticleStore after = before;
  after.permute(order, withRecomputed);
  ASSERT_EQ(after.size(), order.size());
  EXPECT_EQ(after.owned, order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::uint32_t from = order[k];
    EXPECT_EQ(after.id[k], before.id[from]) << "slot " << k;
    EXPECT_EQ(after.position[k], before.position[from]);
    EXPECT_EQ(after.velocity[k], before.velocity[from]);
    EXPECT_EQ(after.radius[k], before.radius[from]);
    EXPECT_EQ(after.material[k], before.material[from]);
    EXPECT_EQ(after.angularVelocity[k], before.angularVelocity[from]);
    const std::size_t recomputedFrom = withRecomputed ? from : k;
    EXPECT_EQ(after.force[k], before.force[recomputedFrom]);
    EXPECT_EQ(after.positionAtRebuild[k], before.positionAtRebuild[recomputedFrom]);
    EXPECT_EQ(after.torque[k], before.torque[recomputedFrom]);
  }
}
void expectPermutedAsACopy(const std::vector<std::uint32_t>& order) {
  expectPermutedAsACopy(order, true);
  expectPermutedAsACopy(order, false);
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

// slotsStaying asks each slot once, in order, and lists those staying only when some go.
TEST(ParticleStore, SlotsStayingListsThemOnlyWhenSomeGo) {
  std::vector<std::uint32_t> asked;
  const auto all = silodem::particles::slotsStaying(10, [&](std::uint32_t i) {
    asked.push_back(i);
    return true;
  });
  EXPECT_FALSE(all.has_value());
  std::vector<std::uint32_t> everySlot(10);
  std::iota(everySlot.begin(), everySlot.end(), 0u);
  EXPECT_EQ(asked, everySlot);
  const auto some = silodem::particles::slotsStaying(10, [](std::uint32_t i) { return i != 3 && i != 7; });
  ASSERT_TRUE(some.has_value());
  EXPECT_EQ(*some, (std::vector<std::uint32_t>{0, 1, 2, 4, 5, 6, 8, 9}));
  const auto none = silodem::particles::slotsStaying(4, [](std::uint32_t) { return false; });
  ASSERT_TRUE(none.has_value());
  EXPECT_TRUE(none->empty());
}

// Grown one particle at a time the columns keep at most an eighth (and one) to spare, not the doubling
// of std::vector; a reservation is exact.
TEST(ParticleStore, GrowsByAnEighthAndReservesExactly) {
  const ParticleStore grown = numberedStore(10000);
  EXPECT_LE(grown.id.capacity(), grown.size() + grown.size() / 8 + 1);
  EXPECT_LE(grown.position.capacity(), grown.size() + grown.size() / 8 + 1);
  ParticleStore reserved;
  reserved.reserve(1234);
  for (std::size_t k = 0; k < 1234; ++k) reserved.add(k, Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), 1e-3, 2500.0, 0);
  EXPECT_EQ(reserved.id.capacity(), 1234u);
  EXPECT_EQ(reserved.velocity.capacity(), 1234u);
}

}  // namespace

// The skin criterion takes a reference position in single precision as at most referenceRounding off the
// position it stands for: checked at coordinates across the range, half of them just above the largest
// power of two within it (where a float's rounding is widest for its size); and the bound is not loose
// by more than a factor of ten.
TEST(ParticleStore, ReferenceRoundingBoundsTheSinglePrecisionReference) {
  std::mt19937_64 random(3);
  for (const double extent : {1e-3, 0.7, 1.0, 3.5, 1e3}) {
    std::uniform_real_distribution<double> u(-extent, extent);
    double power = std::ldexp(1.0, std::ilogb(extent));
    if (power * (1.0 + 1e-6) > extent) power /= 2;
    const double bound = silodem::particles::referenceRounding(extent);
    double worst = 0.0;
    for (int k = 0; k < 200000; ++k) {
      Vec3 x(u(random), u(random), u(random));
      if (k % 2)
        for (int axis = 0; axis < 3; ++axis) x[axis] = std::copysign(power * (1.0 + 1e-6 * std::abs(x[axis]) / extent), x[axis]);
      ASSERT_LE(x.cwiseAbs().maxCoeff(), extent);
      worst = std::max(worst, (x - x.cast<float>().cast<double>()).norm());
    }
    EXPECT_LE(worst, bound) << "extent " << extent;
    EXPECT_GT(worst, 0.1 * bound) << "extent " << extent;
  }
}
