#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <cstdint>

namespace silodem {

using Vec3 = Eigen::Vector3d;
using ParticleId = std::uint64_t;

}  // namespace silodem
