#pragma once
// Internal to the run module: the particles the create stages make, with their ids. Every rank walks
// the same creation sequence and keeps the particles in its own blocks, so ids and particles do not
// depend on the rank count.
#include <cstddef>

#include "silodem/io/checkpoint.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/run/world.hpp"
#include "silodem/scene/scene.hpp"

namespace silodem::run {

class ParticleFactory {
 public:
  ParticleFactory(const scene::Scene& scene, const parallel::Context& context, World& world)
      : scene_(scene), context_(context), world_(world) {}

  // A create stage: a list or lattice (refused when it overlaps the existing particles), or a random fill.
  void create(const scene::CreateAction& action, std::size_t stageIndex);
  // One particle, with the next id (on the rank that owns its position).
  void add(const Vec3& x, const Vec3& v, const Vec3& omega, double radius, int material);

  void save(io::CheckpointWriter& out) const;
  void restore(const io::CheckpointReader& in);

 private:
  void createRandom(const scene::RandomFill& fill, std::size_t stageIndex);

  const scene::Scene& scene_;
  const parallel::Context& context_;
  World& world_;
  ParticleId nextId_ = 0;
};

}  // namespace silodem::run
