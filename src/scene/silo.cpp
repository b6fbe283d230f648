// [silo]: a rectangular bin over a hopper (or a flat floor) around a rectangular outlet, from a few
// numbers.
#include <cmath>
#include <numbers>
#include <utility>

#include "generated_walls.hpp"

namespace silodem::scene::detail {
namespace {

// Fails at the [silo] table when a name it would give is taken.
void requireFreeName(const TableReader& t, const Scene& scene, const std::string& name, const std::string& what) {
  for (const auto& w : scene.walls)
    if (w.name == name)
      t.source().fail(t.where(), "[silo] generates " + what + " named \"" + name + "\", but the [[wall]] at " +
                                     lineOf(w.where) + " has that name; rename that wall");
  for (const auto& g : scene.wallGroups)
    if (g.name == name)
      t.source().fail(t.where(), "[silo] generates " + what + " named \"" + name + "\", but the wall group at " +
                                     lineOf(g.where) + " has that name");
}

}  // namespace

void addSilo(const TableReader& t, const MaterialLookup& materialOf, Scene& scene) {
  t.allowOnly({"material", "width", "depth", "bin_height", "outlet_width", "outlet_depth", "hopper_half_angle",
               "hopper_height", "origin", "outlet_active"});
  const int material = materialOf(t, "material");
  const double width = t.positive("width", "m");
  const double depth = t.positive("depth", "m");
  const double binHeight = t.number("bin_height", "m");
  if (!(binHeight >= 0))
    t.fail("bin_height",
           "bin_height must be >= 0 m (0: a pure hopper, no vertical walls), got " + formatNumber(binHeight, 6));
  const double outletWidth = t.positive("outlet_width", "m");
  if (!(outletWidth < width))
    t.fail("outlet_width", "outlet_width = " + formatNumber(outletWidth, 6) + " m must be smaller than width = " +
                               formatNumber(width, 6) + " m (the outlet opens in the silo's bottom)");
  double outletDepth = outletWidth;
  if (t.has("outlet_depth")) {
    outletDepth = t.positive("outlet_depth", "m");
    if (!(outletDepth <= depth))
      t.fail("outlet_depth", "outlet_depth = " + formatNumber(outletDepth, 6) + " m must be at most depth = " +
                                 formatNumber(depth, 6) + " m (equal to depth: a wedge hopper, plane flow)");
  } else if (!(outletDepth <= depth)) {
    t.fail("outlet_width", "outlet_depth defaults to outlet_width = " + formatNumber(outletWidth, 6) +
                               " m, which is more than depth = " + formatNumber(depth, 6) +
                               " m; give outlet_depth (at most depth)");
  }

  // The hopper: its height from the x faces' half angle, or given; none (a flat floor) at 90°.
  if (t.has("hopper_half_angle") && t.has("hopper_height")) {
    const bool angleFirst = t.whereKey("hopper_half_angle").line < t.whereKey("hopper_height").line ||
                            (t.whereKey("hopper_half_angle").line == t.whereKey("hopper_height").line &&
                             t.whereKey("hopper_half_angle").column < t.whereKey("hopper_height").column);
    t.source().fail(t.whereKey(angleFirst ? "hopper_height" : "hopper_half_angle"),
                    "give either hopper_half_angle or hopper_height, not both (each fixes the other)");
  }
  double hopperHeight = 0.0;
  if (t.has("hopper_half_angle")) {
    const double angle = t.number("hopper_half_angle", "degrees");
    if (!(angle > 0 && angle <= 90))
      t.fail("hopper_half_angle",
             "hopper_half_angle must be in (0, 90] degrees from vertical (90: a flat bottom), "
             "got " +
                 formatNumber(angle, 6));
    if (angle < 90) hopperHeight = 0.5 * (width - outletWidth) / std::tan(angle * std::numbers::pi / 180.0);
  } else if (t.has("hopper_height")) {
    hopperHeight = t.positive("hopper_height", "m");
  }
  const bool flat = hopperHeight == 0.0;
  if (flat && binHeight == 0.0)
    t.fail("bin_height",
           "bin_height = 0 with a flat bottom leaves no silo walls; give bin_height > 0, or a hopper "
           "(hopper_half_angle < 90 or hopper_height)");
  const Vec3 origin = t.vec3("origin", "m", Vec3::Zero());
  const bool outletActive = t.boolean("outlet_active", true);

  const double ox = origin.x(), oy = origin.y();
  const double X0 = ox - 0.5 * width, X1 = ox + 0.5 * width, Y0 = oy - 0.5 * depth, Y1 = oy + 0.5 * depth;
  const double x0 = ox - 0.5 * outletWidth, x1 = ox + 0.5 * outletWidth;
  const double y0 = oy - 0.5 * outletDepth, y1 = oy + 0.5 * outletDepth;
  const double zo = origin.z(), zh = zo + hopperHeight, zt = zh + binHeight;

  std::vector<Wall> walls;
  auto wall = [&](std::string name, std::vector<Vec3> vertices, bool active = true) {
    walls.push_back(Wall{.name = std::move(name),
                         .material = material,
                         .vertices = std::move(vertices),
                         .active = active,
                         .where = t.where()});
  };
  // Vertex orders put each right-hand-rule normal inside the silo.
  if (binHeight > 0) {
    wall("bin_x0", {{X0, Y0, zh}, {X0, Y1, zh}, {X0, Y1, zt}, {X0, Y0, zt}});
    wall("bin_x1", {{X1, Y0, zh}, {X1, Y0, zt}, {X1, Y1, zt}, {X1, Y1, zh}});
    wall("bin_y0", {{X0, Y0, zh}, {X0, Y0, zt}, {X1, Y0, zt}, {X1, Y0, zh}});
    wall("bin_y1", {{X0, Y1, zh}, {X1, Y1, zh}, {X1, Y1, zt}, {X0, Y1, zt}});
  }
  const std::size_t binWalls = walls.size();
  // The hopper's faces run from the bin's bottom edges down to the outlet's; at zero height they tile
  // the floor ring as a picture frame, sharing whole edges (a wedge outlet leaves no y pieces).
  const std::string kind = flat ? "floor_" : "hopper_";
  wall(kind + "x0", {{X0, Y1, zh}, {X0, Y0, zh}, {x0, y0, zo}, {x0, y1, zo}});
  wall(kind + "x1", {{X1, Y0, zh}, {X1, Y1, zh}, {x1, y1, zo}, {x1, y0, zo}});
  if (!(flat && outletDepth == depth)) {
    wall(kind + "y0", {{X0, Y0, zh}, {X1, Y0, zh}, {x1, y0, zo}, {x0, y0, zo}});
    wall(kind + "y1", {{X1, Y1, zh}, {X0, Y1, zh}, {x0, y1, zo}, {x1, y1, zo}});
  }
  const std::size_t siloWalls = walls.size();
  wall("outlet", {{x0, y0, zo}, {x1, y0, zo}, {x1, y1, zo}, {x0, y1, zo}}, outletActive);

  for (const auto& w : walls) {
    requireFreeName(t, scene, w.name, "a wall");
    // Only extreme proportions (an outlet a hair narrower than the bin) can make a piece invalid.
    const std::string problem = wallGeometryProblem(w.vertices);
    if (!problem.empty())
      t.source().fail(t.where(), "[silo] wall \"" + w.name + "\" would not be a valid wall: " + problem +
                                     " (check the silo's proportions)");
  }
  const std::vector<std::pair<std::string, std::pair<std::size_t, std::size_t>>> groups = {
      {"bin", {0, binWalls}}, {"hopper", {binWalls, siloWalls}}, {"silo", {0, siloWalls}}};
  const int first = static_cast<int>(scene.walls.size());
  for (const auto& [name, range] : groups) {
    if (range.first == range.second) continue;
    requireFreeName(t, scene, name, "a wall group");
    WallGroup g{.name = name, .walls = {}, .where = t.where()};
    for (std::size_t k = range.first; k < range.second; ++k) g.walls.push_back(first + static_cast<int>(k));
    scene.wallGroups.push_back(std::move(g));
  }
  for (auto& w : walls) scene.walls.push_back(std::move(w));
}

}  // namespace silodem::scene::detail
