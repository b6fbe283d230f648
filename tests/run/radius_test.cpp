// drawRadius, the sources' radius distributions, on 1e5 draws per case from the counter-based uniform
// generator (and, for the table, from an evenly spaced sequence, which must hit the fractions to
// within one draw). Statistical tolerances are stated per check; the sequence is fixed, so a check that
// passes passes every time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <vector>

#include "../../src/run/placement.hpp"
#include "silodem/core/random.hpp"

namespace silodem::run {
namespace {

using Kind = scene::RadiusDistribution::Kind;
constexpr int kDraws = 100000;

// Particle i's k-th uniform draw.
double draw(const scene::RadiusDistribution& d, std::uint64_t i) {
  return drawRadius(d, [&](std::uint64_t k) { return randomUniform(11, RandomPurpose::Source, i, k); });
}

double normalPdf(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2 * std::numbers::pi); }
double normalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

scene::RadiusDistribution table() {
  scene::RadiusDistribution d;
  d.kind = Kind::Table;
  d.sizes = {0.003, 0.001, 0.002, 0.004};
  d.cumulative = {0.2, 0.2, 0.7, 1.0};  // number fractions 0.2, 0 (never drawn), 0.5, 0.3
  d.min = 0.001;
  d.max = 0.004;
  return d;
}

TEST(DrawRadius, TableFrequenciesMatchTheFractions) {
  const scene::RadiusDistribution d = table();
  const std::map<double, double> fraction{{0.003, 0.2}, {0.001, 0.0}, {0.002, 0.5}, {0.004, 0.3}};
  std::map<double, int> random, even;
  for (int i = 0; i < kDraws; ++i) {
    ++random[draw(d, i)];
    const double u = (i + 0.5) / kDraws;  // evenly spaced in (0, 1)
    ++even[drawRadius(d, [&](std::uint64_t) { return u; })];
  }
  EXPECT_EQ(random.size(), 3u) << "only listed sizes, and never the one with a zero fraction";
  EXPECT_EQ(random.count(0.001), 0u);
  for (const auto& [size, f] : fraction) {
    // Binomial counts: within 3 standard deviations sqrt(N f (1 - f)) of N f.
    const double sigma = std::sqrt(kDraws * f * (1 - f));
    EXPECT_NEAR(random[size], kDraws * f, 3 * sigma) << "size " << size;
    EXPECT_NEAR(even[size], kDraws * f, 1.0) << "size " << size;
  }
  // The ends of [0, 1): u = 0 takes the first size with a non-zero fraction, u just below 1 the last.
  EXPECT_EQ(drawRadius(d, [](std::uint64_t) { return 0.0; }), 0.003);
  EXPECT_EQ(drawRadius(d, [](std::uint64_t) { return std::nextafter(1.0, 0.0); }), 0.004);
}

// A normal clipped to [min, max] is a truncated normal (draws outside are drawn again): every draw lies
// inside, and the sample mean and standard deviation are the truncated normal's, within 4 standard
// errors (SE of the mean s/sqrt(N); of the standard deviation about s/sqrt(2N)).
void expectTruncatedNormal(double mean, double sd, double min, double max) {
  scene::RadiusDistribution d;
  d.kind = Kind::Normal;
  d.mean = mean;
  d.stddev = sd;
  d.min = min;
  d.max = max;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double r = draw(d, i);
    ASSERT_GE(r, min);
    ASSERT_LE(r, max);
    sum += r;
    sum2 += r * r;
  }
  const double a = (min - mean) / sd, b = (max - mean) / sd;
  const double z = normalCdf(b) - normalCdf(a);
  const double expectedMean = mean + sd * (normalPdf(a) - normalPdf(b)) / z;
  const double expectedVar =
      sd * sd * (1 + (a * normalPdf(a) - b * normalPdf(b)) / z - std::pow((normalPdf(a) - normalPdf(b)) / z, 2));
  const double sampleMean = sum / kDraws;
  const double sampleSd = std::sqrt(sum2 / kDraws - sampleMean * sampleMean);
  const double expectedSd = std::sqrt(expectedVar);
  EXPECT_NEAR(sampleMean, expectedMean, 4 * expectedSd / std::sqrt(kDraws));
  EXPECT_NEAR(sampleSd, expectedSd, 4 * expectedSd / std::sqrt(2.0 * kDraws));
}

TEST(DrawRadius, NormalIsTruncatedToItsBounds) {
  // Symmetric, ±1 sd: the mean stays the mean; the sd is 0.540 of the untruncated one (a uniform on the
  // same bounds would give 0.577: the check tells them apart by 9 standard errors).
  expectTruncatedNormal(0.002, 0.0005, 0.0015, 0.0025);
  // Asymmetric (-0.5 sd, +2 sd): the mean moves up by 0.49 sd.
  expectTruncatedNormal(0.002, 0.0004, 0.0018, 0.0028);
  // Bounds far outside: the plain normal.
  expectTruncatedNormal(0.002, 0.0002, 0.0001, 0.01);
}

TEST(DrawRadius, UniformAndFixed) {
  scene::RadiusDistribution d;
  d.kind = Kind::Uniform;
  d.min = 0.001;
  d.max = 0.003;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double r = draw(d, i);
    ASSERT_GE(r, d.min);
    ASSERT_LT(r, d.max);
    sum += r;
    sum2 += r * r;
  }
  // Mean (min + max)/2 and sd (max - min)/sqrt(12), within 4 standard errors.
  const double sd = (d.max - d.min) / std::sqrt(12.0), mean = sum / kDraws;
  EXPECT_NEAR(mean, 0.002, 4 * sd / std::sqrt(kDraws));
  EXPECT_NEAR(std::sqrt(sum2 / kDraws - mean * mean), sd, 4 * sd / std::sqrt(2.0 * kDraws));
  EXPECT_EQ(drawRadius(d, [](std::uint64_t) { return 0.0; }), d.min);
  EXPECT_EQ(drawRadius(d, [](std::uint64_t) { return 0.5; }), 0.002);

  scene::RadiusDistribution fixed;
  fixed.min = fixed.max = 0.0025;
  for (int i = 0; i < 100; ++i) EXPECT_EQ(draw(fixed, i), 0.0025);
}

}  // namespace
}  // namespace silodem::run
