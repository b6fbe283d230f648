// [[mesh]]: the triangles of an STL file as walls.
#include <Eigen/Geometry>  // cross()
#include <unordered_map>
#include <utility>

#include "generated_walls.hpp"
#include "silodem/geometry/stl.hpp"

namespace silodem::scene::detail {

void addMesh(const TableReader& t, const MaterialLookup& materialOf, Scene& scene) {
  t.allowOnly({"name", "file", "material", "scale", "translate", "active"});
  const std::string name = t.string("name");
  if (name.empty()) t.fail("name", "mesh name must not be empty");
  // Every name a stage could switch: walls and groups share one namespace.
  std::unordered_map<std::string, SourceLocation> taken;
  for (const auto& w : scene.walls) taken.emplace(w.name, w.where);
  for (const auto& g : scene.wallGroups) taken.emplace(g.name, g.where);
  if (const auto it = taken.find(name); it != taken.end())
    t.fail("name", "mesh name \"" + name + "\" is already the name of a wall or wall group (" + lineOf(it->second) +
                       "); stages switch walls and groups by name, so it must be unique");
  const std::string file = t.string("file");
  if (file.empty()) t.fail("file", "file must name an STL file (relative to the current directory)");
  const int material = materialOf(t, "material");
  const double scale = t.number("scale", "", 1.0);
  if (!(scale > 0))
    t.fail("scale",
           "scale must be > 0 (it multiplies the STL coordinates; 0.001 for mm), got " + formatNumber(scale, 6));
  const Vec3 translate = t.vec3("translate", "m", Vec3::Zero());
  const bool active = t.boolean("active", true);

  std::vector<geometry::StlTriangle> triangles;
  try {
    triangles = geometry::readStl(file);
  } catch (const geometry::StlError& e) {
    t.fail("file", e.what());
  }

  WallGroup group{.name = name, .walls = {}, .where = t.where()};
  std::vector<std::size_t> skipped;  // facet indices
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const auto& tri = triangles[i];
    Vec3 a = tri.vertices[0], b = tri.vertices[1], c = tri.vertices[2];
    const Vec3 rightHand = (b - a).cross(c - a);
    // Exporters leave exactly degenerate facets (repeated vertices) behind; they carry no surface.
    if (rightHand == Vec3::Zero()) {
      skipped.push_back(i);
      continue;
    }
    // The file's normal picks the active side; a zero one leaves it to the vertex order.
    if (tri.normal.dot(rightHand) < 0) std::swap(b, c);
    std::vector<Vec3> vertices = {scale * a + translate, scale * b + translate, scale * c + translate};
    const std::string problem = wallGeometryProblem(vertices);
    if (!problem.empty())
      t.fail("file", file + ": " + geometry::stlFacetLabel(i, tri) + " is not a valid wall: " + problem);
    Wall w{.name = name + "_" + std::to_string(group.walls.size()),
           .material = material,
           .vertices = std::move(vertices),
           .active = active,
           .where = t.where()};
    if (const auto it = taken.find(w.name); it != taken.end())
      t.fail("name", "mesh \"" + name + "\" names its triangles " + name + "_0, " + name + "_1, ..., but \"" + w.name +
                         "\" is already the name of a wall or wall group (" + lineOf(it->second) + ")");
    group.walls.push_back(static_cast<int>(scene.walls.size()));
    scene.walls.push_back(std::move(w));
  }
  if (group.walls.empty())
    t.fail("file", file + " has no triangles" +
                       (skipped.empty()
                            ? std::string()
                            : " of non-zero area (" + std::to_string(skipped.size()) + " zero-area facets skipped)"));
  if (!skipped.empty()) {
    const SourceLocation w = t.whereValue("file");
    std::string message = w.file + ":" + std::to_string(w.line) + ":" + std::to_string(w.column) +
                          ": warning: " + file + ": skipped " + std::to_string(skipped.size()) + " zero-area triangle" +
                          (skipped.size() == 1 ? "" : "s") + " (";
    for (std::size_t k = 0; k < std::min<std::size_t>(skipped.size(), 5); ++k)
      message += (k ? ", " : "") + geometry::stlFacetLabel(skipped[k], triangles[skipped[k]]);
    message += skipped.size() > 5 ? ", ...)" : ")";
    scene.warnings.push_back(std::move(message));
  }
  scene.wallGroups.push_back(std::move(group));
}

}  // namespace silodem::scene::detail
