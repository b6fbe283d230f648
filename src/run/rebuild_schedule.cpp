#include "silodem/run/rebuild_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace silodem::run {

// The figures as maxima over the ranks: the least moves go negated.
namespace {
enum Figure { RelativeMove2, SharedMove, Step2, WallMove2, WallStep2, Trouble, MostMove, NegatedLeastMove = MostMove + 3 };
}

RebuildSchedule::Decision RebuildSchedule::decide(double skin) {
  static_assert(NegatedLeastMove + 3 == figureCount);
  Decision decision;
  if (!decidedAhead_ && !reduction_.running()) return decision;
  std::array<double, figureCount> global;
  if (decidedAhead_) {
    global = *decidedAhead_;
    decidedAhead_.reset();
  } else {
    const auto result = reduction_.finish();
    std::copy(result.begin(), result.end(), global.begin());
  }
  decision.troubleSomewhere = global[Trouble] > 0.0;
  const double step = std::sqrt(global[Step2]), wallStep = std::sqrt(global[WallStep2]);
  const bool pairs = 2.0 * (std::sqrt(global[RelativeMove2]) + 2.0 * step) > skin;
  const double move = std::sqrt(global[RelativeMove2]) + global[SharedMove];  // at most, any particle's
  const bool walls = move + std::sqrt(global[WallMove2]) + 2.0 * (step + wallStep) > skin;
  decision.rebuild = pairs || walls;
  for (int k = 0; k < 3; ++k) {
    const double middle = 0.5 * (global[MostMove + k] - global[NegatedLeastMove + k]);
    sharedMove_[k] = std::isfinite(middle) ? middle : 0.0;  // none moved (no particles), or trouble
  }
  return decision;
}

void RebuildSchedule::post(const Figures& f) {
  std::array<double, figureCount> local{};
  local[RelativeMove2] = f.relativeMove2;
  local[SharedMove] = f.sharedMove;
  local[Step2] = f.step2;
  local[WallMove2] = f.wallMove2;
  local[WallStep2] = f.wallStep2;
  local[Trouble] = f.trouble ? 1.0 : 0.0;
  for (int k = 0; k < 3; ++k) {
    local[MostMove + k] = f.mostMove[k];
    local[NegatedLeastMove + k] = -f.leastMove[k];
  }
  reduction_.start(local);
}

void RebuildSchedule::settle() {
  if (!reduction_.running()) return;
  const auto result = reduction_.finish();
  decidedAhead_.emplace();
  std::copy(result.begin(), result.end(), decidedAhead_->begin());
}

// "decided_ahead": the shared move, then the settled figures if any.
void RebuildSchedule::save(io::CheckpointWriter& out) const {
  std::vector<double> figures(sharedMove_.data(), sharedMove_.data() + 3);
  if (decidedAhead_) figures.insert(figures.end(), decidedAhead_->begin(), decidedAhead_->end());
  out.global("decided_ahead", figures);
}

void RebuildSchedule::restore(const io::CheckpointReader& in) {
  const auto figures = in.doubles("decided_ahead");
  decidedAhead_.reset();
  sharedMove_.setZero();
  if (figures.size() >= 3) sharedMove_ = Vec3(figures[0], figures[1], figures[2]);
  if (figures.size() == 3 + figureCount) {
    decidedAhead_.emplace();
    std::copy(figures.begin() + 3, figures.end(), decidedAhead_->begin());
  }
}

}  // namespace silodem::run
