#pragma once
// An exact sum of doubles: the result does not depend on the order of the terms, so totals over
// particles (kinetic energy, wall forces) are bitwise the same whatever the memory order or the number
// of ranks. The sum is kept as a fixed-point number in 32-bit digits held in int64 limbs (headroom for
// 2^30 additions between normalisations), as in the "superaccumulator" of Kulisch; it rounds once, at
// the end. A narrower accumulator (fewer limbs, a higher lowest bit) drops each term's bits below its
// range, which is still order-independent: wall-stress bins use one to keep thousands of sums small.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace silodem {

template <int Limbs, int LowestBit>
class BasicExactSum {
 public:
  static constexpr int limbs = Limbs;
  static constexpr int lowestBit = LowestBit;

  void add(double x) {
    // x = ±m · 2^e read off its bits (IEEE 754 binary64), without a library call: this runs per contact.
    const auto bits = std::bit_cast<std::uint64_t>(x);
    const int biased = static_cast<int>((bits >> 52) & 0x7ff);
    std::uint64_t m = bits & ((std::uint64_t{1} << 52) - 1);
    if (biased == 0 && m == 0) return;
    if (biased != 0) m |= std::uint64_t{1} << 52;               // normal: the hidden bit
    int shift = (biased == 0 ? 1 : biased) - 1075 - lowestBit;  // bit position of m's lowest bit
    if constexpr (lowestBit > -1074) {                          // a narrow sum: the lowest doubles fall below its range
      if (shift < 0) {
        if (shift <= -53) return;
        m >>= -shift;  // below the range: dropped the same way whatever the order
        shift = 0;
      }
    }
    const bool negative = (bits >> 63) != 0;
    const int limb = shift / 32, offset = shift % 32;
    // Split m · 2^offset (up to 85 bits) into three 32-bit digits, keeping the sign on each.
    const auto magnitude = static_cast<unsigned __int128>(m) << offset;
    for (int k = 0; k < 3 && limb + k < limbs; ++k) {
      const auto digit = static_cast<std::int64_t>((magnitude >> (32 * k)) & 0xffffffffu);
      limb_[limb + k] += negative ? -digit : digit;
    }
    if (++pending_ == (1 << 30)) normalise();
  }

  // Adds another sum's limbs (exact; used to combine ranks).
  void merge(const BasicExactSum& other) {
    for (int k = 0; k < limbs; ++k) limb_[k] += other.limb_[k];
    normalise();
  }

  // Brings every limb but the top into [0, 2^32); the value, and so the result, is then canonical.
  void normalise() {
    for (int k = 0; k + 1 < limbs; ++k) {
      const std::int64_t carry = limb_[k] >> 32;  // arithmetic shift: floor division
      limb_[k] -= carry * (std::int64_t{1} << 32);
      limb_[k + 1] += carry;
    }
    pending_ = 0;
  }

  double value() {
    normalise();
    if (limb_[limbs - 1] >= 0) return magnitude(limb_);
    // Negative: a borrow runs up to the top limb; the negated sum has only non-negative digits.
    std::array<std::int64_t, limbs> negated;
    for (int k = 0; k < limbs; ++k) negated[k] = -limb_[k];
    BasicExactSum positive;
    positive.limb_ = negated;
    positive.normalise();
    return -magnitude(positive.limb_);
  }

  std::array<std::int64_t, limbs>& raw() { return limb_; }

 private:
  // Most significant first, in a fixed order: the same digits always give the same double.
  static double magnitude(const std::array<std::int64_t, limbs>& digits) {
    double result = 0.0;
    for (int k = limbs - 1; k >= 0; --k)
      if (digits[k] != 0) result += std::ldexp(static_cast<double>(digits[k]), 32 * k + lowestBit);
    return result;
  }

  std::array<std::int64_t, limbs> limb_{};
  std::int64_t pending_ = 0;
};

// 70 × 32 bits from 2^-1130: every double and sums far beyond.
using ExactSum = BasicExactSum<70, -1130>;
// 6 × 32 bits from 2^-96: forces from about 1e-29 N to 1e28 N.
using ForceSum = BasicExactSum<6, -96>;

}  // namespace silodem
