#pragma once
// Storage for one rank's snapshot rows in io tests: SnapshotRows only points into it.
#include <vector>

#include "silodem/io/output.hpp"

namespace silodem::testing {

struct RowStorage {
  std::vector<ParticleId> id;
  std::vector<Vec3> position, velocity, angularVelocity;
  std::vector<double> radius;
  std::vector<std::int32_t> material;

  io::SnapshotRows at(double time, std::int64_t step) const {
    io::SnapshotRows rows;
    rows.time = time;
    rows.step = step;
    rows.id = id;
    rows.position = position;
    rows.velocity = velocity;
    rows.angularVelocity = angularVelocity;
    rows.radius = radius;
    rows.material = material;
    return rows;
  }
};

}  // namespace silodem::testing
