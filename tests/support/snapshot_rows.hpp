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
    using io::ParticleColumn;
    rows.columns = {ParticleColumn::of("id", std::span<const ParticleId>(id)),
                    ParticleColumn::of("position", std::span<const Vec3>(position)),
                    ParticleColumn::of("velocity", std::span<const Vec3>(velocity)),
                    ParticleColumn::of("radius", std::span<const double>(radius)),
                    ParticleColumn::of("material", std::span<const std::int32_t>(material))};
    // Empty: the store does not rotate, the dataset holds zeros.
    ParticleColumn spin = ParticleColumn::of("angular_velocity", std::span<const Vec3>(angularVelocity));
    if (angularVelocity.empty()) spin.rows = id.size();
    rows.columns.push_back(spin);
    return rows;
  }
};

}  // namespace silodem::testing
