#pragma once
// Internal to the run module: wall pressure and shear by height ([output.wall_stress]). Each step's
// force pass adds each wall contact's force to World::wallStress; at each series row the sums since the
// last row, over all ranks, join a window of the last rows, whose means the row gets.
#include <cstdint>
#include <vector>

#include "silodem/io/checkpoint.hpp"
#include "silodem/io/output.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/run/world.hpp"
#include "silodem/scene/scene.hpp"

namespace silodem::run {

class WallStressSampler {
 public:
  // Sets up World::wallStress and the bins' areas (nothing when the scene samples no wall stress).
  WallStressSampler(const scene::WallStress& config, World& world, std::int64_t seriesInterval);
  bool active() const { return config_.bins > 0; }
  // Collective: the row's wall and silo pressure and shear.
  void row(const parallel::Context& context, io::SeriesRow& row);
  // Per wall, the latest row's mean pressure and shear over its part within the bins (NaN before the
  // first row that covers steps): what a snapshot's walls carry.
  void latestWallMeans(std::vector<double>& pressure, std::vector<double>& shear) const;
  // The bins, their areas and the window, as the output file's header describes them.
  void describe(io::FileHeader& header, std::int64_t seriesInterval) const;

  // Collective.
  void save(io::CheckpointWriter& out, const parallel::Context& context) const;
  void restore(const io::CheckpointReader& in, bool root);

 private:
  // One series interval's sums over all ranks.
  struct Interval {
    std::vector<double> sums;
    std::int64_t steps = 0;
  };
  void mapRow(const std::vector<double>& window, std::int64_t steps, io::SeriesRow& row) const;
  std::vector<double> windowSums(std::int64_t& steps) const;  // over the window's intervals
  void wallMeans(const std::vector<double>& window, std::int64_t steps, std::vector<double>& pressure,
                 std::vector<double>& shear) const;
  static void meanStress(double normal, const Vec3& inPlane, double area, std::int64_t steps, double& pressure,
                         double& shear);

  const scene::WallStress& config_;
  World& world_;
  std::vector<double> area_;      // m², (wall, bin)
  std::vector<double> mapArea_;   // m², (wall, row, column)
  std::vector<Interval> window_;  // the last windowRows_ intervals, oldest first
  std::int64_t windowRows_ = 1;
};

}  // namespace silodem::run
