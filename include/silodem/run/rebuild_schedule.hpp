#pragma once
// When the contact lists are rebuilt: once two particles may have come nearer by more than the skin, or
// a particle and a wall, since the last rebuild. Two particles come nearer by at most twice the largest
// move less a move all share (the middle of all the moves: a stream falling onto a bed, or alone, counts
// by how its grains move apart, not by how fast they fall); a particle and a wall by the two moves. The
// decision is taken each step from that step's moves, by a maximum over the ranks (the same steps on any
// rank count), and needs no margin; it carries the news of numerical trouble as well. (Deciding a step
// ahead, the maximum travelling while the forces are computed, needed a margin of the steps in between:
// under silo-1m's pouring stream nearly 30 % of the skin, for a reduction that costs microseconds.)
#include <array>

#include "silodem/core/vec3.hpp"
#include "silodem/io/checkpoint.hpp"
#include "silodem/parallel/context.hpp"

namespace silodem::run {

class RebuildSchedule {
 public:
  explicit RebuildSchedule(const parallel::Context& context) : context_(context) {}

  struct Decision {
    bool rebuild = false;
    bool troubleSomewhere = false;  // some rank has seen numerical trouble: report it now
  };
  // This rank's figures after this step's drift, m and m²: the particles' largest squared move since the
  // last rebuild less the shared move the drift took, that move's length, the least and the most move
  // per axis; the walls' largest squared move since the last rebuild.
  struct Figures {
    double relativeMove2 = 0.0, sharedMove = 0.0;
    Vec3 leastMove = Vec3::Zero(), mostMove = Vec3::Zero();
    double wallMove2 = 0.0;
    bool trouble = false;
  };
  // This step's decision, from every rank's figures of this step.
  Decision decide(const Figures& figures, double skin);
  // m, the move the next drift's relative moves are taken against: the middle of the least and the most
  // move of the figures decided last, zero after a rebuild.
  const Vec3& sharedMove() const { return sharedMove_; }
  void noteRebuild() { sharedMove_.setZero(); }
  void save(io::CheckpointWriter& out) const;
  void restore(const io::CheckpointReader& in);

 private:
  static constexpr std::size_t figureCount = 10;
  const parallel::Context& context_;
  Vec3 sharedMove_ = Vec3::Zero();
};

}  // namespace silodem::run
