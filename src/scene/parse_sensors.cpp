// [[sensor]]: flow sensors, a wall's polygon or one of their own, that count the particles crossing them.
#include <string>

#include "scene_parser.hpp"

namespace silodem::scene::detail {

void SceneParser::parseSensor(const TableReader& t) {
  t.allowOnly({"name", "wall", "vertices", "profile_bins"});
  FlowSensor sensor;
  sensor.where = t.where();
  sensor.name = t.string("name");
  if (sensor.name.empty()) t.fail("name", "sensor name must not be empty");
  for (const auto& other : scene_.sensors)
    if (other.name == sensor.name)
      t.fail("name", "duplicate sensor name \"" + sensor.name + "\" (first defined at " + lineOf(other.where) + ")");
  if (t.has("wall") == t.has("vertices"))
    t.fail(t.has("wall") ? "vertices" : "name",
           "a sensor needs one of wall (a wall whose polygon it takes, e.g. the outlet) or vertices (3 or 4, "
           "their right-hand normal pointing upstream), got " + std::string(t.has("wall") ? "both" : "neither"));
  if (t.has("wall")) {
    const std::vector<int> walls = wallsNamed(t, "wall");
    if (walls.size() != 1)
      t.fail("wall", "sensor.wall must name one wall, got a group of " + std::to_string(walls.size()) +
                         "; give one sensor per wall");
    sensor.vertices = scene_.walls[static_cast<std::size_t>(walls[0])].vertices;
  } else {
    const toml::array& vertices = t.array("vertices", "an array of 3 or 4 vertices [[x, y, z], ...]");
    if (vertices.size() != 3 && vertices.size() != 4)
      t.fail("vertices", "a sensor needs 3 or 4 vertices (a triangle or a convex quadrilateral), got " +
                             std::to_string(vertices.size()));
    for (std::size_t i = 0; i < vertices.size(); ++i)
      sensor.vertices.push_back(detail::vec3Of(src_, vertices[i], "vertices[" + std::to_string(i) + "]", "m"));
    checkWallGeometry(sensor.vertices, t.whereValue("vertices"));
  }
  const std::int64_t bins = t.integer("profile_bins", 10);
  if (bins < 1 || bins > 10000)
    t.fail("profile_bins", "sensor.profile_bins must be in 1..10000, got " + std::to_string(bins));
  sensor.profileBins = static_cast<int>(bins);
  scene_.sensors.push_back(std::move(sensor));
}

}  // namespace silodem::scene::detail
