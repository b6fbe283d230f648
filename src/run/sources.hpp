#pragma once
// Internal to the run module: the source stages, pouring while later run stages advance time. Each
// particle a source pours has a serial number that fixes its radius; it waits (pending) until a place
// is found for it, so a crowded region does not favour the small sizes.
#include <cstdint>
#include <vector>

#include "particle_factory.hpp"

namespace silodem::run {

class Sources {
 public:
  Sources(const scene::Scene& scene, const parallel::Context& context, World& world, ParticleFactory& factory)
      : scene_(scene), context_(context), world_(world), factory_(factory) {}

  void start(const scene::SourceAction& source, std::size_t stageIndex);
  // Pours what is due at this step.
  void pourDue();
  bool done() const;  // every source has poured all it will
  // The next step at which some source pours (a run stage's chunks end there); `limit` when none does.
  std::int64_t nextPour(std::int64_t limit) const;

  void save(io::CheckpointWriter& out) const;
  void restore(const io::CheckpointReader& in);

 private:
  // A source's progress: what it has poured and when it pours next.
  struct Pour {
    std::int64_t stage = 0;
    std::int64_t startStep = 0, nextStep = 0, intervalSteps = 1;
    std::int64_t inserted = 0;
    double insertedMass = 0.0;          // kg, summed in insertion order (the same on every rank)
    std::int64_t opened = 0;            // serials drawn so far
    double openedMass = 0.0;            // kg, their mass
    std::vector<std::int64_t> pending;  // serials drawn but not placed yet
    std::int64_t rounds = 0;            // placement rounds so far: each draws new positions
    bool done = false;
    bool warnedBehind = false;
  };
  double intervalOf(const scene::SourceAction& source) const;
  template <class Visit>
  static void forEachIntegerColumn(Visit&& column);

  const scene::Scene& scene_;
  const parallel::Context& context_;
  World& world_;
  ParticleFactory& factory_;
  std::vector<Pour> pours_;
};

}  // namespace silodem::run
