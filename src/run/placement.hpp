#pragma once
// Internal to the run module: new particles placed without overlap, the same on any rank count.
#include <cstdint>
#include <functional>
#include <vector>

#include "silodem/core/vec3.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/run/world.hpp"
#include "silodem/scene/scene.hpp"

namespace silodem::run {

struct Candidate {
  Vec3 x = Vec3::Zero();
  double r = 0.0;
  std::int64_t tag = 0;  // the caller's: which particle this is a try for
};

// Examines candidates draw(0), draw(1), ... (centres inside `box`) in order and accepts those that
// overlap no particle on any rank, no active wall and no candidate accepted before; `take` gets each
// accepted one and returns whether more are wanted. Every rank examines the same candidates and gets
// the same answers (one reduction per batch). Returns how many candidates were examined.
std::int64_t placeWithoutOverlap(const World& world, const parallel::Context& context, const scene::Box& box,
                                 double largestNewRadius, std::int64_t attempts,
                                 const std::function<Candidate(std::int64_t)>& draw,
                                 const std::function<bool(const Candidate&)>& take);

// A radius from the distribution; `uniform(k)` is the k-th uniform draw in [0, 1) for this particle.
double drawRadius(const scene::RadiusDistribution& d, const std::function<double(std::uint64_t)>& uniform);

}  // namespace silodem::run
