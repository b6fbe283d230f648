#pragma once
#include <algorithm>
// Sites of a lattice fill: min + (i + ½) spacing for as many i as fit inside the box.
#include <array>
#include <cmath>
#include <cstdint>

#include "silodem/scene/scene.hpp"

namespace silodem::scene {

inline std::array<std::int64_t, 3> latticeCounts(const LatticeFill& fill) {
  std::array<std::int64_t, 3> n{};
  for (int k = 0; k < 3; ++k) {
    const double span = (fill.box.max[k] - fill.box.min[k]) / fill.spacing;
    n[k] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(span + 1e-9)));
  }
  return n;
}

inline Vec3 latticeSite(const LatticeFill& fill, std::int64_t i, std::int64_t j, std::int64_t k) {
  return fill.box.min + fill.spacing * Vec3(i + 0.5, j + 0.5, k + 0.5);
}

}  // namespace silodem::scene
