#pragma once
// A scene as plain data: what the TOML file says, validated, with names resolved to indices.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "silodem/core/error.hpp"
#include "silodem/core/time_table.hpp"
#include "silodem/render/view.hpp"
#include "silodem/core/vec3.hpp"

namespace silodem::scene {

struct Box {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
  bool contains(const Vec3& p) const { return (p.array() >= min.array()).all() && (p.array() <= max.array()).all(); }
};

struct Simulation {
  double dt = 0.0;              // s
  Vec3 gravity = Vec3::Zero();  // m/s²
  Box domain;                   // m; particles leaving it are removed
  std::uint64_t seed = 1;
  double skin = -1.0;                // m, extra neighbour-list distance; < 0: 0.1 × largest diameter
  double rebalanceThreshold = 1.10;  // repartition the domains when max/mean work per rank exceeds this
  SourceLocation where;
};

// Wall pressure and shear binned by height, averaged over a window of series intervals.
struct WallStress {
  int bins = 0;                   // 0: not sampled
  double zMin = 0.0, zMax = 0.0;  // m, the binned height range
  double window = 0.0;            // s, a whole number of series intervals
  std::vector<int> profileWalls;  // summed into the silo profile
  int mapRows = 0, mapColumns = 0;  // load map cells per wall (up its slope, along it); 0: no map
  SourceLocation where;
};

struct Output {
  std::string file;            // empty: no output file
  double snapshotEvery = 0.0;  // s of simulated time; 0: only at start and end
  double seriesEvery = 0.0;    // s of simulated time; 0: only at start and end
  WallStress wallStress;
  double checkpointEvery = 0.0;    // s of simulated time; 0: only at the end and on a signal
  std::string checkpointFile;      // empty: file with ".h5" replaced by ".checkpoint.h5"
  bool contacts = false;           // snapshots store the contacts and each particle's contact count
  double contactsEvery = 0.0;      // s: only the snapshots at its multiples (and the first and last) do; 0: all
  double renderEvery = 0.0;        // s of simulated time; 0: no pictures during the run
  std::string renderFile;          // numbered PNGs: renderFile + "_NNNNNN.png"
  render::ViewOptions renderView;  // [output.render]
  SourceLocation where;
};

struct Material {
  std::string name;
  double density = 0.0;        // kg/m³
  double youngsModulus = 0.0;  // Pa
  double poissonRatio = 0.0;
  SourceLocation where;
};

// The effective modulus of two materials in contact: E* = [(1 − ν1²)/E1 + (1 − ν2²)/E2]⁻¹ (Johnson (1985)
// Contact Mechanics §4.2).
inline double effectiveModulus(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poissonRatio * a.poissonRatio) / a.youngsModulus +
                (1.0 - b.poissonRatio * b.poissonRatio) / b.youngsModulus);
}

enum class NormalLaw { Hkk, Hertz, Linear };
enum class TangentialLaw { None, Cundall };
// Rolling resistance: against each particle's own spin (EDEM's standard model), or between the two
// bodies with a rolling spring (Ai et al. 2011's elastic–plastic spring–dashpot, LIGGGHTS's epsd).
enum class RollingModel { Spin, Epsd };

struct Contact {
  int materialA = 0, materialB = 0;  // indices into Scene::materials
  NormalLaw normal = NormalLaw::Hkk;
  double normalDamping = 0.0;    // hkk: γn [kg m^-1/2 s^-1]; linear: γn [kg/s]
  double normalStiffness = 0.0;  // linear only [N/m]
  TangentialLaw tangential = TangentialLaw::None;
  double tangentialStiffness = 0.0;  // kt [N/m]
  double tangentialDamping = 0.0;    // γt [kg/s]
  double friction = 0.0;             // Coulomb μ
  double rollingFriction = 0.0;      // μr: rolling resistance torque μr R* Fn (needs cundall)
  RollingModel rollingModel = RollingModel::Spin;
  double rollingDamping = 0.3;       // η_r of the epsd dashpot, a fraction of critical (Ai et al. 2011)
  SourceLocation where;
};

struct Wall {
  std::string name;
  int material = 0;
  std::vector<Vec3> vertices;  // 3 or 4, planar, convex; active side by the right-hand rule
  bool active = true;
  SourceLocation where;
};

// [[sensor]]: a planar polygon counting the particles whose centres cross it, from the side its
// right-hand normal points to (upstream, as a wall's active side) to the other.
struct FlowSensor {
  std::string name;
  std::vector<Vec3> vertices;  // 3 or 4, planar, convex
  int profileBins = 10;        // across the opening, along the first edge
  SourceLocation where;
};

// Walls named together (a generated silo's "bin", an STL mesh): stages and outputs may name the group.
struct WallGroup {
  std::string name;
  std::vector<int> walls;  // indices into Scene::walls
  SourceLocation where;
};

// A wall motion ([[motion]]): walls moved rigidly, by a prescribed translation, oscillation or rotation
// (a pure function of the time since the motion started), or by a servo that tracks a force. Tables
// count time from the motion's start. One wall takes one motion at a time; motions that follow each
// other start from where the last left the wall.
struct WallMotion {
  enum class Kind { Translation, Oscillation, Rotation, Servo };
  std::string name;
  std::vector<int> walls;  // indices into Scene::walls
  Kind kind = Kind::Translation;
  TimeTable<Vec3> velocity;  // Translation: m/s
  // Oscillation: displacement amplitude (sin(2π f τ + phase) − sin(phase)), m, Hz, rad.
  Vec3 amplitude = Vec3::Zero();
  double frequency = 0.0, phase = 0.0;
  // Rotation about the axis (unit) through point, rad/s (right-hand rule about the axis).
  Vec3 axis = Vec3::UnitZ(), point = Vec3::Zero();
  TimeTable<double> angularVelocity;
  // Servo: moves along direction (unit) at gain × (target − load), at most maxSpeed, where load is the
  // force the particles press the walls back with, against direction.
  Vec3 direction = -Vec3::UnitZ();
  TimeTable<double> targetForce;  // N (a pressure was multiplied by the walls' area)
  double gain = 0.0;              // m/s per N
  double maxSpeed = 0.0;          // m/s
  bool startedByStage = false;    // start: the time a [[stage]] move reaches it
  double start = 0.0;             // s
  double duration = 0.0;          // s; infinity: to the end of the run
  double fastestPoint = 0.0;      // m/s, the largest speed any point of its walls reaches
  SourceLocation where;
};
struct ParticleInit {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 angularVelocity = Vec3::Zero();
  double radius = 0.0;
  int material = 0;
  SourceLocation where;  // the particle's table in the scene file
};

// Sites at min + (i + ½) spacing inside the box.
struct LatticeFill {
  Box box;
  double spacing = 0.0;
  double radius = 0.0;
  int material = 0;
  Vec3 velocity = Vec3::Zero();
  double velocitySpread = 0.0;  // m/s, uniform in ±spread per component
  double jitter = 0.0;          // m, uniform offset in ±jitter per component
  SourceLocation where;         // the create table in the scene file
};

// Non-overlapping random positions (centres inside the box), radius uniform in [radiusMin, radiusMax].
struct RandomFill {
  Box box;
  std::int64_t count = 0;
  double radiusMin = 0.0, radiusMax = 0.0;
  int material = 0;
  Vec3 velocity = Vec3::Zero();
  SourceLocation where;  // the create table in the scene file
};

// Radii drawn per particle: fixed, uniform in [min, max], normal (mean, std) clipped to [min, max], or
// a table of sizes with number fractions.
struct RadiusDistribution {
  enum class Kind { Fixed, Uniform, Normal, Table } kind = Kind::Fixed;
  double min = 0.0, max = 0.0;      // m; Fixed: min = max
  double mean = 0.0, stddev = 0.0;  // m, Normal only
  std::vector<double> sizes;        // m, Table only
  std::vector<double> cumulative;   // number fractions summed, last = 1; Table only
};

// Pours particles into a region while later run stages advance time.
struct SourceAction {
  std::string name;
  Box region;         // whole spheres inside it
  double rate = 0.0;  // particles/s, or kg/s when rateIsMass
  bool rateIsMass = false;
  std::int64_t count = 0;  // stop after this many; 0: no count limit
  double mass = 0.0;       // kg, stop after this much; 0: no mass limit
  RadiusDistribution radius;
  int material = 0;
  Vec3 velocity = Vec3::Zero();
  double interval = 0.0;  // s between insertions; 0: the time to fall one largest diameter
  SourceLocation where;
};

struct CreateAction {
  std::variant<std::vector<ParticleInit>, LatticeFill, RandomFill> what;
};
struct RemoveAction {
  Box region;
};
struct SwitchWallsAction {
  std::vector<int> walls;  // indices into Scene::walls
  bool activate = true;
};
// Starts [[motion]]s that wait for a stage (move = ["lower_floor"]).
struct MoveAction {
  std::vector<int> motions;  // indices into Scene::motions
};
struct RunAction {
  double duration = 0.0;       // s; with settledEnergy, the time limit
  double settledEnergy = 0.0;  // J per particle: end early once below it (0: run the full duration)
};

struct RenderAction {
  std::string file;  // the PNG to write
  render::ViewOptions view;
};

struct Stage {
  std::variant<CreateAction, RemoveAction, SwitchWallsAction, RunAction, SourceAction, RenderAction, MoveAction> action;
  SourceLocation where;
};

struct Scene {
  std::string path;
  std::string text;  // the file as parsed (a checkpoint keeps it, to recognise the scene)
  Simulation simulation;
  Output output;
  std::vector<Material> materials;
  std::vector<Contact> contacts;
  std::vector<Wall> walls;
  std::vector<WallGroup> wallGroups;
  std::vector<WallMotion> motions;
  std::vector<FlowSensor> sensors;
  std::vector<Stage> stages;
  std::vector<std::string> warnings;  // "FILE:LINE:COL: warning: ..."; the command line prints them once

  // The contact law for a pair of materials, or nullptr when the scene defines none.
  const Contact* contactBetween(int a, int b) const {
    for (const auto& c : contacts)
      if ((c.materialA == a && c.materialB == b) || (c.materialA == b && c.materialB == a)) return &c;
    return nullptr;
  }
};

}  // namespace silodem::scene
