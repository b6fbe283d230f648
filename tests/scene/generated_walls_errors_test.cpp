// Input errors of [silo] and [[mesh]]: each checks FILE:LINE:COL and a key part of the message. kHead
// (lines 1-11) is a valid head; the [silo] or [[mesh]] table starts at line 12.
#include <gtest/gtest.h>

#include <string>

#include "scene/scene_test_support.hpp"
#include "silodem/geometry/stl.hpp"
#include "support/stl_files.hpp"

namespace silodem::scene {
namespace {

using silodem::testing::kFacet;

using testing::failsAt;
using testing::kHead;

using testing::replaced;

// Lines 12-18.
const std::string kSilo = R"([silo]
material = "glass"
width = 0.2
depth = 0.1
bin_height = 0.3
outlet_width = 0.05
hopper_half_angle = 30
)";

std::string silo(const std::string& from, const std::string& to) { return kHead + replaced(kSilo, from, to); }

TEST(SiloErrors, SizesMustBePositive) {
  EXPECT_TRUE(failsAt(silo("width = 0.2", "width = -0.2"), 14, 9, "width must be > 0 m, got -0.2"));
  EXPECT_TRUE(failsAt(silo("depth = 0.1", "depth = 0"), 15, 9, "depth must be > 0 m, got 0"));
  EXPECT_TRUE(failsAt(silo("bin_height = 0.3", "bin_height = -1"), 16, 14, "bin_height must be >= 0 m"));
  EXPECT_TRUE(failsAt(silo("width = 0.2\n", ""), 12, 1, "[silo] is missing required key 'width'"));
  EXPECT_TRUE(failsAt(silo("hopper_half_angle = 30", "hopper_height = -0.1"), 18, 17, "hopper_height must be > 0 m"));
  EXPECT_TRUE(failsAt(silo("outlet_width = 0.05", "outlet_width = \"wide\""), 17, 16,
                      "outlet_width must be a number (m), got a string"));
}

TEST(SiloErrors, OutletMustFitInTheBin) {
  EXPECT_TRUE(failsAt(silo("outlet_width = 0.05", "outlet_width = 0.2"), 17, 16,
                      "outlet_width = 0.2 m must be smaller than width = 0.2 m"));
  EXPECT_TRUE(failsAt(kHead + kSilo + "outlet_depth = 0.11\n", 19, 16,
                      "outlet_depth = 0.11 m must be at most depth = 0.1 m (equal to depth: a wedge hopper"));
  EXPECT_TRUE(failsAt(silo("outlet_width = 0.05", "outlet_width = 0.15"), 17, 16,
                      "outlet_depth defaults to outlet_width = 0.15 m, which is more than depth = 0.1 m; give "
                      "outlet_depth"));
}

TEST(SiloErrors, HopperShape) {
  EXPECT_TRUE(failsAt(silo("hopper_half_angle = 30", "hopper_half_angle = 0"), 18, 21,
                      "hopper_half_angle must be in (0, 90] degrees from vertical (90: a flat bottom), got 0"));
  EXPECT_TRUE(failsAt(silo("hopper_half_angle = 30", "hopper_half_angle = 95"), 18, 21, "got 95"));
  EXPECT_TRUE(failsAt(kHead + kSilo + "hopper_height = 0.1\n", 19, 1,
                      "give either hopper_half_angle or hopper_height, not both"));
  EXPECT_TRUE(
      failsAt(kHead + replaced(replaced(kSilo, "bin_height = 0.3", "bin_height = 0"), "hopper_half_angle = 30\n", ""),
              16, 14, "bin_height = 0 with a flat bottom leaves no silo walls"));
  EXPECT_TRUE(failsAt(kHead + kSilo + "hoper_height = 0.1\n", 19, 1,
                      "unknown key 'hoper_height' in [silo]; did you mean 'hopper_height'?"));
}

TEST(SiloErrors, MaterialAndNames) {
  EXPECT_TRUE(failsAt(silo("\"glass\"", "\"stel\""), 13, 12, "unknown material \"stel\""));
  EXPECT_TRUE(failsAt(silo("material = \"glass\"\n", ""), 12, 1, "[silo] is missing required key 'material'"));
  const std::string wall =
      "[[wall]]\nname = \"NAME\"\nmaterial = \"glass\"\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n";
  EXPECT_TRUE(failsAt(kHead + replaced(wall, "NAME", "outlet") + kSilo, 16, 1,
                      "[silo] generates a wall named \"outlet\", but the [[wall]] at line 12 has that name; rename "
                      "that wall"));
  // [[wall]] tables are read first, wherever they are in the file.
  EXPECT_TRUE(failsAt(kHead + kSilo + replaced(wall, "NAME", "hopper"), 12, 1,
                      "[silo] generates a wall group named \"hopper\", but the [[wall]] at line 19 has that name"));
}

TEST(SiloErrors, UnknownStageTargetListsTheGroups) {
  EXPECT_TRUE(
      failsAt(kHead + kSilo + "[[stage]]\ndeactivate = [\"bins\"]\n", 20, 15,
              "unknown wall \"bins\"; did you mean \"bin\"? (walls defined: \"bin_x0\", \"bin_x1\", \"bin_y0\", "
              "\"bin_y1\", \"hopper_x0\", \"hopper_x1\", \"hopper_y0\", \"hopper_y1\", \"outlet\"; wall "
              "groups: \"bin\", \"hopper\", \"silo\")"));
}

// Lines 12-15; the file name is the value at 14:8.
std::string mesh(const std::string& file, const std::string& name = "funnel") {
  return kHead + "[[mesh]]\nname = \"" + name + "\"\nfile = \"" + file + "\"\nmaterial = \"glass\"\n";
}

TEST(MeshErrors, MissingFile) {
  EXPECT_TRUE(failsAt(mesh("no/such/funnel.stl"), 14, 8,
                      "no/such/funnel.stl: cannot open the STL file: No such file or directory"));
  EXPECT_TRUE(
      failsAt(replaced(mesh("x.stl"), "file = \"x.stl\"\n", ""), 12, 1, "[[mesh]] is missing required key 'file'"));
}

TEST(MeshErrors, BadAsciiKeywordNamesTheLine) {
  std::string text = "solid funnel\n" + kFacet + kFacet + "endsolid funnel\n";
  text.replace(text.rfind("vertex 0 1 0"), 6, "vertx");
  const std::string path = silodem::testing::writeTempFile("funnel_bad.stl", text);
  EXPECT_TRUE(failsAt(mesh(path), 14, 8, path + ":13: expected 'vertex x y z' (a facet has 3 vertices), got 'vertx'"));
}

TEST(MeshErrors, TruncatedBinary) {
  std::vector<geometry::StlTriangle> triangles(3);
  for (auto& t : triangles) t.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  const std::string path =
      silodem::testing::writeTempFile("funnel_truncated.stl", silodem::testing::binaryStl(triangles, 1200));
  EXPECT_TRUE(failsAt(mesh(path), 14, 8, path + ": binary STL declares 1200 triangles, but the file has room for 3"));
}

TEST(MeshErrors, Triangles) {
  const std::string thin = silodem::testing::writeTempFile(
      "funnel_thin.stl", "solid t\n" + kFacet + replaced(kFacet, "vertex 0 1 0", "vertex 2 1e-13 0") + "endsolid t\n");
  EXPECT_TRUE(failsAt(mesh(thin), 14, 8,
                      thin + ": facet 2 (line 9) is not a valid wall: degenerate wall: the 3 vertices are collinear"));
  const std::string flat = silodem::testing::writeTempFile(
      "funnel_flat.stl", "solid t\n" + replaced(kFacet, "vertex 0 1 0", "vertex 2 0 0") + "endsolid t\n");
  EXPECT_TRUE(failsAt(mesh(flat), 14, 8, flat + " has no triangles of non-zero area (1 zero-area facets skipped)"));
  const std::string empty = silodem::testing::writeTempFile("funnel_empty.stl", "solid t\nendsolid t\n");
  EXPECT_TRUE(failsAt(mesh(empty), 14, 8, empty + " has no triangles"));
}

TEST(MeshErrors, NamesAndKeys) {
  const std::string fan = silodem::testing::stlDataFile("square_fan.stl");
  const std::string wall =
      "[[wall]]\nname = \"NAME\"\nmaterial = \"glass\"\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n";
  EXPECT_TRUE(failsAt(mesh(fan, ""), 13, 8, "mesh name must not be empty"));
  EXPECT_TRUE(failsAt(mesh(fan) + replaced(wall, "NAME", "funnel"), 13, 8,
                      "mesh name \"funnel\" is already the name of a wall or wall group (line 16)"));
  EXPECT_TRUE(failsAt(mesh(fan) + replaced(wall, "NAME", "funnel_2"), 13, 8,
                      "mesh \"funnel\" names its triangles funnel_0, funnel_1, ..., but \"funnel_2\" is already the "
                      "name of a wall or wall group (line 16)"));
  EXPECT_TRUE(failsAt(mesh(fan) + replaced(mesh(fan), kHead, ""), 17, 8,
                      "mesh name \"funnel\" is already the name of a wall or wall group (line 12)"));
  EXPECT_TRUE(failsAt(kHead + kSilo + replaced(mesh(fan, "silo"), kHead, ""), 20, 8,
                      "mesh name \"silo\" is already the name of a wall or wall group (line 12)"));
  EXPECT_TRUE(failsAt(mesh(fan) + "scale = 0\n", 16, 9, "scale must be > 0"));
  EXPECT_TRUE(failsAt(mesh(fan) + "translate = [1, 2]\n", 16, 13, "translate must be an array of 3 numbers (m)"));
  EXPECT_TRUE(failsAt(mesh(fan) + "activ = false\n", 16, 1, "unknown key 'activ' in [[mesh]]; did you mean 'active'?"));
}

}  // namespace
}  // namespace silodem::scene
