// [[mesh]]: STL triangles as walls, their active side, scale and translation, and the mesh's wall group.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "scene/scene_test_support.hpp"
#include "silodem/geometry/stl.hpp"
#include "silodem/scene/parse.hpp"
#include "support/stl_files.hpp"

namespace silodem::scene {
namespace {

using silodem::testing::binaryStl;
using silodem::testing::stlDataFile;
using silodem::testing::writeTempFile;

Scene mesh(const std::string& file, const std::string& keys = "") {
  return parseSceneText(
      testing::kHead + "[[mesh]]\nname = \"fan\"\nfile = \"" + file + "\"\nmaterial = \"glass\"\n" + keys,
      "scene.toml");
}

Vec3 rightHandNormal(const Wall& w) {
  return (w.vertices[1] - w.vertices[0]).cross(w.vertices[2] - w.vertices[0]).normalized();
}

std::string facet(const std::string& normal, const std::string& vertices = "") {
  std::string f = silodem::testing::kFacet;
  f.replace(f.find("0 0 1"), 5, normal);
  if (!vertices.empty()) {
    const auto begin = f.find("      vertex"), end = f.find("    endloop");
    f.replace(begin, end - begin, vertices);
  }
  return f;
}

TEST(Mesh, AsciiAndBinaryGiveTheSameWalls) {
  const std::string ascii = stlDataFile("square_fan.stl");
  const std::string binary = writeTempFile("square_fan_binary.stl", binaryStl(geometry::readStl(ascii)));
  const Scene a = mesh(ascii), b = mesh(binary);
  ASSERT_EQ(a.walls.size(), 4u);
  ASSERT_EQ(b.walls.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(a.walls[k].name, "fan_" + std::to_string(k));
    EXPECT_EQ(b.walls[k].name, a.walls[k].name);
    EXPECT_EQ(b.walls[k].vertices, a.walls[k].vertices);
    EXPECT_TRUE(a.walls[k].active);
    EXPECT_EQ(a.walls[k].where.line, 12);
  }
  ASSERT_EQ(a.wallGroups.size(), 1u);
  EXPECT_EQ(a.wallGroups[0].name, "fan");
  EXPECT_EQ(a.wallGroups[0].walls, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(a.warnings.empty());
}

TEST(Mesh, FacetNormalsDecideTheActiveSide) {
  const Scene s = mesh(stlDataFile("square_fan.stl"));
  for (const auto& w : s.walls) EXPECT_EQ(rightHandNormal(w), Vec3(0, 0, 1)) << w.name;
  // Facet 2 lists its vertices clockwise seen from +z, its normal +z: two vertices swap.
  EXPECT_EQ(s.walls[1].vertices, (std::vector<Vec3>{{0, 0, 0}, {0.5, -0.5, 0}, {0.5, 0.5, 0}}));
  // Facet 3 has a zero normal: the vertex order stands.
  EXPECT_EQ(s.walls[2].vertices, (std::vector<Vec3>{{0, 0, 0}, {0.5, 0.5, 0}, {-0.5, 0.5, 0}}));
  // A normal against the vertex order turns the wall over.
  const Scene down = mesh(writeTempFile("down.stl", "solid d\n" + facet("0 0 -0.1") + "endsolid d\n"));
  EXPECT_EQ(rightHandNormal(down.walls[0]), Vec3(0, 0, -1));
  EXPECT_EQ(down.walls[0].vertices, (std::vector<Vec3>{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}}));
}

TEST(Mesh, ScaleThenTranslate) {
  const Scene s = mesh(stlDataFile("square_split.stl"), "scale = 0.001\ntranslate = [1, -2, 0.5]\nactive = false\n");
  ASSERT_EQ(s.walls.size(), 2u);
  EXPECT_NEAR((s.walls[0].vertices[0] - Vec3(0.9995, -2.0005, 0.5)).norm(), 0, 1e-15);
  EXPECT_NEAR((s.walls[1].vertices[1] - Vec3(1.0005, -1.9995, 0.5)).norm(), 0, 1e-15);
  EXPECT_FALSE(s.walls[0].active);
  EXPECT_FALSE(s.walls[1].active);
}

TEST(Mesh, ZeroAreaFacetsAreSkippedWithAWarning) {
  const std::string text =
      "solid z\n" + facet("0 0 1") + facet("0 0 1", "      vertex 0 0 0\n      vertex 1 0 0\n      vertex 1 0 0\n") +
      facet("0 0 0", "      vertex 0 0 0\n      vertex 1 1 0\n      vertex 2 2 0\n") + facet("0 0 1") + "endsolid z\n";
  const std::string path = writeTempFile("zero_area.stl", text);
  const Scene s = mesh(path);
  ASSERT_EQ(s.walls.size(), 2u);
  EXPECT_EQ(s.walls[1].name, "fan_1");  // names stay consecutive
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0], "scene.toml:14:8: warning: " + path +
                               ": skipped 2 zero-area triangles (facet 2 (line 9), facet 3 (line 16))");
}

TEST(Mesh, StagesSwitchAMeshByName) {
  const Scene s = parseSceneText(testing::kHead +
                                     "[[wall]]\nname = \"floor\"\nmaterial = \"glass\"\n"
                                     "vertices = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]\n"
                                     "[[mesh]]\nname = \"a\"\nfile = \"" +
                                     stlDataFile("square_split.stl") +
                                     "\"\nmaterial = \"glass\"\n"
                                     "[[mesh]]\nname = \"b\"\nfile = \"" +
                                     stlDataFile("square_fan.stl") +
                                     "\"\nmaterial = \"glass\"\n[[stage]]\ndeactivate = [\"b\", \"a_1\"]\n",
                                 "scene.toml");
  ASSERT_EQ(s.walls.size(), 7u);
  EXPECT_EQ(s.walls[3].name, "b_0");
  EXPECT_EQ(std::get<SwitchWallsAction>(s.stages[0].action).walls, (std::vector<int>{3, 4, 5, 6, 2}));
}

}  // namespace
}  // namespace silodem::scene
