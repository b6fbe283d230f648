#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <cstdint>

namespace silodem {

using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;  // where single precision is enough (12 B, not 24)
using ParticleId = std::uint64_t;

}  // namespace silodem
