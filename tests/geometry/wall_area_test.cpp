// Wall::areaBetweenHeights, the wall-stress bins' areas, against closed forms. The clipping is exact
// arithmetic on these vertices up to a few rounding errors of the interpolated points, so the
// tolerance is 1e-14 relative (about 50 ulp).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "silodem/geometry/wall.hpp"

namespace silodem::geometry {
namespace {

constexpr double kRelative = 1e-14;

TEST(WallArea, VerticalSquareInFourBins) {
  // The unit square in the xz plane.
  const Wall w({{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}}, 0, true);
  double total = 0;
  for (int b = 0; b < 4; ++b) {
    const double a = w.areaBetweenHeights(0.25 * b, 0.25 * (b + 1));
    EXPECT_NEAR(a, 0.25, 0.25 * kRelative) << "bin " << b;
    total += a;
  }
  EXPECT_NEAR(total, 1.0, kRelative);
  // Outside the wall's heights, nothing; a range covering it, all of it; a half-covering one, half.
  EXPECT_EQ(w.areaBetweenHeights(1.5, 2.0), 0.0);
  EXPECT_EQ(w.areaBetweenHeights(-1.0, -0.5), 0.0);
  EXPECT_NEAR(w.areaBetweenHeights(-1.0, 2.0), 1.0, kRelative);
  EXPECT_NEAR(w.areaBetweenHeights(0.5, 7.0), 0.5, kRelative);
}

TEST(WallArea, InclinedQuadIsSqrtTwoWidthPerHeight) {
  // Width 0.3 along x, rising at 45°: a slab of height dz has slant length sqrt(2) dz.
  const double width = 0.3;
  const Wall w({{0, 0, 0}, {width, 0, 0}, {width, 1, 1}, {0, 1, 1}}, 0, true);
  const int bins = 7;
  const double dz = 1.0 / bins;
  for (int b = 0; b < bins; ++b)
    EXPECT_NEAR(w.areaBetweenHeights(b * dz, (b + 1) * dz), std::sqrt(2.0) * width * dz,
                std::sqrt(2.0) * width * dz * kRelative)
        << "bin " << b;
}

TEST(WallArea, TriangleBinsSumToItsArea) {
  // A tilted triangle, neither vertical nor with an edge along a bin boundary.
  const Vec3 a(0.1, -0.2, 0.05), b(0.9, 0.3, 0.4), c(-0.3, 0.7, 0.93);
  const Wall w({a, b, c}, 0, true);
  const double area = 0.5 * (b - a).cross(c - a).norm();
  const int bins = 13;
  const double z0 = 0.0, z1 = 1.0;
  double sum = 0;
  for (int k = 0; k < bins; ++k) {
    const double part = w.areaBetweenHeights(z0 + (z1 - z0) * k / bins, z0 + (z1 - z0) * (k + 1) / bins);
    EXPECT_GE(part, 0.0);
    sum += part;
  }
  EXPECT_NEAR(sum, area, area * kRelative);
  // The slab below the lowest vertex and above the highest is empty.
  EXPECT_EQ(w.areaBetweenHeights(0.0, 0.05), 0.0);
  // Closed form for the lowest slab: below b's height the section is the triangle a–p–q cut at z, whose
  // area grows as ((z − za)/(zb − za))² times the area of the part of the triangle below zb.
  const double zb = b.z();
  const Vec3 onAC = a + (c - a) * ((zb - a.z()) / (c.z() - a.z()));
  const double belowB = 0.5 * (b - a).cross(onAC - a).norm();
  const double z = 0.2;
  const double expected = belowB * std::pow((z - a.z()) / (zb - a.z()), 2);
  EXPECT_NEAR(w.areaBetweenHeights(0.0, z), expected, expected * kRelative);
}

}  // namespace
}  // namespace silodem::geometry
