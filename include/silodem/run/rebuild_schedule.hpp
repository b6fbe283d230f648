#pragma once
// When the contact lists are rebuilt: once two particles may have come nearer by more than the skin, or
// a particle and a wall, since the last rebuild. Two particles come nearer by at most twice the largest
// move less a move all share (the middle of all the moves: a stream falling onto a bed, or alone, counts
// by how its grains move apart, not by how fast they fall); a particle and a wall by the two moves. The
// decision is made a step ahead, for every rank alike (the same steps on any rank count), by a maximum
// over the ranks that runs in the background while the forces are computed; it carries the news of
// numerical trouble as well. The margin of two of the largest steps covers the step between posting and
// deciding.
#include <array>
#include <optional>

#include "silodem/core/vec3.hpp"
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
  // This step's figures for the next step's decision (all 0 after a rebuild this step), m and m²: the
  // particles' largest squared move since the last rebuild less the shared move the drift took, that
  // move's length, the least and the most move per axis, this step's largest squared move; the walls'
  // largest squared move and step.
  struct Figures {
    double relativeMove2 = 0.0, sharedMove = 0.0, step2 = 0.0;
    Vec3 leastMove = Vec3::Zero(), mostMove = Vec3::Zero();
    double wallMove2 = 0.0, wallStep2 = 0.0;
    bool trouble = false;
  };
  // This step's decision, from the figures posted a step ago (none before the first post: no rebuild).
  Decision decide(double skin);
  void post(const Figures& figures);
  // m, the move the next drift's relative moves are taken against: the middle of the least and the most
  // move of the figures decided last, zero after a rebuild.
  const Vec3& sharedMove() const { return sharedMove_; }
  void noteRebuild() { sharedMove_.setZero(); }
  // Waits for the figures in flight and keeps them for the next decision (a checkpoint holds them).
  void settle();
  void save(io::CheckpointWriter& out) const;
  void restore(const io::CheckpointReader& in);

 private:
  static constexpr std::size_t figureCount = 12;
  parallel::BackgroundMax reduction_;
  std::optional<std::array<double, figureCount>> decidedAhead_;  // settled figures, used by the next decision
  Vec3 sharedMove_ = Vec3::Zero();
};

}  // namespace silodem::run
