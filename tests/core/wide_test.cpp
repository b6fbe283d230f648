// The eight-lane reads of the pair passes: loadEach gives each lane exactly its slot's Vec3.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <vector>

#include "silodem/core/wide.hpp"

namespace silodem {
namespace {

TEST(Wide, LoadEachGivesEachLaneItsSlotsVec3) {
#if defined(SILODEM_WIDE)
  std::vector<Vec3> column(37);
  for (std::size_t k = 0; k < column.size(); ++k) column[k] = Vec3(1.0 + k, -0.5 * k, 1e-300 * k);
  // Repeated, adjacent and far slots, the first and the last (a full 256-bit load of it would read past the column).
  const std::uint32_t slots[3][8] = {{0, 36, 5, 5, 6, 35, 1, 17}, {36, 36, 36, 36, 0, 0, 0, 0}, {3, 2, 1, 0, 7, 6, 5, 4}};
  for (const auto& slot : slots) {
    const WideVec3 v = loadEach(column, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(slot)));
    alignas(64) double x[8], y[8], z[8];
    _mm512_store_pd(x, v.x.v);
    _mm512_store_pd(y, v.y.v);
    _mm512_store_pd(z, v.z.v);
    for (int lane = 0; lane < 8; ++lane) {
      const Vec3& want = column[slot[lane]];
      EXPECT_EQ(std::bit_cast<std::uint64_t>(x[lane]), std::bit_cast<std::uint64_t>(want.x())) << lane;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(y[lane]), std::bit_cast<std::uint64_t>(want.y())) << lane;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(z[lane]), std::bit_cast<std::uint64_t>(want.z())) << lane;
    }
  }
#else
  GTEST_SKIP() << "a build without AVX-512 reads one pair at a time";
#endif
}

}  // namespace
}  // namespace silodem
