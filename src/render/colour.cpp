// Colour maps: viridis (van der Walt & Smith, matplotlib) sampled at 17 points and interpolated linearly;
// a light-to-dark heat map for the walls' pressure; matplotlib's tab10 for categories.
#include <cmath>

#include "detail.hpp"

namespace silodem::render::detail {
namespace {

// A colour map given by N equally spaced samples, interpolated linearly; t clamped to [0, 1] (NaN: 0).
template <std::size_t N>
Rgb sampled(const std::uint8_t (&table)[N][3], double t) {
  if (!(t > 0.0)) t = 0.0;
  if (t > 1.0) t = 1.0;
  const double x = t * static_cast<double>(N - 1);
  const int k = std::min(static_cast<int>(x), static_cast<int>(N) - 2);
  const double w = x - k;
  auto mix = [&](int c) {
    return static_cast<std::uint8_t>(std::lround(table[k][c] + w * (table[k + 1][c] - table[k][c])));
  };
  return {mix(0), mix(1), mix(2)};
}

}  // namespace

Rgb viridis(double t) {
  // matplotlib's _viridis_data at entries round(k · 255 / 16), k = 0 … 16, in 8 bits.
  static constexpr std::uint8_t table[17][3] = {
      {68, 1, 84},    {72, 24, 106},  {71, 45, 123},  {66, 64, 134},  {59, 82, 139},  {51, 99, 141},
      {44, 114, 142}, {38, 130, 142}, {33, 145, 140}, {31, 159, 136}, {39, 173, 129}, {61, 188, 116},
      {92, 200, 99},  {129, 211, 77}, {170, 220, 50}, {213, 226, 26}, {253, 231, 37}};
  return sampled(table, t);
}

Rgb heat(double t) {
  // ColorBrewer's YlOrRd (Brewer 2002), its 9-class samples 1, 3, 5, 7, 9.
  static constexpr std::uint8_t table[5][3] = {
      {255, 255, 204}, {254, 217, 118}, {253, 141, 60}, {227, 26, 28}, {128, 0, 38}};
  return sampled(table, t);
}

Rgb tab10(long index) {
  static constexpr Rgb table[10] = {{31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
                                    {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return table[((index % 10) + 10) % 10];
}

}  // namespace silodem::render::detail
