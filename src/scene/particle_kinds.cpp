#include "silodem/scene/particle_kinds.hpp"

#include <algorithm>
#include <cmath>

#include "silodem/core/sphere.hpp"
#include "silodem/scene/lattice.hpp"

namespace silodem::scene {

void forEachParticleKind(const Scene& scene, const std::function<void(const ParticleKind&)>& visit) {
  for (std::size_t k = 0; k < scene.stages.size(); ++k) {
    const auto& action = scene.stages[k].action;
    if (const auto* source = std::get_if<SourceAction>(&action)) {
      const double r = 0.5 * (source->radius.min + source->radius.max);
      const double byMass =
          source->mass > 0 ? source->mass / sphereMass(scene.materials[source->material].density, r) : 0.0;
      const std::int64_t count =
          source->count > 0
              ? (byMass > 0 ? std::min<std::int64_t>(source->count, static_cast<std::int64_t>(byMass)) : source->count)
              : static_cast<std::int64_t>(byMass);
      visit({k, source->material, source->radius.min, source->radius.max, source->velocity.norm(), count});
      continue;
    }
    const auto* create = std::get_if<CreateAction>(&action);
    if (!create) continue;
    if (const auto* list = std::get_if<std::vector<ParticleInit>>(&create->what)) {
      for (const auto& p : *list) visit({k, p.material, p.radius, p.radius, p.velocity.norm(), 1});
    } else if (const auto* lattice = std::get_if<LatticeFill>(&create->what)) {
      const auto n = latticeCounts(*lattice);
      // Each component gets up to ±spread, so the speed is at most |v| + sqrt(3) spread.
      visit({k, lattice->material, lattice->radius, lattice->radius,
             lattice->velocity.norm() + std::sqrt(3.0) * lattice->velocitySpread, n[0] * n[1] * n[2]});
    } else if (const auto* random = std::get_if<RandomFill>(&create->what)) {
      visit({k, random->material, random->radiusMin, random->radiusMax, random->velocity.norm(), random->count});
    }
  }
}

std::int64_t plannedParticleCount(const Scene& scene) {
  std::int64_t total = 0;
  forEachParticleKind(scene, [&](const ParticleKind& kind) { total += kind.count; });
  return total;
}

}  // namespace silodem::scene
