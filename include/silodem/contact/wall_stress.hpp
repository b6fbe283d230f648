#pragma once
// Per wall, the force particles exert on the wall summed over contacts and steps: by height bin (its
// normal part and its in-plane, friction, part) and, with a load map, by cell of a grid over the wall's
// own plane (rows up its slope, columns along it). Exact sums, so the totals do not depend on the rank
// count or the order of the contacts.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "silodem/core/exact_sum.hpp"
#include "silodem/core/vec3.hpp"
#include "silodem/geometry/wall.hpp"

namespace silodem::contact {

// A wall's map axes, fixed to the wall as it moves: `across` horizontal along the wall (x for a
// horizontal wall), `up` in the plane, perpendicular to it, rising (y for a horizontal wall). Each is
// kept as its coefficients in the wall's edges e1 = v1 - v0 and e2 = v_last - v0, so the axes and the
// map coordinates of a point follow the current vertices without any state.
struct MapFrame {
  std::array<double, 2> across{}, up{};  // axis = c[0] e1 + c[1] e2
  double acrossMin = 0, acrossPerCell = 0, upMin = 0, upPerCell = 0;  // coordinates from v0, cells per metre

  static MapFrame of(const geometry::Wall& wall, int rows, int columns);
  // m², per (row, column): the part of the polygon in each cell.
  std::vector<double> cellAreas(const geometry::Wall& wall, int rows, int columns) const;
  // The part of the wall (as it is now) in cell (row, column): a convex polygon, empty when none.
  std::vector<Vec3> cellPolygon(const geometry::Wall& wall, int row, int column) const;
  // The axes of the wall as it is now.
  void axes(const geometry::Wall& wall, Vec3& acrossAxis, Vec3& upAxis) const {
    const auto& v = wall.vertices();
    const Vec3 e1 = v[1] - v[0], e2 = v.back() - v[0];
    acrossAxis = across[0] * e1 + across[1] * e2;
    upAxis = up[0] * e1 + up[1] * e2;
  }
};

struct WallStressSums {
  static constexpr int components = 4;     // by height: normal, in-plane x, y, z
  static constexpr int mapComponents = 5;  // by map cell: normal, shear across, shear up, |friction|, mu normal
  int bins = 0;
  double zMin = 0.0, binsPerMetre = 0.0;
  int rows = 0, columns = 0;    // the map's cells per wall; 0: no map
  std::vector<MapFrame> frames; // per wall, with a map
  std::vector<ForceSum> sums;   // (wall, bin, component), then (wall, row, column, map component)
  std::int64_t steps = 0;       // steps summed

  void setUp(int binCount, double low, double high, const std::vector<geometry::Wall>& walls, int mapRows = 0,
             int mapColumns = 0) {
    bins = binCount;
    zMin = low;
    binsPerMetre = binCount / (high - low);
    rows = mapRows;
    columns = mapColumns;
    frames.clear();
    if (rows > 0)
      for (const auto& wall : walls) frames.push_back(MapFrame::of(wall, rows, columns));
    sums.assign(walls.size() * (static_cast<std::size_t>(bins) * components +
                                static_cast<std::size_t>(rows) * columns * mapComponents),
                ForceSum{});
    steps = 0;
  }
  void clear() {
    for (auto& s : sums) s = ForceSum{};
    steps = 0;
  }
  std::size_t heightSums() const { return frames.empty() ? sums.size() : frames.size() * bins * components; }
  ForceSum* of(std::size_t wall, int bin) { return &sums[(wall * bins + bin) * components]; }
  ForceSum* cell(std::size_t wall, int row, int column) {
    return &sums[heightSums() + ((wall * rows + row) * columns + column) * mapComponents];
  }

  // One contact's force on the wall, at `point` on it; `friction` is the contact's mu.
  void add(std::uint32_t wall, const geometry::Wall& geometry, const Vec3& point, const Vec3& onWall,
           double friction) {
    const Vec3& n = geometry.normal();
    const double pressing = -onWall.dot(n);  // > 0 when the particle pushes into the wall
    const Vec3 inPlane = onWall + pressing * n;
    const double u = (point.z() - zMin) * binsPerMetre;
    if (u >= 0.0 && u < bins) {
      ForceSum* s = of(wall, static_cast<int>(u));
      s[0].add(pressing);
      s[1].add(inPlane.x());
      s[2].add(inPlane.y());
      s[3].add(inPlane.z());
    }
    if (rows == 0) return;
    const MapFrame& frame = frames[wall];
    Vec3 across, up;
    frame.axes(geometry, across, up);
    const Vec3 d = point - geometry.vertices()[0];
    // The closest point lies on the polygon, so in the map's range but for round-off: clamp.
    const int column = std::clamp(static_cast<int>((d.dot(across) - frame.acrossMin) * frame.acrossPerCell), 0,
                                  columns - 1);
    const int row = std::clamp(static_cast<int>((d.dot(up) - frame.upMin) * frame.upPerCell), 0, rows - 1);
    ForceSum* s = cell(wall, row, column);
    s[0].add(pressing);
    s[1].add(inPlane.dot(across));
    s[2].add(inPlane.dot(up));
    s[3].add(inPlane.norm());
    s[4].add(friction * pressing);
  }
};

}  // namespace silodem::contact
