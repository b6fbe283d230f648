#include "wall_stress_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "saved_state.hpp"

namespace silodem::run {

WallStressSampler::WallStressSampler(const scene::WallStress& config, World& world, std::int64_t seriesInterval)
    : config_(config), world_(world) {
  if (config.bins == 0) return;
  world_.wallStress.setUp(config.bins, config.zMin, config.zMax, world_.walls, config.mapRows, config.mapColumns);
  for (std::size_t w = 0; w < world_.wallStress.frames.size(); ++w) {
    const auto areas = world_.wallStress.frames[w].cellAreas(world_.walls[w], config.mapRows, config.mapColumns);
    mapArea_.insert(mapArea_.end(), areas.begin(), areas.end());
  }
  const double height = (config.zMax - config.zMin) / config.bins;
  area_.assign(world_.walls.size() * config.bins, 0.0);
  for (std::size_t w = 0; w < world_.walls.size(); ++w) {
    const geometry::Wall& wall = world_.walls[w];
    const double z = wall.boundsMin().z();
    if (z == wall.boundsMax().z()) {
      // A horizontal wall on a bin edge would lie in both bins (or, at z_max, in the last one): its area
      // goes to the one bin its contacts are binned in, as WallStressSums::add bins them.
      const double u = (z - config.zMin) * world_.wallStress.binsPerMetre;
      if (u >= 0.0 && u < config.bins) area_[w * config.bins + static_cast<int>(u)] = wall.areaBetweenHeights(z, z);
      continue;
    }
    for (int b = 0; b < config.bins; ++b)
      area_[w * config.bins + b] = wall.areaBetweenHeights(config.zMin + b * height, config.zMin + (b + 1) * height);
  }
  windowRows_ =
      seriesInterval > 0 ? std::max<std::int64_t>(1, std::llround(config.window / (seriesInterval * world_.dt))) : 1;
}

// The sums since the last row, over all ranks, join the window; the row gets the window's means.
void WallStressSampler::row(const parallel::Context& context, io::SeriesRow& row) {
  auto& sums = world_.wallStress;
  context.sumExact(sums.sums);
  Interval part;
  part.steps = sums.steps;  // the same on every rank
  for (auto& sum : sums.sums) part.sums.push_back(sum.value());
  sums.clear();
  window_.push_back(std::move(part));
  while (static_cast<std::int64_t>(window_.size()) > windowRows_) window_.erase(window_.begin());

  const int bins = sums.bins;
  const std::size_t walls = world_.walls.size();
  constexpr int C = contact::WallStressSums::components;
  std::int64_t steps = 0;
  const std::vector<double> window = windowSums(steps);
  wallMeans(window, steps, row.wallMeanPressure, row.wallMeanShear);
  row.wallPressure.resize(walls * bins);
  row.wallShear.resize(walls * bins);
  for (std::size_t w = 0; w < walls; ++w)
    for (int b = 0; b < bins; ++b) {
      const double* v = &window[(w * bins + b) * C];
      meanStress(v[0], Vec3(v[1], v[2], v[3]), area_[w * bins + b], steps, row.wallPressure[w * bins + b],
                 row.wallShear[w * bins + b]);
    }
  mapRow(window, steps, row);
  row.siloPressure.resize(bins);
  row.siloShear.resize(bins);
  for (int b = 0; b < bins; ++b) {
    double normal = 0.0, area = 0.0;
    Vec3 inPlane = Vec3::Zero();
    for (int w : config_.profileWalls) {
      const double* v = &window[(static_cast<std::size_t>(w) * bins + b) * C];
      normal += v[0];
      inPlane += Vec3(v[1], v[2], v[3]);
      area += area_[static_cast<std::size_t>(w) * bins + b];
    }
    meanStress(normal, inPlane, area, steps, row.siloPressure[b], row.siloShear[b]);
  }
}

std::vector<double> WallStressSampler::windowSums(std::int64_t& steps) const {
  std::vector<double> window(world_.wallStress.sums.size(), 0.0);
  steps = 0;
  for (const auto& p : window_) {  // oldest first: a fixed order of rounding
    steps += p.steps;
    for (std::size_t k = 0; k < window.size(); ++k) window[k] += p.sums[k];
  }
  return window;
}

void WallStressSampler::meanStress(double normal, const Vec3& inPlane, double area, std::int64_t steps,
                                   double& pressure, double& shear) {
  if (steps == 0 || !(area > 0.0)) {
    pressure = shear = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  pressure = normal / (static_cast<double>(steps) * area);
  shear = inPlane.norm() / (static_cast<double>(steps) * area);
}

// Per wall, its bins together.
void WallStressSampler::wallMeans(const std::vector<double>& window, std::int64_t steps,
                                  std::vector<double>& pressure, std::vector<double>& shear) const {
  const int bins = world_.wallStress.bins;
  constexpr int C = contact::WallStressSums::components;
  const std::size_t walls = world_.walls.size();
  pressure.resize(walls);
  shear.resize(walls);
  for (std::size_t w = 0; w < walls; ++w) {
    double normal = 0.0, area = 0.0;
    Vec3 inPlane = Vec3::Zero();
    for (int b = 0; b < bins; ++b) {
      const double* v = &window[(w * bins + b) * C];
      normal += v[0];
      inPlane += Vec3(v[1], v[2], v[3]);
      area += area_[w * bins + b];
    }
    meanStress(normal, inPlane, area, steps, pressure[w], shear[w]);
  }
}

void WallStressSampler::latestWallMeans(std::vector<double>& pressure, std::vector<double>& shear) const {
  std::int64_t steps = 0;
  const std::vector<double> window = windowSums(steps);
  wallMeans(window, steps, pressure, shear);
}

// The load map's part of the row: over the window, the mean of the cells' sums and, of their pressure
// row by row, the largest and the standard deviation.
void WallStressSampler::mapRow(const std::vector<double>& window, std::int64_t steps, io::SeriesRow& row) const {
  const auto& sums = world_.wallStress;
  if (sums.rows == 0) return;
  constexpr int C = contact::WallStressSums::mapComponents;
  const std::size_t cells = mapArea_.size(), offset = sums.heightSums();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  row.mapPressure.assign(cells, nan);
  row.mapPressureMax.assign(cells, nan);
  row.mapPressureStd.assign(cells, nan);
  row.mapShear.assign(2 * cells, nan);
  row.mapFrictionRatio.assign(cells, nan);
  for (std::size_t k = 0; k < cells; ++k) {
    const double area = mapArea_[k];
    if (steps == 0 || !(area > 0.0)) continue;
    const double* v = &window[offset + k * C];
    const double perStep = 1.0 / (static_cast<double>(steps) * area);
    row.mapPressure[k] = v[0] * perStep;
    row.mapShear[2 * k] = v[1] * perStep;
    row.mapShear[2 * k + 1] = v[2] * perStep;
    if (v[4] > 0.0) row.mapFrictionRatio[k] = v[3] / v[4];
    double largest = -std::numeric_limits<double>::infinity(), sum = 0.0, squares = 0.0;
    int counted = 0;
    for (const auto& part : window_) {
      if (part.steps == 0) continue;
      const double p = part.sums[offset + k * C] / (static_cast<double>(part.steps) * area);
      largest = std::max(largest, p);
      sum += p;
      squares += p * p;
      ++counted;
    }
    row.mapPressureMax[k] = largest;
    const double mean = sum / counted;
    row.mapPressureStd[k] = std::sqrt(std::max(0.0, squares / counted - mean * mean));
  }
}

void WallStressSampler::describe(io::FileHeader& header, std::int64_t seriesInterval) const {
  if (!active()) return;
  for (int b = 0; b <= config_.bins; ++b)
    header.stressBinEdges.push_back(config_.zMin + (config_.zMax - config_.zMin) * b / config_.bins);
  header.stressWallArea = area_;
  header.stressProfileWalls.assign(config_.profileWalls.begin(), config_.profileWalls.end());
  header.stressWindow = static_cast<double>(windowRows_ * seriesInterval) * world_.dt;
  const auto& sums = world_.wallStress;
  if (sums.rows == 0) return;
  header.mapRows = sums.rows;
  header.mapColumns = sums.columns;
  header.mapArea = mapArea_;
  for (std::size_t w = 0; w < sums.frames.size(); ++w) {
    const auto& frame = sums.frames[w];
    Vec3 across, up;
    frame.axes(world_.walls[w], across, up);
    header.mapOrigin.push_back(world_.walls[w].vertices()[0]);
    header.mapAcross.push_back(across);
    header.mapUp.push_back(up);
    header.mapAcrossRange.insert(header.mapAcrossRange.end(),
                                 {frame.acrossMin, frame.acrossMin + sums.columns / frame.acrossPerCell});
    header.mapUpRange.insert(header.mapUpRange.end(), {frame.upMin, frame.upMin + sums.rows / frame.upPerCell});
  }
}

// The window's intervals and the sums since the last row, over all ranks.
void WallStressSampler::save(io::CheckpointWriter& out, const parallel::Context& context) const {
  std::vector<double> window;
  std::vector<std::int64_t> windowSteps;
  for (const auto& part : window_) {
    window.insert(window.end(), part.sums.begin(), part.sums.end());
    windowSteps.push_back(part.steps);
  }
  out.global("stress_window", window);
  out.global("stress_window_steps", windowSteps);
  std::vector<ForceSum> current = world_.wallStress.sums;
  context.sumExact(current);
  std::vector<std::int64_t> limbs;
  for (auto& sum : current) limbs.insert(limbs.end(), sum.raw().begin(), sum.raw().end());
  out.global("stress_current_limbs", limbs);
  out.attribute("stress_current_steps", world_.wallStress.steps);
}

// The sums since the last row go to root alone (the others start from zero): summed over ranks at the
// next row, they come out the same.
void WallStressSampler::restore(const io::CheckpointReader& in, bool root) {
  auto& stress = world_.wallStress;
  const auto window = in.doubles("stress_window");
  const auto windowSteps = in.integers("stress_window_steps");
  const auto limbs = in.integers("stress_current_limbs");
  if (limbs.size() != stress.sums.size() * ForceSum::limbs) throw CheckpointMismatch("its wall-stress bins differ");
  window_.clear();
  const std::size_t width = stress.sums.size();
  for (std::size_t k = 0; k < windowSteps.size(); ++k)
    window_.push_back(
        {std::vector<double>(window.begin() + k * width, window.begin() + (k + 1) * width), windowSteps[k]});
  stress.clear();
  if (root)
    for (std::size_t k = 0; k < stress.sums.size(); ++k)
      std::copy_n(limbs.begin() + k * ForceSum::limbs, ForceSum::limbs, stress.sums[k].raw().begin());
  stress.steps = in.integerAttribute("stress_current_steps");
}

}  // namespace silodem::run
