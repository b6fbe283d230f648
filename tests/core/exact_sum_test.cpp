#include "silodem/core/exact_sum.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "silodem/core/random.hpp"

namespace silodem {
namespace {

std::vector<double> mixedTerms() {
  std::vector<double> terms;
  for (std::uint64_t k = 0; k < 10000; ++k) {
    const double u = randomUniform(3, RandomPurpose::RandomFill, k, 0) - 0.5;
    const int scale = static_cast<int>(randomBits(3, RandomPurpose::RandomFill, k, 1) % 80) - 40;
    terms.push_back(std::ldexp(u, scale));
  }
  terms.push_back(1e300);
  terms.push_back(-1e300);  // cancels exactly: a naive sum loses everything below 1e284
  terms.push_back(4.9e-324);
  return terms;
}

TEST(ExactSum, SameBitsInAnyOrder) {
  auto terms = mixedTerms();
  ExactSum forward;
  for (double t : terms) forward.add(t);
  std::mt19937_64 shuffle(42);
  for (int round = 0; round < 5; ++round) {
    std::shuffle(terms.begin(), terms.end(), shuffle);
    ExactSum again;
    for (double t : terms) again.add(t);
    EXPECT_EQ(again.value(), forward.value());
  }
}

TEST(ExactSum, SplitAndMergedEqualsWhole) {
  const auto terms = mixedTerms();
  ExactSum whole, first, second;
  for (std::size_t k = 0; k < terms.size(); ++k) {
    whole.add(terms[k]);
    (k % 3 == 0 ? first : second).add(terms[k]);
  }
  first.merge(second);
  EXPECT_EQ(first.value(), whole.value());
}

TEST(ExactSum, AccurateToRoundOff) {
  // Terms that sum exactly to a known value: 1 + 2^-60 survives only in an exact sum.
  ExactSum s;
  s.add(1.0);
  s.add(std::ldexp(1.0, -60));
  s.add(-1.0);
  EXPECT_EQ(s.value(), std::ldexp(1.0, -60));
  ExactSum t;
  for (int k = 0; k < 1000; ++k) t.add(0.1);
  EXPECT_NEAR(t.value(), 100.0, 1e-13);
  ExactSum negative;
  negative.add(-3.5);
  negative.add(1.25);
  EXPECT_EQ(negative.value(), -2.25);
  EXPECT_EQ(ExactSum().value(), 0.0);
}

}  // namespace
}  // namespace silodem
