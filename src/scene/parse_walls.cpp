// [[wall]], and the walls of [silo] (silo.cpp) and [[mesh]] (mesh.cpp).
#include <string>
#include <string_view>
#include <vector>

#include "generated_walls.hpp"
#include "scene_parser.hpp"

namespace silodem::scene::detail {

void SceneParser::parseWall(const TableReader& t) {
  t.allowOnly({"name", "material", "vertices", "active"});
  Wall w;
  w.where = t.where();
  w.name = t.string("name");
  if (w.name.empty()) t.fail("name", "wall name must not be empty");
  for (const auto& other : scene_.walls)
    if (other.name == w.name)
      t.fail("name", "duplicate wall name \"" + w.name + "\" (first defined at " + lineOf(other.where) + ")");
  w.material = materialOf(t, "material");
  const toml::array& vertices = t.array("vertices", "an array of 3 or 4 vertices [[x, y, z], ...]");
  if (vertices.size() != 3 && vertices.size() != 4)
    t.fail("vertices", "a wall needs 3 or 4 vertices (a triangle or a convex quadrilateral), got " +
                           std::to_string(vertices.size()));
  for (std::size_t i = 0; i < vertices.size(); ++i)
    w.vertices.push_back(detail::vec3Of(src_, vertices[i], "vertices[" + std::to_string(i) + "]", "m"));
  checkWallGeometry(w.vertices, t.whereValue("vertices"));
  w.active = t.boolean("active", true);
  scene_.walls.push_back(std::move(w));
}

void SceneParser::checkWallGeometry(const std::vector<Vec3>& v, const SourceLocation& where) const {
  const std::string problem = detail::wallGeometryProblem(v);
  if (!problem.empty()) src_.fail(where, problem);
}

// After the [[wall]]s: [silo] and the [[mesh]]es append theirs.
void SceneParser::parseGeneratedWalls() {
  const detail::MaterialLookup lookup = [this](const TableReader& t, std::string_view key) {
    return materialOf(t, key);
  };
  if (root_.has("silo")) detail::addSilo(root_.subTable("silo", "[silo]", ""), lookup, scene_);
  for (const auto* t : tableArray("mesh")) detail::addMesh(TableReader(src_, *t, "[[mesh]]"), lookup, scene_);
}

}  // namespace silodem::scene::detail
