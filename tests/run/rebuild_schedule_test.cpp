// The skin's criterion (rebuild_schedule.hpp): two particles come nearer by at most twice their largest
// move less the move all share, a particle and a wall by both their moves; the decision carries a margin
// of two of the last step's largest steps. Figures in units of the skin.
#include <gtest/gtest.h>

#include "silodem/run/rebuild_schedule.hpp"

namespace {

using silodem::Vec3;
using silodem::run::RebuildSchedule;

constexpr double skin = 1e-3;  // m

// The decision of the step after these figures were posted.
bool rebuildAfter(RebuildSchedule& schedule, const RebuildSchedule::Figures& figures) {
  schedule.post(figures);
  return schedule.decide(skin).rebuild;
}

TEST(RebuildSchedule, NoFiguresNoRebuild) {
  const silodem::parallel::Context context;
  RebuildSchedule schedule(context);
  EXPECT_FALSE(schedule.decide(skin).rebuild);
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

// A stream falling onto a bed at rest: the bed has not moved, the stream 0.8 skin, so the shared move is
// 0.4 skin down and each moves 0.4 skin from it. The two come nearer by at most 0.8 skin: no rebuild
// (half the skin of the largest move, the rule of LIGGGHTS and LAMMPS, would have rebuilt), until the
// margin of the steps makes it more than the skin.
TEST(RebuildSchedule, AStreamOntoABedRebuildsWhenItHasFallenTheSkin) {
  const silodem::parallel::Context context;
  RebuildSchedule schedule(context);
  RebuildSchedule::Figures figures;
  figures.leastMove = Vec3(0.0, 0.0, -0.8 * skin);
  figures.mostMove = Vec3::Zero();
  figures.relativeMove2 = (0.4 * skin) * (0.4 * skin);
  figures.sharedMove = 0.4 * skin;
  figures.step2 = (0.04 * skin) * (0.04 * skin);  // 2 (0.4 + 2 × 0.04) = 0.96 skin
  EXPECT_FALSE(rebuildAfter(schedule, figures));
  EXPECT_NEAR(schedule.sharedMove().z(), -0.4 * skin, 1e-18);
  figures.step2 = (0.06 * skin) * (0.06 * skin);  // 2 (0.4 + 2 × 0.06) = 1.04 skin
  EXPECT_TRUE(rebuildAfter(schedule, figures));
}

// A moving wall and a particle come nearer by both their moves and steps.
TEST(RebuildSchedule, AParticleAndAMovingWallByBothTheirMoves) {
  const silodem::parallel::Context context;
  RebuildSchedule schedule(context);
  RebuildSchedule::Figures figures;
  figures.sharedMove = 0.5 * skin;
  figures.leastMove = figures.mostMove = Vec3(0.5 * skin, 0.0, 0.0);
  figures.wallMove2 = (0.45 * skin) * (0.45 * skin);
  EXPECT_FALSE(rebuildAfter(schedule, figures));
  figures.wallStep2 = (0.03 * skin) * (0.03 * skin);  // 0.5 + 0.45 + 2 × 0.03 = 1.01 skin
  EXPECT_TRUE(rebuildAfter(schedule, figures));
}

TEST(RebuildSchedule, CarriesTheNewsOfTrouble) {
  const silodem::parallel::Context context;
  RebuildSchedule schedule(context);
  RebuildSchedule::Figures figures;
  figures.trouble = true;
  schedule.post(figures);
  const auto decision = schedule.decide(skin);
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
