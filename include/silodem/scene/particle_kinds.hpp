#pragma once
// The one walk over the stages that make particles (create and source stages), for what is known of the
// particles before a run: how many, how large, how fast (time-step and memory estimates, the skin).
#include <cstdint>
#include <functional>

#include "silodem/scene/scene.hpp"

namespace silodem::scene {

// Particles one stage makes alike; a list makes one kind per particle.
struct ParticleKind {
  std::size_t stage = 0;
  int material = 0;
  double radiusMin = 0.0, radiusMax = 0.0;  // m
  double speed = 0.0;                       // m/s, the fastest they start with
  std::int64_t count = 0;  // before any removal; a source limited by mass: that mass in particles of mean radius
};

void forEachParticleKind(const Scene& scene, const std::function<void(const ParticleKind&)>& visit);

// The particles the create and source stages will make (before any removal).
std::int64_t plannedParticleCount(const Scene& scene);

}  // namespace silodem::scene
