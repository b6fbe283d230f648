#pragma once
#include <cstdint>

namespace silodem {

// Counter-based random numbers: a value is a pure function of (seed, purpose, index, draw), so the
// same particle gets the same numbers on any rank count and after a restart.
enum class RandomPurpose : std::uint64_t { LatticeJitter = 1, LatticeVelocity = 2, RandomFill = 3, Source = 4 };

constexpr std::uint64_t mix64(std::uint64_t z) {
  // splitmix64 finaliser (Steele, Lea & Flood 2014): a bijection with full avalanche.
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

constexpr std::uint64_t randomBits(std::uint64_t seed, RandomPurpose purpose, std::uint64_t index, std::uint64_t draw) {
  return mix64(mix64(mix64(mix64(seed) ^ static_cast<std::uint64_t>(purpose)) ^ index) ^ draw);
}

// Uniform in [0, 1) with 53 random bits.
constexpr double randomUniform(std::uint64_t seed, RandomPurpose purpose, std::uint64_t index, std::uint64_t draw) {
  return static_cast<double>(randomBits(seed, purpose, index, draw) >> 11) * 0x1.0p-53;
}

}  // namespace silodem
