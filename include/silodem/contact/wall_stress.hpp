#pragma once
// Per wall and height bin, the force particles exert on the wall summed over contacts and steps: its
// normal part and its in-plane (friction) part. Exact sums, so the totals do not depend on the rank
// count or the order of the contacts.
#include <cstdint>
#include <vector>

#include "silodem/core/exact_sum.hpp"
#include "silodem/core/vec3.hpp"

namespace silodem::contact {

struct WallStressSums {
  static constexpr int components = 4;  // normal, in-plane x, y, z
  int bins = 0;
  double zMin = 0.0, binsPerMetre = 0.0;
  std::vector<Vec3> normals;   // per wall, unit, towards the active side
  std::vector<ForceSum> sums;  // (wall, bin, component)
  std::int64_t steps = 0;      // steps summed

  void setUp(int binCount, double low, double high, std::vector<Vec3> wallNormals) {
    bins = binCount;
    zMin = low;
    binsPerMetre = binCount / (high - low);
    normals = std::move(wallNormals);
    sums.assign(normals.size() * static_cast<std::size_t>(bins) * components, ForceSum{});
    steps = 0;
  }
  void clear() {
    for (auto& s : sums) s = ForceSum{};
    steps = 0;
  }
  ForceSum* of(std::size_t wall, int bin) { return &sums[(wall * bins + bin) * components]; }

  // One contact's force on the wall, at height z.
  void add(std::uint32_t wall, double z, const Vec3& onWall) {
    const double u = (z - zMin) * binsPerMetre;
    if (!(u >= 0.0 && u < bins)) return;
    ForceSum* s = of(wall, static_cast<int>(u));
    const Vec3& n = normals[wall];
    const double pressing = -onWall.dot(n);  // > 0 when the particle pushes into the wall
    const Vec3 inPlane = onWall + pressing * n;
    s[0].add(pressing);
    s[1].add(inPlane.x());
    s[2].add(inPlane.y());
    s[3].add(inPlane.z());
  }
};

}  // namespace silodem::contact
