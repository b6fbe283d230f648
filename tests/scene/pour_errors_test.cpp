// Input errors of the silo-workflow keys not covered by SceneErrors.SourceKeys: [output.wall_stress]
// (bins, z range, window, profile walls, walls needed) and a radius table with both fraction forms.
// Each checks the exact FILE:LINE:COL and a key part of the message.
#include <gtest/gtest.h>

#include <string>

#include "scene/scene_test_support.hpp"
#include "silodem/scene/parse.hpp"

namespace silodem::scene {
namespace {

using testing::failsAt;
using testing::kHead;

// kHead, a floor at z = 0 (lines 12-15) and a side wall up to z = 1 (16-19), then [output] with a series
// interval of 0.01 s (20-22); `line` is line 23.
std::string withWallStress(const std::string& line) {
  return kHead + R"([[wall]]
name = "floor"
material = "glass"
vertices = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
[[wall]]
name = "side"
material = "glass"
vertices = [[-1, -1, 0], [-1, 1, 0], [-1, 1, 1], [-1, -1, 1]]
[output]
file = "a.h5"
series_every = 0.01
)" + line +
         "\n";
}

TEST(SceneErrors, WallStressKeys) {
  EXPECT_TRUE(
      failsAt(withWallStress("wall_stress = { bins = 4, window = 0.025 }"), 23, 36,
              "wall_stress.window = 0.025 s must be a whole number of series intervals (series_every = 0.01 s)"));
  EXPECT_TRUE(failsAt(withWallStress("wall_stress = { bins = 4, window = 0.004 }"), 23, 36,
                      "must be a whole number of series intervals"));
  EXPECT_NO_THROW((void)parseSceneText(withWallStress("wall_stress = { bins = 4, window = 0.03 }"), "scene.toml"));
  EXPECT_TRUE(failsAt(withWallStress("wall_stress = { bins = 4, map = { rows = 0, columns = 3 } }"), 23, 42,
                      "wall_stress.map.rows must be in 1..1000, got 0"));
  EXPECT_TRUE(failsAt(withWallStress("wall_stress = { bins = 4, map = { rows = 2, column = 3 } }"), 23, 45,
                      "unknown key 'column' in wall_stress.map; did you mean 'columns'?"));
  const auto mapped = parseSceneText(withWallStress("wall_stress = { bins = 4, map = { rows = 5, columns = 3 } }"),
                                     "scene.toml");
  EXPECT_EQ(mapped.output.wallStress.mapRows, 5);
  EXPECT_EQ(mapped.output.wallStress.mapColumns, 3);
  EXPECT_TRUE(
      failsAt(withWallStress("wall_stress = { bins = 0 }"), 23, 24, "wall_stress.bins must be in 1..100000, got 0"));
  EXPECT_TRUE(failsAt(withWallStress("wall_stress = { bins = 100001 }"), 23, 24,
                      "wall_stress.bins must be in 1..100000, got 100001"));
  EXPECT_TRUE(failsAt(withWallStress("wall_stress = { bins = 4, z_min = 0.5, z_max = 0.5 }"), 23, 48,
                      "wall_stress.z_max = 0.5 m must be above wall_stress.z_min = 0.5 m"));
  // z_min alone above the walls' top (z = 1, the default z_max): the error is at z_min.
  EXPECT_TRUE(failsAt(withWallStress("wall_stress = { bins = 4, z_min = 1.5 }"), 23, 35,
                      "wall_stress.z_max = 1 m must be above wall_stress.z_min = 1.5 m"));
  EXPECT_TRUE(failsAt(withWallStress("wall_stress = { bins = 4, profile_walls = [\"flor\"] }"), 23, 44,
                      "unknown wall \"flor\"; did you mean \"floor\"?"));
  EXPECT_TRUE(failsAt(withWallStress("wall_stress = { bins = 4, windw = 0.01 }"), 23, 27, "did you mean 'window'?"));
}

TEST(SceneErrors, WallStressNeedsSeriesAndWalls) {
  // A side wall (lines 12-15) and [output] without series_every (16-17); the wall_stress line is 18.
  const std::string noSeries =
      kHead +
      "[[wall]]\nname = \"side\"\nmaterial = \"glass\"\n"
      "vertices = [[-1, -1, 0], [-1, 1, 0], [-1, 1, 1], [-1, -1, 1]]\n[output]\nfile = \"a.h5\"\n";
  EXPECT_TRUE(failsAt(noSeries + "wall_stress = { bins = 4, window = 0.02 }\n", 18, 36,
                      "wall_stress.window needs [output] series_every > 0"));
  EXPECT_TRUE(failsAt(kHead + "[output]\nfile = \"a.h5\"\nwall_stress = { bins = 4 }\n", 14, 15,
                      "[output.wall_stress] needs walls, but the scene has none"));
}

// [[sensor]] after the walls of withWallStress (an empty [output] line 23): the table starts at line 24.
TEST(SceneErrors, SensorKeys) {
  const auto sensor = [](const std::string& body) { return withWallStress("") + "[[sensor]]\n" + body; };
  EXPECT_TRUE(failsAt(sensor("name = \"out\"\nwall = \"floor\"\nvertices = [[0, 0, 0], [1, 0, 0], [1, 1, 0]]\n"), 27,
                      12, "a sensor needs one of wall"));
  EXPECT_TRUE(failsAt(sensor("name = \"out\"\n"), 25, 8, "got neither"));
  EXPECT_TRUE(failsAt(sensor("name = \"out\"\nwall = \"flor\"\n"), 26, 8, "flor"));
  EXPECT_TRUE(failsAt(sensor("name = \"out\"\nvertices = [[0, 0, 0], [1, 0, 0]]\n"), 26, 12,
                      "a sensor needs 3 or 4 vertices"));
  EXPECT_TRUE(failsAt(sensor("name = \"out\"\nwall = \"floor\"\nprofile_bins = 0\n"), 27, 16,
                      "sensor.profile_bins must be in 1..10000, got 0"));
  const auto parsed = parseSceneText(sensor("name = \"out\"\nwall = \"floor\"\nprofile_bins = 4\n"), "scene.toml");
  ASSERT_EQ(parsed.sensors.size(), 1u);
  EXPECT_EQ(parsed.sensors[0].profileBins, 4);
  EXPECT_EQ(parsed.sensors[0].vertices, parsed.walls[0].vertices);
}

TEST(SceneErrors, RadiusTableWithBothFractionForms) {
  EXPECT_TRUE(failsAt(kHead +
                          "[[stage]]\nsource = { region = { min = [0.1, 0.1, 0.1], max = [0.9, 0.9, 0.9] }, rate = 10, "
                          "count = 5, radius = { sizes = [0.01, 0.02], fractions = [1, 1], mass_fractions = [1, 1] }, "
                          "material = \"glass\" }\n",
                      13, 163, "give either radius.fractions (by number) or radius.mass_fractions, not both"));
}

}  // namespace
}  // namespace silodem::scene
