// [silo]: the generated walls' names, groups, orientation, areas and hopper angle, and the wall groups
// as stage targets.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "scene/scene_test_support.hpp"
#include "silodem/scene/parse.hpp"

namespace silodem::scene {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

Scene silo(const std::string& keys) {
  return parseSceneText(testing::kHead + "[silo]\nmaterial = \"glass\"\n" + keys, "scene.toml");
}

// Newell's normal, as the engine computes it.
Vec3 normalOf(const Wall& w) {
  Vec3 n = Vec3::Zero();
  for (std::size_t k = 0; k < w.vertices.size(); ++k) n += w.vertices[k].cross(w.vertices[(k + 1) % w.vertices.size()]);
  return n.normalized();
}

double height(const Wall& w, const Vec3& p) { return (p - w.vertices[0]).dot(normalOf(w)); }

// Shoelace area of the polygon projected onto the xy plane.
double projectedArea(const Wall& w) {
  double twice = 0;
  for (std::size_t k = 0; k < w.vertices.size(); ++k) {
    const Vec3& a = w.vertices[k];
    const Vec3& b = w.vertices[(k + 1) % w.vertices.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return std::abs(twice) / 2;
}

std::vector<std::string> namesOf(const Scene& s) {
  std::vector<std::string> names;
  for (const auto& w : s.walls) names.push_back(w.name);
  return names;
}

const WallGroup* group(const Scene& s, const std::string& name) {
  for (const auto& g : s.wallGroups)
    if (g.name == name) return &g;
  return nullptr;
}

const Wall& wall(const Scene& s, const std::string& name) {
  for (const auto& w : s.walls)
    if (w.name == name) return w;
  ADD_FAILURE() << "no wall " << name;
  return s.walls.front();
}

const std::string kHopper = R"(width = 0.2
depth = 0.1
bin_height = 0.3
outlet_width = 0.05
hopper_half_angle = 30
)";

TEST(Silo, HopperWallsAndGroups) {
  const Scene s = silo(kHopper);
  EXPECT_EQ(namesOf(s), (std::vector<std::string>{"bin_x0", "bin_x1", "bin_y0", "bin_y1", "hopper_x0", "hopper_x1",
                                                  "hopper_y0", "hopper_y1", "outlet"}));
  ASSERT_EQ(s.wallGroups.size(), 3u);
  EXPECT_EQ(group(s, "bin")->walls, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(group(s, "hopper")->walls, (std::vector<int>{4, 5, 6, 7}));
  EXPECT_EQ(group(s, "silo")->walls, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  for (const auto& w : s.walls) {
    EXPECT_EQ(w.material, 0);
    EXPECT_TRUE(w.active);
    EXPECT_EQ(w.vertices.size(), 4u);
    EXPECT_EQ(w.where.line, 12);  // the [silo] table
  }
  EXPECT_EQ(group(s, "bin")->where.line, 12);
  EXPECT_FALSE(silo(kHopper + "outlet_active = false\n").walls.back().active);
}

TEST(Silo, WallsComeAfterTheWallTables) {
  const Scene s = parseSceneText(testing::kHead + "[silo]\nmaterial = \"glass\"\n" + kHopper +
                                     "[[wall]]\nname = \"lid\"\nmaterial = \"glass\"\n"
                                     "vertices = [[-0.1, -0.05, 0.5], [-0.1, 0.05, 0.5], [0.1, 0.05, 0.5]]\n",
                                 "scene.toml");
  ASSERT_EQ(s.walls.size(), 10u);
  EXPECT_EQ(s.walls[0].name, "lid");
  EXPECT_EQ(group(s, "bin")->walls, (std::vector<int>{1, 2, 3, 4}));
}

// Each form: a point inside is on the active side of every wall; one below the outlet and one beside the
// bin are not.
TEST(Silo, NormalsPointInside) {
  struct Form {
    const char* name;
    std::string keys;
    double insideZ;
  };
  const std::vector<Form> forms = {
      {"hopper", kHopper, 0.2},
      {"given height",
       "width = 0.2\ndepth = 0.1\nbin_height = 0.3\noutlet_width = 0.04\noutlet_depth = 0.02\n"
       "hopper_height = 0.05\n",
       0.06},
      {"pure hopper", "width = 0.2\ndepth = 0.1\nbin_height = 0\noutlet_width = 0.05\nhopper_height = 0.1\n", 0.099},
      {"wedge",
       "width = 0.2\ndepth = 0.1\nbin_height = 0.3\noutlet_width = 0.05\noutlet_depth = 0.1\n"
       "hopper_half_angle = 45\n",
       0.1},
      {"flat", "width = 0.2\ndepth = 0.1\nbin_height = 0.3\noutlet_width = 0.05\n", 0.01},
      {"flat at 90 degrees",
       "width = 0.2\ndepth = 0.1\nbin_height = 0.3\noutlet_width = 0.05\nhopper_half_angle = 90\n", 0.2},
  };
  for (const auto& f : forms) {
    SCOPED_TRACE(f.name);
    const Scene s = silo(f.keys);
    for (const auto& w : s.walls) {
      SCOPED_TRACE(w.name);
      EXPECT_GT(height(w, Vec3(0.001, -0.002, f.insideZ)), 0);
      EXPECT_GT(height(w, Vec3(0.09, 0.04, f.insideZ)), 0);
    }
    EXPECT_LT(height(wall(s, "outlet"), Vec3(0, 0, -0.01)), 0);
    if (group(s, "bin")) {
      EXPECT_LT(height(wall(s, "bin_x1"), Vec3(0.11, 0, 0.2)), 0);
    }
  }
}

TEST(Silo, HopperAndOutletCoverTheFootprint) {
  for (const std::string extra : {"outlet_depth = 0.03\n", "outlet_depth = 0.1\n", ""}) {
    SCOPED_TRACE(extra);
    const Scene s = silo(kHopper + extra);
    double area = projectedArea(wall(s, "outlet"));
    for (int w : group(s, "hopper")->walls) area += projectedArea(s.walls[w]);
    EXPECT_NEAR(area, 0.2 * 0.1, 1e-15);
  }
}

TEST(Silo, FlatFloorPiecesAndOutletTileTheFootprint) {
  const std::string flat = "width = 0.2\ndepth = 0.1\nbin_height = 0.3\noutlet_width = 0.05\norigin = [1, 2, 3]\n";
  const Scene s = silo(flat);
  EXPECT_EQ(namesOf(s), (std::vector<std::string>{"bin_x0", "bin_x1", "bin_y0", "bin_y1", "floor_x0", "floor_x1",
                                                  "floor_y0", "floor_y1", "outlet"}));
  double area = 0;
  for (const auto& w : s.walls) {
    if (w.name.rfind("bin", 0) == 0) continue;
    for (const auto& v : w.vertices) EXPECT_EQ(v.z(), 3.0) << w.name;
    EXPECT_NEAR(normalOf(w).z(), 1.0, 1e-15) << w.name;
    area += projectedArea(w);
  }
  EXPECT_NEAR(area, 0.2 * 0.1, 1e-13);  // shoelace terms of size |origin|² cancel
  EXPECT_EQ(group(s, "hopper")->walls, (std::vector<int>{4, 5, 6, 7}));
  // A slot across the whole depth leaves no floor pieces along y (they would have no area).
  const Scene slot = silo(flat + "outlet_depth = 0.1\n");
  EXPECT_EQ(namesOf(slot),
            (std::vector<std::string>{"bin_x0", "bin_x1", "bin_y0", "bin_y1", "floor_x0", "floor_x1", "outlet"}));
  area = 0;
  for (int w : group(slot, "hopper")->walls) area += projectedArea(slot.walls[w]);
  EXPECT_NEAR(area + projectedArea(wall(slot, "outlet")), 0.2 * 0.1, 1e-13);
}

TEST(Silo, HopperAngleAndHeight) {
  const Scene s = silo(kHopper + "origin = [0.5, -0.25, 1.0]\n");
  const double H = 0.5 * (0.2 - 0.05) / std::tan(30 * kDegree);
  // Angle from vertical of a face = angle of its inward normal above the horizontal.
  for (const char* name : {"hopper_x0", "hopper_x1"})
    EXPECT_NEAR(std::asin(normalOf(wall(s, name)).z()) / kDegree, 30.0, 1e-9) << name;
  const double yAngle = std::atan(0.5 * (0.1 - 0.05) / H) / kDegree;
  for (const char* name : {"hopper_y0", "hopper_y1"})
    EXPECT_NEAR(std::asin(normalOf(wall(s, name)).z()) / kDegree, yAngle, 1e-9) << name;
  // The outlet is centred on the origin; the bin sits on the hopper.
  const Wall& outlet = wall(s, "outlet");
  Vec3 centre = Vec3::Zero();
  for (const auto& v : outlet.vertices) centre += v / 4;
  EXPECT_NEAR((centre - Vec3(0.5, -0.25, 1.0)).norm(), 0, 1e-15);
  for (const auto& v : wall(s, "bin_x0").vertices) {
    EXPECT_NEAR(v.x(), 0.4, 1e-15);
    EXPECT_TRUE(std::abs(v.z() - (1.0 + H)) < 1e-12 || std::abs(v.z() - (1.3 + H)) < 1e-12) << v.z();
  }
  // hopper_height fixes the height directly.
  const Scene given = silo("width = 0.2\ndepth = 0.1\nbin_height = 0.3\noutlet_width = 0.05\nhopper_height = 0.1\n");
  EXPECT_NEAR(std::atan(0.075 / 0.1) / kDegree, std::asin(normalOf(wall(given, "hopper_x1")).z()) / kDegree, 1e-12);
  double top = 0;
  for (const auto& v : wall(given, "hopper_y1").vertices) top = std::max(top, v.z());
  EXPECT_DOUBLE_EQ(top, 0.1);
}

TEST(Silo, PureHopperHasNoBin) {
  const Scene s = silo("width = 0.2\ndepth = 0.1\nbin_height = 0\noutlet_width = 0.05\nhopper_half_angle = 20\n");
  EXPECT_EQ(namesOf(s), (std::vector<std::string>{"hopper_x0", "hopper_x1", "hopper_y0", "hopper_y1", "outlet"}));
  EXPECT_EQ(group(s, "bin"), nullptr);
  EXPECT_EQ(group(s, "hopper")->walls, group(s, "silo")->walls);
}

// The generated walls, written out as [[wall]] tables, pass the parser's wall rules unchanged.
TEST(Silo, GeneratedWallsPassTheWallRules) {
  for (const std::string& keys :
       {kHopper, kHopper + "outlet_depth = 0.1\n",
        std::string("width = 3\ndepth = 1\nbin_height = 2\noutlet_width = 0.1\n"),
        std::string("width = 0.2\ndepth = 0.3\nbin_height = 0\noutlet_width = 0.01\noutlet_depth = 0.29\n"
                    "hopper_half_angle = 89.9\norigin = [-1e3, 2e3, 5]\n")}) {
    SCOPED_TRACE(keys);
    const Scene s = silo(keys);
    std::string tables;
    char buffer[96];
    for (const auto& w : s.walls) {
      tables += "[[wall]]\nname = \"" + w.name + "\"\nmaterial = \"glass\"\nvertices = [";
      for (const auto& v : w.vertices) {
        std::snprintf(buffer, sizeof buffer, "[%.17g, %.17g, %.17g], ", v.x(), v.y(), v.z());
        tables += buffer;
      }
      tables += "]\n";
    }
    Scene copy;
    ASSERT_NO_THROW(copy = parseSceneText(testing::kHead + tables, "scene.toml"));
    ASSERT_EQ(copy.walls.size(), s.walls.size());
    for (std::size_t k = 0; k < s.walls.size(); ++k) EXPECT_EQ(copy.walls[k].vertices, s.walls[k].vertices);
  }
}

TEST(Silo, StagesSwitchGroups) {
  const Scene s =
      silo(kHopper + "[[stage]]\ndeactivate = [\"silo\"]\n[[stage]]\nactivate = [\"outlet\", \"bin\", \"bin_x1\"]\n");
  ASSERT_EQ(s.stages.size(), 2u);
  const auto& off = std::get<SwitchWallsAction>(s.stages[0].action);
  EXPECT_FALSE(off.activate);
  EXPECT_EQ(off.walls, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  // A wall named alone and again in a group is switched once.
  EXPECT_EQ(std::get<SwitchWallsAction>(s.stages[1].action).walls, (std::vector<int>{8, 0, 1, 2, 3}));
}

}  // namespace
}  // namespace silodem::scene
