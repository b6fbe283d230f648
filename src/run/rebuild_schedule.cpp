#include "silodem/run/rebuild_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace silodem::run {

// The figures as maxima over the ranks: the least moves go negated.
namespace {
enum Figure { RelativeMove2, SharedMove, WallMove2, Trouble, MostMove, NegatedLeastMove = MostMove + 3 };
}

RebuildSchedule::Decision RebuildSchedule::decide(const Figures& f, double skin) {
  static_assert(NegatedLeastMove + 3 == figureCount);
  std::array<double, figureCount> global{};
  global[RelativeMove2] = f.relativeMove2;
  global[SharedMove] = f.sharedMove;
  global[WallMove2] = f.wallMove2;
  global[Trouble] = f.trouble ? 1.0 : 0.0;
  for (int k = 0; k < 3; ++k) {
    global[MostMove + k] = f.mostMove[k];
    global[NegatedLeastMove + k] = -f.leastMove[k];
  }
  context_.maxInPlace(global);

  Decision decision;
  decision.troubleSomewhere = global[Trouble] > 0.0;
  const double relative = std::sqrt(global[RelativeMove2]);
  const bool pairs = 2.0 * relative > skin;
  const double move = relative + global[SharedMove];  // at most, any particle's
  const bool walls = move + std::sqrt(global[WallMove2]) > skin;
  decision.rebuild = pairs || walls;
  for (int k = 0; k < 3; ++k) {
    const double middle = 0.5 * (global[MostMove + k] - global[NegatedLeastMove + k]);
    sharedMove_[k] = std::isfinite(middle) ? middle : 0.0;  // none moved (no particles), or trouble
  }
  return decision;
}

// "decided_ahead": the shared move (a checkpoint of an earlier build has the figures of a decision a step
// ahead after it, which nothing needs now).
void RebuildSchedule::save(io::CheckpointWriter& out) const {
  const std::vector<double> figures(sharedMove_.data(), sharedMove_.data() + 3);
  out.global("decided_ahead", figures);
}

void RebuildSchedule::restore(const io::CheckpointReader& in) {
  const auto figures = in.doubles("decided_ahead");
  sharedMove_.setZero();
  if (figures.size() >= 3) sharedMove_ = Vec3(figures[0], figures[1], figures[2]);
}

}  // namespace silodem::run
