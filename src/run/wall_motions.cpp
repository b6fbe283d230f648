#include "silodem/run/wall_motions.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "silodem/core/error.hpp"
#include "silodem/core/format.hpp"

namespace silodem::run {

void WallMotions::setUp(const scene::Scene& scene) {
  motions_.clear();
  for (const auto& spec : scene.motions) {
    Motion m;
    m.spec = spec;
    m.started = !spec.startedByStage;
    m.start = spec.start;
    motions_.push_back(std::move(m));
  }
  motionsOfWall_.assign(scene.walls.size(), {});
  initialVertices_.clear();
  wallNames_.clear();
  for (const auto& wall : scene.walls) {
    initialVertices_.push_back(wall.vertices);
    wallNames_.push_back(wall.name);
  }
  for (std::size_t k = 0; k < motions_.size(); ++k)
    for (int w : motions_[k].spec.walls) motionsOfWall_[static_cast<std::size_t>(w)].push_back(static_cast<int>(k));
  verticesAtRebuild_.assign(scene.walls.size(), {});
  servoWalls_.clear();
  for (const auto& m : motions_)
    if (m.spec.kind == scene::WallMotion::Kind::Servo)
      for (int w : m.spec.walls)
        if (std::find(servoWalls_.begin(), servoWalls_.end(), w) == servoWalls_.end()) servoWalls_.push_back(w);
  velocities_.assign(any() ? scene.walls.size() : 0, geometry::WallVelocity{});
}

double WallMotions::Motion::elapsed(double time) const {
  return std::clamp(time - start, 0.0, spec.duration);
}

WallMotions::Pose WallMotions::Motion::pose(double time) const {
  Pose p;
  const double tau = elapsed(time);
  using Kind = scene::WallMotion::Kind;
  switch (spec.kind) {
    case Kind::Translation:
      p.translation = spec.velocity.integral(tau);
      break;
    case Kind::Oscillation:
      p.translation =
          spec.amplitude * (std::sin(2.0 * std::numbers::pi * spec.frequency * tau + spec.phase) - std::sin(spec.phase));
      break;
    case Kind::Rotation:
      p.rotation = Eigen::AngleAxisd(spec.angularVelocity.integral(tau), spec.axis).toRotationMatrix();
      p.translation = spec.point - p.rotation * spec.point;
      break;
    case Kind::Servo:
      p.translation = servoOffset * spec.direction;
      break;
  }
  return p;
}

geometry::WallVelocity WallMotions::Motion::velocity(double time) const {
  geometry::WallVelocity v;
  if (!activeAt(time)) return v;
  const double tau = time - start;
  using Kind = scene::WallMotion::Kind;
  switch (spec.kind) {
    case Kind::Translation:
      v.linear = spec.velocity.at(tau);
      break;
    case Kind::Oscillation: {
      const double omega = 2.0 * std::numbers::pi * spec.frequency;
      v.linear = spec.amplitude * (omega * std::cos(omega * tau + spec.phase));
      break;
    }
    case Kind::Rotation:
      v.angular = spec.angularVelocity.at(tau) * spec.axis;
      v.pivot = spec.point;
      break;
    case Kind::Servo:
      v.linear = servoSpeed * spec.direction;
      break;
  }
  return v;
}

void WallMotions::start(int motion, double time) {
  Motion& m = motions_[static_cast<std::size_t>(motion)];
  for (int w : m.spec.walls)
    for (int other : motionsOfWall_[static_cast<std::size_t>(w)]) {
      const Motion& o = motions_[static_cast<std::size_t>(other)];
      if (other != motion && o.started && time >= o.start && time < o.start + o.spec.duration)
        throw InputError(m.spec.where, "a move stage starts this [[motion]] at t = " + formatNumber(time, 6) +
                                           " s while the [[motion]] at line " + std::to_string(o.spec.where.line) +
                                           " still moves its wall \"" + wallNames_[static_cast<std::size_t>(w)] +
                                           "\" (until t = " + formatNumber(o.start + o.spec.duration, 6) +
                                           " s); a wall takes one motion at a time: give the other a duration or stop");
    }
  m.started = true;
  m.start = time;
}

void WallMotions::advance(double time, double dt, std::vector<geometry::Wall>& walls) {
  const double middle = time - 0.5 * dt;
  for (auto& m : motions_)
    if (m.spec.kind == scene::WallMotion::Kind::Servo && m.activeAt(middle)) m.servoOffset += m.servoSpeed * dt;
  placeWalls(time, dt, walls);
}

void WallMotions::place(double time, double dt, std::vector<geometry::Wall>& walls) { placeWalls(time, dt, walls); }

void WallMotions::placeWalls(double time, double dt, std::vector<geometry::Wall>& walls) {
  const double middle = time - 0.5 * dt;
  std::vector<int>& order = orderScratch_;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const auto& mine = motionsOfWall_[w];
    if (mine.empty()) continue;
    // One after the other, in the order they started: each moves the wall from where the last left it.
    order.assign(mine.begin(), mine.end());
    std::erase_if(order, [&](int k) { return !motions_[static_cast<std::size_t>(k)].started; });
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return motions_[static_cast<std::size_t>(a)].start < motions_[static_cast<std::size_t>(b)].start;
    });
    Pose pose;
    geometry::WallVelocity velocity;
    for (int k : order) {
      const Motion& m = motions_[static_cast<std::size_t>(k)];
      const Pose step = m.pose(time);
      pose.rotation = step.rotation * pose.rotation;
      pose.translation = step.rotation * pose.translation + step.translation;
      if (m.activeAt(middle)) velocity = m.velocity(middle);
    }
    std::vector<Vec3>& vertices = verticesScratch_;
    vertices.clear();
    for (const auto& v : initialVertices_[w]) vertices.push_back(pose.apply(v));
    walls[w].moveTo(vertices);
    velocities_[w] = velocity;
  }
}

void WallMotions::steer(double time, double dt, const std::vector<Vec3>& globalWallForce) {
  for (auto& m : motions_) {
    if (m.spec.kind != scene::WallMotion::Kind::Servo) continue;
    Vec3 force = Vec3::Zero();
    for (int w : m.spec.walls) force += globalWallForce[static_cast<std::size_t>(w)];
    m.servoLoad = -force.dot(m.spec.direction);  // the particles press the walls back against the direction
    // Velocity proportional to the force error, capped: the next step's speed. Before and after the
    // motion there is no target (0 in the series) and the walls stay.
    const bool steering = m.activeAt(time + 0.5 * dt);
    m.servoTarget = steering ? m.spec.targetForce.at(m.elapsed(time)) : 0.0;
    m.servoSpeed =
        steering ? std::clamp(m.spec.gain * (m.servoTarget - m.servoLoad), -m.spec.maxSpeed, m.spec.maxSpeed) : 0.0;
  }
}

double WallMotions::largestMoveSinceRebuild2(const std::vector<geometry::Wall>& walls) const {
  double largest = 0.0;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    if (verticesAtRebuild_[w].empty()) continue;
    for (std::size_t k = 0; k < verticesAtRebuild_[w].size(); ++k)
      largest = std::max(largest, (walls[w].vertices()[k] - verticesAtRebuild_[w][k]).squaredNorm());
  }
  return largest;
}

void WallMotions::noteRebuild(const std::vector<geometry::Wall>& walls) {
  for (std::size_t w = 0; w < walls.size(); ++w)
    if (!motionsOfWall_[w].empty())
      verticesAtRebuild_[w].assign(walls[w].vertices().begin(), walls[w].vertices().end());
}

void WallMotions::placeAsAtRebuild(std::vector<geometry::Wall>& walls) const {
  for (std::size_t w = 0; w < walls.size(); ++w)
    if (!verticesAtRebuild_[w].empty()) walls[w].moveTo(verticesAtRebuild_[w]);
}

std::vector<Vec3> WallMotions::displacements(const std::vector<geometry::Wall>& walls) const {
  std::vector<Vec3> out;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    Vec3 initial = Vec3::Zero();
    for (const auto& v : initialVertices_[w]) initial += v / static_cast<double>(initialVertices_[w].size());
    out.push_back(walls[w].centroid() - initial);
  }
  return out;
}

std::vector<WallMotions::ServoFigures> WallMotions::servoFigures() const {
  std::vector<ServoFigures> out;
  for (const auto& m : motions_)
    if (m.spec.kind == scene::WallMotion::Kind::Servo) out.push_back({m.servoTarget, m.servoLoad});
  return out;
}

std::vector<std::string> WallMotions::servoNames() const {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < motions_.size(); ++k)
    if (motions_[k].spec.kind == scene::WallMotion::Kind::Servo)
      out.push_back(motions_[k].spec.name.empty() ? "motion " + std::to_string(k) : motions_[k].spec.name);
  return out;
}

void WallMotions::save(io::CheckpointWriter& out) const {
  if (!any()) return;
  std::vector<double> state;  // per motion: started, start, servo offset, speed, load, target
  for (const auto& m : motions_)
    state.insert(state.end(), {m.started ? 1.0 : 0.0, m.start, m.servoOffset, m.servoSpeed, m.servoLoad, m.servoTarget});
  out.global("motion_state", state);
  std::vector<double> atRebuild;  // the moved walls' vertices at the last rebuild, in wall order
  for (const auto& vertices : verticesAtRebuild_)
    for (const auto& v : vertices) atRebuild.insert(atRebuild.end(), {v.x(), v.y(), v.z()});
  out.global("wall_vertices_at_rebuild", atRebuild);
}

void WallMotions::restore(const io::CheckpointReader& in) {
  if (!any()) return;
  const auto state = in.doubles("motion_state");
  for (std::size_t k = 0; k < motions_.size(); ++k) {
    const double* s = &state[6 * k];
    motions_[k].started = s[0] != 0.0;
    motions_[k].start = s[1];
    motions_[k].servoOffset = s[2];
    motions_[k].servoSpeed = s[3];
    motions_[k].servoLoad = s[4];
    motions_[k].servoTarget = s[5];
  }
  const auto atRebuild = in.doubles("wall_vertices_at_rebuild");
  std::size_t next = 0;
  for (std::size_t w = 0; w < verticesAtRebuild_.size(); ++w) {
    verticesAtRebuild_[w].clear();
    if (motionsOfWall_[w].empty()) continue;
    for (std::size_t k = 0; k < initialVertices_[w].size(); ++k, next += 3)
      verticesAtRebuild_[w].emplace_back(atRebuild[next], atRebuild[next + 1], atRebuild[next + 2]);
  }
}

}  // namespace silodem::run
