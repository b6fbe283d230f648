#pragma once
// [[sensor]]s: planar polygons that count the particles whose centres cross them in a step, from the
// upstream side (the polygon's right-hand normal) to the other, by particle, once per crossing (a
// particle crossing back counts against), with the mass, the velocity and a profile across the
// opening. Exact sums over ranks, so the figures are the same bits on any rank count.
#include <cstdint>
#include <string>
#include <vector>

#include "silodem/core/exact_sum.hpp"
#include "silodem/geometry/wall.hpp"
#include "silodem/io/checkpoint.hpp"
#include "silodem/io/output.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/particles/store.hpp"
#include "silodem/scene/scene.hpp"

namespace silodem::run {

class FlowSensors {
 public:
  void setUp(const scene::Scene& scene);
  bool any() const { return !sensors_.empty(); }

  // Before a step's drift: which side of every sensor each owned particle is on.
  void beforeDrift(const particles::ParticleStore& s);
  // After it: the particles that changed sides crossed, at their half-step velocity.
  void afterDrift(const particles::ParticleStore& s, double dt);

  // Collective: the crossings since the last row, over all ranks (then they start again), and the net
  // mass since the start.
  void row(const parallel::Context& context, io::SeriesRow& row);
  void describe(io::FileHeader& header) const;

  // Collective.
  void save(io::CheckpointWriter& out, const parallel::Context& context) const;
  // The sums since the last row go to root alone (the others start from zero).
  void restore(const io::CheckpointReader& in, bool root);

 private:
  struct Sensor {
    std::string name;
    geometry::Wall polygon;
    Vec3 across;  // unit, along the first edge: the profile's axis
    double acrossMin = 0, binsPerMetre = 0;
    int bins = 0;
  };
  // Per sensor, in sums_: net mass (forward less back), mass back, velocity (x, y, z) summed over forward crossings,
  // then per profile bin: mass and speed along the flow summed over forward crossings.
  static constexpr int perSensor = 5;
  std::size_t offset(std::size_t sensor) const { return offsets_[sensor]; }
  void clearInterval();

  std::vector<Sensor> sensors_;
  int profileBins_ = 0;                         // the most of any sensor (the output pads with NaN)
  std::vector<std::size_t> offsets_;            // into sums_, per sensor
  std::vector<ExactSum> sums_;                  // since the last row
  std::vector<std::int64_t> crossings_;         // since the last row: (sensor, forward / back), then (sensor, bin)
  std::vector<ExactSum> totalMass_;             // per sensor, net, since the start (root's share on restart)
  std::vector<std::uint8_t> upstream_;          // (sensor, particle), before the drift
};

}  // namespace silodem::run
