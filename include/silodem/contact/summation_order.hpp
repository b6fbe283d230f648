#pragma once
// The fixed order in which a particle's contact forces are summed: its pairs by partner id, then its
// wall contacts by wall index. Floating-point addition is not associative, so this order, not the order
// in which the lists happen to be traversed, makes the result the same bits on any rank count.
#include <cstdint>

namespace silodem::contact {

// One of a particle's pairs in its list of pairs sorted by partner id: the pair's index, and which of
// the two particles this one is (the pair's force is stored as acting on its first particle).
class PairSide {
 public:
  PairSide() = default;
  PairSide(std::uint32_t pair, bool isSecond) : bits_(pair << 1 | (isSecond ? 1u : 0u)) {}
  std::uint32_t pair() const { return bits_ >> 1; }
  bool isSecond() const { return (bits_ & 1u) != 0; }
  double sign() const { return 1.0 - 2.0 * static_cast<double>(bits_ & 1u); }  // +1 first, -1 second
  std::uint64_t signBit() const { return std::uint64_t{bits_ & 1u} << 63; }    // sign()'s, to flip a double by
  bool operator==(const PairSide&) const = default;

 private:
  std::uint32_t bits_ = 0;  // 4 bytes per entry: the lists are read every step
};

}  // namespace silodem::contact
