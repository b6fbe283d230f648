#include "silodem/run/rebuild_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace silodem::run {

RebuildSchedule::Decision RebuildSchedule::decide(double halfSkin) {
  Decision decision;
  if (!decidedAhead_ && !reduction_.running()) return decision;
  std::array<double, 3> global;
  if (decidedAhead_) {
    global = *decidedAhead_;
    decidedAhead_.reset();
  } else {
    const auto result = reduction_.finish();
    std::copy(result.begin(), result.end(), global.begin());
  }
  decision.troubleSomewhere = global[2] > 0.0;
  decision.rebuild = std::sqrt(global[0]) + 2.0 * std::sqrt(global[1]) > halfSkin;
  return decision;
}

void RebuildSchedule::post(double largestSinceRebuild2, double largestStep2, bool trouble) {
  const double local[3] = {largestSinceRebuild2, largestStep2, trouble ? 1.0 : 0.0};
  reduction_.start(local);
}

void RebuildSchedule::settle() {
  if (!reduction_.running()) return;
  const auto result = reduction_.finish();
  decidedAhead_ = std::array<double, 3>{result[0], result[1], result[2]};
}

void RebuildSchedule::save(io::CheckpointWriter& out) const {
  std::vector<double> figures;
  if (decidedAhead_) figures.assign(decidedAhead_->begin(), decidedAhead_->end());
  out.global("decided_ahead", figures);
}

void RebuildSchedule::restore(const io::CheckpointReader& in) {
  const auto figures = in.doubles("decided_ahead");
  decidedAhead_.reset();
  if (figures.size() == 3) decidedAhead_ = std::array<double, 3>{figures[0], figures[1], figures[2]};
}

}  // namespace silodem::run
