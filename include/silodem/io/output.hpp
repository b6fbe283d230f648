#pragma once
// The run's HDF5 file (layout in docs/output-format.md), written collectively by all ranks.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <span>
#include <string>
#include <vector>

#include "silodem/core/vec3.hpp"
#include "silodem/parallel/context.hpp"

namespace silodem::io {

// This rank's share of a snapshot's contacts (each contact once over all ranks).
struct SnapshotContacts {
  std::vector<std::array<ParticleId, 2>> pairId;  // lower id first
  std::vector<std::array<Vec3, 2>> pairPosition;  // the two centres, m
  std::vector<std::array<double, 2>> pairRadius;  // m
  std::vector<double> pairNormalForce;            // N
  std::vector<ParticleId> wallParticleId;
  std::vector<std::int32_t> wall;                   // index into /walls
  std::vector<Vec3> wallCentre, wallPoint;          // the particle's centre, the contact point, m
  std::vector<double> wallRadius, wallNormalForce;  // m, N
};

// The link cells and the blocks of them each rank owns (root passes the blocks, the others none).
struct SnapshotDomains {
  Vec3 cellOrigin = Vec3::Zero(), cellEdge = Vec3::Zero();
  std::array<std::int32_t, 3> cellDims{};
  std::vector<Vec3> min, max;
  std::vector<std::int32_t> rank;
};

// One per-particle dataset of a snapshot: this rank's rows of it.
struct ParticleColumn {
  enum class Type { UInt64, Float64, Int32 };
  std::string name;
  Type type = Type::Float64;
  int components = 1;  // 1, or 3 for a vector
  std::size_t rows = 0;
  const void* data = nullptr;  // nullptr: written as zeros (a field the scene's law does not have)

  static ParticleColumn of(std::string name, std::span<const ParticleId> values) {
    return {std::move(name), Type::UInt64, 1, values.size(), values.data()};
  }
  static ParticleColumn of(std::string name, std::span<const double> values) {
    return {std::move(name), Type::Float64, 1, values.size(), values.data()};
  }
  static ParticleColumn of(std::string name, std::span<const std::int32_t> values) {
    return {std::move(name), Type::Int32, 1, values.size(), values.data()};
  }
  static ParticleColumn of(std::string name, std::span<const Vec3> values) {
    return {std::move(name), Type::Float64, 3, values.size(), values.empty() ? nullptr : values.data()->data()};
  }
};

// This rank's owned particles at one instant; every rank passes its own rows, the same columns in the
// same order (id and position among them).
struct SnapshotRows {
  double time = 0.0;
  std::int64_t step = 0;
  std::vector<ParticleColumn> columns;         // each with the same number of rows
  std::int32_t rank = 0;                       // the owner of these rows, written per particle
  std::span<const std::int32_t> contactCount;  // with contacts
  const SnapshotContacts* contacts = nullptr;  // nullptr: no contacts in this snapshot
  const SnapshotDomains* domains = nullptr;    // nullptr: none
  std::span<const std::int32_t> wallActive;    // per wall, 1 on, 0 off (the same on every rank)
  std::span<const double> wallVertices;        // moving walls: (W, 4, 3) where they are now; empty: none
  // With wall stress, per wall: the mean pressure and shear of the latest series row (Pa); empty: none.
  std::span<const double> wallMeanPressure, wallMeanShear;
};

// One row of the series; values are global (already summed over ranks), identical on every rank.
struct SeriesRow {
  double time = 0.0;
  std::int64_t step = 0;
  std::int64_t particleCount = 0;
  std::int64_t contactCount = 0;
  double kineticEnergy = 0.0;
  std::vector<Vec3> wallForce;  // one per wall, N
  std::int64_t removedCount = 0;
  double removedMass = 0.0;             // kg
  std::vector<double> wallNormalForce;  // one per wall, N, pressing into it
  std::vector<Vec3> wallFrictionForce;  // one per wall, N, in its plane
  // With wall stress: (wall, bin) and (bin), Pa, means over the window ending at this row.
  std::vector<double> wallPressure, wallShear, siloPressure, siloShear;
  // With wall stress, per wall: the same over the wall's part within the bins, Pa.
  std::vector<double> wallMeanPressure, wallMeanShear;
  // With a load map, per (wall, row, column), over the window: mean pressure (Pa), its largest and its
  // standard deviation over the window's rows; the mean shear along the map's axes (across, up; Pa);
  // the mobilised friction sum |f_t| / sum mu f_n.
  std::vector<double> mapPressure, mapPressureMax, mapPressureStd, mapShear, mapFrictionRatio;
  // With [[sensor]]s, per sensor: the net mass crossed in the row's interval and since the start (kg),
  // the crossings forward and back, the mean velocity of the forward ones (m/s), and per profile bin
  // the mass crossing forward and its mean speed along the flow.
  std::vector<double> sensorMass, sensorTotalMass, sensorVelocity, sensorProfileMass, sensorProfileSpeed;
  std::vector<std::int64_t> sensorCrossings;
  // With moving walls: each wall's centroid from where it started (m); each servo's target and the force
  // the particles press it back with (N).
  std::vector<Vec3> wallDisplacement;
  std::vector<double> servoTarget, servoForce;
};

struct FileHeader {
  std::vector<std::string> materialNames;
  std::vector<double> materialDensity;  // kg/m³
  std::vector<std::string> wallNames;
  std::vector<std::vector<Vec3>> wallVertices;  // 3 or 4 each
  std::vector<std::int32_t> wallMaterial;
  std::vector<std::array<std::int32_t, 2>> contactBetween;  // material pairs with a contact law
  std::vector<double> contactFriction;                      // Coulomb μ of each
  // Wall stress (empty edges: none): bin edges in z (m), (wall, bin) areas (m²), the profile's walls.
  std::vector<double> stressBinEdges;
  std::vector<double> stressWallArea;
  std::vector<std::int32_t> stressProfileWalls;
  double stressWindow = 0.0;  // s
  // Load map (0 rows: none): cells per wall, (wall, row, column) areas (m²), per wall the axes (unit,
  // at the start), the origin (vertex 0) and the ranges of the coordinates along them (m).
  int mapRows = 0, mapColumns = 0;
  std::vector<double> mapArea;
  std::vector<Vec3> mapOrigin, mapAcross, mapUp;
  std::vector<double> mapAcrossRange, mapUpRange;  // (wall, 2)
  bool movingWalls = false;             // the series has wall_displacement, the snapshots wall_vertices
  // Flow sensors: names, (sensor, 4) vertices (a triangle's fourth NaN), the profile axis, its bins'
  // edges along it from vertex 0, (sensor, bins + 1) (NaN past a sensor's own bins).
  std::vector<std::string> sensorNames;
  std::vector<Vec3> sensorVertices, sensorAcross;
  int sensorProfileBins = 0;
  std::vector<double> sensorProfileEdges;
  std::vector<std::string> servoNames;  // the series has servo_target and servo_force, one column each
};

class OutputFile {
 public:
  // appendSeries writes the buffered rows itself once this many are pending.
  static constexpr std::size_t seriesBufferRows = 1024;

  // Collective. Creates (or truncates) the file and its parent folders; throws std::runtime_error naming
  // the path when it cannot.
  OutputFile(const parallel::Context& context, const std::string& path, const FileHeader& header);
  // Collective. Reopens the file of a run to continue it after a restart: the series is cut back to
  // `seriesRows` rows and snapshots from `snapshotCount` on are deleted, as they were at the checkpoint.
  struct Resume {
    std::uint64_t seriesRows = 0;
    int snapshotCount = 0;
  };
  OutputFile(const parallel::Context& context, const std::string& path, const FileHeader& header, Resume resume);
  ~OutputFile();  // collective: closes the file
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void writeSnapshot(const SnapshotRows& rows);  // collective; flushed, so a later crash keeps it readable
  void appendSeries(const SeriesRow& row);       // collective; buffered, flushed by flush() and on close
  void flush();                                  // collective
  const std::string& path() const;
  int snapshotCount() const;            // snapshots written so far; the next is /snapshots/NNNNNN
  std::uint64_t seriesRows() const;     // rows appended so far (written or buffered)
  const std::string& xdmfPath() const;  // the ParaView description beside the file

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace silodem::io
