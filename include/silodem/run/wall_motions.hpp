#pragma once
// The walls' motions ([[motion]]): where each moving wall is at a time, how fast its points move, and
// the servos' state. A prescribed wall's place is a pure function of time (its vertices are computed
// afresh from the scene's each step); a servo's is its offset, advanced by a speed computed from the
// exact global force on its walls, so every rank moves it alike.
#include <array>
#include <span>
#include <string>
#include <vector>

#include "silodem/core/exact_sum.hpp"
#include "silodem/core/vec3.hpp"
#include "silodem/geometry/wall.hpp"
#include "silodem/io/checkpoint.hpp"
#include "silodem/scene/scene.hpp"

namespace silodem::run {

class WallMotions {
 public:
  void setUp(const scene::Scene& scene);
  bool any() const { return !motions_.empty(); }
  bool steers() const { return !servoWalls_.empty(); }
  const std::vector<int>& servoWalls() const { return servoWalls_; }  // the walls servos move

  // A move stage: starts the motion at `time`; throws InputError when one of its walls is still moving.
  void start(int motion, double time);
  // Steps the servos over the step that ends at `time`, then places every moved wall where it is at
  // `time` and notes the velocities of its points over that step (at time − dt/2).
  void advance(double time, double dt, std::vector<geometry::Wall>& walls);
  // Places the walls at `time` without stepping the servos (after a restart).
  void place(double time, double dt, std::vector<geometry::Wall>& walls);
  std::span<const geometry::WallVelocity> velocities() const { return velocities_; }
  // After the forces at `time`: each servo's load and its speed over the next step, from the global
  // force on each wall (summed over the ranks by the caller).
  void steer(double time, double dt, const std::vector<Vec3>& globalWallForce);
  // m², the largest squared move of a wall point since the last rebuild.
  double largestMoveSinceRebuild2(const std::vector<geometry::Wall>& walls) const;
  void noteRebuild(const std::vector<geometry::Wall>& walls);
  // The walls as they were at the last rebuild (a restart builds its lists there), and back.
  void placeAsAtRebuild(std::vector<geometry::Wall>& walls) const;

  bool moves(int wall) const { return !motionsOfWall_[static_cast<std::size_t>(wall)].empty(); }
  // m, each wall's centroid from where it started.
  std::vector<Vec3> displacements(const std::vector<geometry::Wall>& walls) const;
  struct ServoFigures {
    double target = 0.0, load = 0.0;  // N
  };
  std::vector<ServoFigures> servoFigures() const;  // by servo, in scene order
  std::vector<std::string> servoNames() const;     // a servo's name, or "motion N"

  void save(io::CheckpointWriter& out) const;
  void restore(const io::CheckpointReader& in);

 private:
  struct Pose {
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Vec3 translation = Vec3::Zero();
    Vec3 apply(const Vec3& x) const { return rotation * x + translation; }
  };
  struct Motion {
    scene::WallMotion spec;
    bool started = false;  // a motion a stage starts waits for it
    double start = 0.0;    // s
    double servoOffset = 0.0, servoSpeed = 0.0, servoLoad = 0.0, servoTarget = 0.0;
    double elapsed(double time) const;  // since the start, within [0, duration]
    bool activeAt(double time) const { return started && time >= start && time < start + spec.duration; }
    Pose pose(double time) const;
    geometry::WallVelocity velocity(double time) const;
  };
  void placeWalls(double time, double dt, std::vector<geometry::Wall>& walls);

  std::vector<Motion> motions_;
  std::vector<std::vector<int>> motionsOfWall_;      // by wall, in scene order
  std::vector<std::vector<Vec3>> initialVertices_;   // by wall, as the scene gives them
  std::vector<std::string> wallNames_;
  std::vector<std::vector<Vec3>> verticesAtRebuild_;  // moved walls only (others empty)
  std::vector<geometry::WallVelocity> velocities_;   // by wall; zero for walls at rest
  std::vector<int> servoWalls_;
  std::vector<int> orderScratch_;          // placeWalls' buffers, kept so that a step allocates nothing
  std::vector<Vec3> verticesScratch_;
};

}  // namespace silodem::run
