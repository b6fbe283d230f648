#pragma once
// When the contact lists are rebuilt: once some particle may have moved more than half the skin since
// the last rebuild. The decision is made a step ahead, for every rank alike (the same steps on any rank
// count), by a maximum over the ranks that runs in the background while the forces are computed; it
// carries the news of numerical trouble as well. The margin of two of the largest steps covers the step
// between posting and deciding.
#include <array>
#include <optional>

#include "silodem/io/checkpoint.hpp"
#include "silodem/parallel/context.hpp"

namespace silodem::run {

class RebuildSchedule {
 public:
  explicit RebuildSchedule(const parallel::Context& context) : reduction_(context) {}

  struct Decision {
    bool rebuild = false;
    bool troubleSomewhere = false;  // some rank has seen numerical trouble: report it now
  };
  // This step's decision, from the figures posted a step ago (none before the first post: no rebuild).
  Decision decide(double halfSkin);
  // This step's figures for the next step's decision: m², the largest squared move since the last
  // rebuild (0 after a rebuild this step) and this step's largest squared move.
  void post(double largestSinceRebuild2, double largestStep2, bool trouble);
  // Waits for the figures in flight and keeps them for the next decision (a checkpoint holds them).
  void settle();
  void save(io::CheckpointWriter& out) const;
  void restore(const io::CheckpointReader& in);

 private:
  parallel::BackgroundMax reduction_;
  std::optional<std::array<double, 3>> decidedAhead_;  // settled figures, used by the next decision
};

}  // namespace silodem::run
