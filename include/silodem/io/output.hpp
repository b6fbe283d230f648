#pragma once
// The run's HDF5 file (layout in INTERFACES.md and the README), written collectively by all ranks.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "silodem/core/vec3.hpp"

namespace silodem::io {

// This rank's owned particles at one instant; every rank passes its own rows.
struct SnapshotRows {
  double time = 0.0;
  std::int64_t step = 0;
  std::span<const ParticleId> id;
  std::span<const Vec3> position;
  std::span<const Vec3> velocity;
  std::span<const Vec3> angularVelocity;  // empty: written as zeros (frictionless scenes do not rotate)
  std::span<const double> radius;
  std::span<const std::int32_t> material;
};

// One row of the series; values are global (already summed over ranks), identical on every rank.
struct SeriesRow {
  double time = 0.0;
  std::int64_t step = 0;
  std::int64_t particleCount = 0;
  std::int64_t contactCount = 0;
  double kineticEnergy = 0.0;
  std::vector<Vec3> wallForce;            // one per wall, N
  std::int64_t removedCount = 0;
};

struct FileHeader {
  std::vector<std::string> materialNames;
  std::vector<std::string> wallNames;
  std::vector<std::vector<Vec3>> wallVertices;  // 3 or 4 each
};

class OutputFile {
 public:
  // appendSeries writes the buffered rows itself once this many are pending.
  static constexpr std::size_t seriesBufferRows = 1024;

  // Collective. Creates (or truncates) the file and its parent folders; throws std::runtime_error naming
  // the path when it cannot.
  OutputFile(const std::string& path, const FileHeader& header);
  ~OutputFile();  // collective: closes the file
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void writeSnapshot(const SnapshotRows& rows);  // collective; flushed, so a later crash keeps it readable
  void appendSeries(const SeriesRow& row);       // collective; buffered, flushed by flush() and on close
  void flush();                                  // collective
  const std::string& path() const;
  int snapshotCount() const;                     // snapshots written so far; the next is /snapshots/NNNNNN

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace silodem::io
