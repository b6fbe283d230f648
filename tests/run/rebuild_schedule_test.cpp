// The skin's criterion (rebuild_schedule.hpp): two particles come nearer by at most twice their largest
// move less the move all share, a particle and a wall by both their moves; decided from the step's own
// figures, without a margin. Figures in units of the skin.
#include <gtest/gtest.h>

#include "silodem/run/rebuild_schedule.hpp"

namespace {

using silodem::Vec3;
using silodem::run::RebuildSchedule;

constexpr double skin = 1e-3;  // m

bool rebuildAfter(RebuildSchedule& schedule, const RebuildSchedule::Figures& figures) {
  return schedule.decide(figures, skin).rebuild;
}

TEST(RebuildSchedule, NothingMovedNoRebuild) {
  const silodem::parallel::Context context;
  RebuildSchedule schedule(context);
  EXPECT_FALSE(rebuildAfter(schedule, RebuildSchedule::Figures{}));
  EXPECT_EQ(schedule.sharedMove(), Vec3::Zero());
}

// A lattice falling as one (every grain 0.9 skin down): no pair comes nearer, so only the walls call
// for a rebuild, once the grains have fallen the skin.
TEST(RebuildSchedule, ParticlesMovingAsOneRebuildForTheWallsOnly) {
  const silodem::parallel::Context context;
  RebuildSchedule schedule(context);
  RebuildSchedule::Figures figures;
  figures.leastMove = figures.mostMove = Vec3(0.0, 0.0, -0.9 * skin);
  figures.sharedMove = 0.9 * skin;  // the drift took the fall as the shared move: no relative move
  EXPECT_FALSE(rebuildAfter(schedule, figures));
  EXPECT_EQ(schedule.sharedMove(), Vec3(0.0, 0.0, -0.9 * skin));  // the middle of the least and most move
  figures.sharedMove = 1.01 * skin;
  EXPECT_TRUE(rebuildAfter(schedule, figures));
}

// A stream falling onto a bed at rest: the bed has not moved, the stream 0.98 skin, so the shared move
// is 0.49 skin down and each moves 0.49 skin from it. The two come nearer by at most 0.98 skin: no
// rebuild (half the skin of the largest move, the rule of LIGGGHTS and LAMMPS, would have rebuilt at
// 0.5), until the stream has fallen more than the skin.
TEST(RebuildSchedule, AStreamOntoABedRebuildsWhenItHasFallenTheSkin) {
  const silodem::parallel::Context context;
  RebuildSchedule schedule(context);
  RebuildSchedule::Figures figures;
  figures.leastMove = Vec3(0.0, 0.0, -0.98 * skin);
  figures.mostMove = Vec3::Zero();
  figures.relativeMove2 = (0.49 * skin) * (0.49 * skin);
  figures.sharedMove = 0.49 * skin;
  EXPECT_FALSE(rebuildAfter(schedule, figures));
  EXPECT_NEAR(schedule.sharedMove().z(), -0.49 * skin, 1e-18);
  figures.relativeMove2 = (0.51 * skin) * (0.51 * skin);
  EXPECT_TRUE(rebuildAfter(schedule, figures));
}

// A moving wall and a particle come nearer by both their moves.
TEST(RebuildSchedule, AParticleAndAMovingWallByBothTheirMoves) {
  const silodem::parallel::Context context;
  RebuildSchedule schedule(context);
  RebuildSchedule::Figures figures;
  figures.sharedMove = 0.5 * skin;
  figures.leastMove = figures.mostMove = Vec3(0.5 * skin, 0.0, 0.0);
  figures.wallMove2 = (0.49 * skin) * (0.49 * skin);
  EXPECT_FALSE(rebuildAfter(schedule, figures));
  figures.wallMove2 = (0.51 * skin) * (0.51 * skin);  // 0.5 + 0.51 = 1.01 skin
  EXPECT_TRUE(rebuildAfter(schedule, figures));
}

TEST(RebuildSchedule, CarriesTheNewsOfTrouble) {
  const silodem::parallel::Context context;
  RebuildSchedule schedule(context);
  RebuildSchedule::Figures figures;
  figures.trouble = true;
  const auto decision = schedule.decide(figures, skin);
  EXPECT_TRUE(decision.troubleSomewhere);
  EXPECT_FALSE(decision.rebuild);
}

// A rebuild starts the moves afresh: the shared move goes back to zero.
TEST(RebuildSchedule, ARebuildZeroesTheSharedMove) {
  const silodem::parallel::Context context;
  RebuildSchedule schedule(context);
  RebuildSchedule::Figures figures;
  figures.leastMove = Vec3(0.1 * skin, 0.0, -0.4 * skin);
  figures.mostMove = Vec3(0.3 * skin, 0.0, 0.0);
  EXPECT_FALSE(rebuildAfter(schedule, figures));
  const Vec3 middle(0.2 * skin, 0.0, -0.2 * skin);  // of the least and the most move, per axis
  for (int axis = 0; axis < 3; ++axis) EXPECT_NEAR(schedule.sharedMove()[axis], middle[axis], 1e-18) << axis;
  schedule.noteRebuild();
  EXPECT_EQ(schedule.sharedMove(), Vec3::Zero());
}

}  // namespace
