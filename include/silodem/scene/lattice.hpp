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

// Particles the create and source stages will make (before any removal), for `check` and memory
// estimates; a source limited by mass counts as that mass in particles of its mean radius.
inline std::int64_t plannedParticleCount(const Scene& scene) {
  std::int64_t total = 0;
  for (const auto& stage : scene.stages) {
    if (const auto* source = std::get_if<SourceAction>(&stage.action)) {
      const double r = 0.5 * (source->radius.min + source->radius.max);
      const double mass = scene.materials[source->material].density * 4.18879020478639 * r * r * r;
      const double byMass = source->mass > 0 ? source->mass / mass : 0.0;
      total += source->count > 0 ? (byMass > 0 ? std::min<std::int64_t>(source->count, static_cast<std::int64_t>(byMass))
                                               : source->count)
                                 : static_cast<std::int64_t>(byMass);
    }
    if (const auto* create = std::get_if<CreateAction>(&stage.action)) {
      if (const auto* list = std::get_if<std::vector<ParticleInit>>(&create->what))
        total += static_cast<std::int64_t>(list->size());
      else if (const auto* lattice = std::get_if<LatticeFill>(&create->what)) {
        const auto n = latticeCounts(*lattice);
        total += n[0] * n[1] * n[2];
      } else if (const auto* random = std::get_if<RandomFill>(&create->what))
        total += random->count;
    }
  }
  return total;
}

}  // namespace silodem::scene
