// Parsing the silo-workflow keys: source stages (every radius form, rate or mass_rate, count or mass,
// velocity, interval), run = { until_settled, max_time }, [output] checkpoints and [output.wall_stress]
// with its defaults. Values are compared exactly: they are read, not computed, except the number
// fractions that mass_fractions convert to, which use sizes that are powers of two so that the
// conversion is exact in binary and the expected cumulative sums are known to the bit.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "scene/scene_test_support.hpp"
#include "silodem/scene/parse.hpp"

namespace silodem::scene {
namespace {

using testing::kHead;

// A source stage with `radius` (lines 12-13 of the scene).
Scene withSource(const std::string& keys) {
  return parseSceneText(kHead +
                            "[[stage]]\nsource = { region = { min = [-0.5, -0.5, 0.2], max = [0.5, 0.5, 0.6] }, "
                            "material = \"glass\", " +
                            keys + " }\n",
                        "scene.toml");
}

const SourceAction& sourceOf(const Scene& s) { return std::get<SourceAction>(s.stages.at(0).action); }

TEST(SceneParse, SourceRadiusForms) {
  using Kind = RadiusDistribution::Kind;
  {
    const RadiusDistribution d = sourceOf(withSource("rate = 10, count = 5, radius = 0.002")).radius;
    EXPECT_EQ(d.kind, Kind::Fixed);
    EXPECT_EQ(d.min, 0.002);
    EXPECT_EQ(d.max, 0.002);
  }
  {
    const RadiusDistribution d =
        sourceOf(withSource("rate = 10, count = 5, radius = { min = 0.001, max = 0.002 }")).radius;
    EXPECT_EQ(d.kind, Kind::Uniform);
    EXPECT_EQ(d.min, 0.001);
    EXPECT_EQ(d.max, 0.002);
  }
  {  // min = max is a fixed radius
    const RadiusDistribution d =
        sourceOf(withSource("rate = 10, count = 5, radius = { min = 0.002, max = 0.002 }")).radius;
    EXPECT_EQ(d.kind, Kind::Fixed);
    EXPECT_EQ(d.min, 0.002);
  }
  {
    const RadiusDistribution d =
        sourceOf(
            withSource("rate = 10, count = 5, radius = { mean = 0.002, std = 0.0003, min = 0.0015, max = 0.0025 }"))
            .radius;
    EXPECT_EQ(d.kind, Kind::Normal);
    EXPECT_EQ(d.mean, 0.002);
    EXPECT_EQ(d.stddev, 0.0003);
    EXPECT_EQ(d.min, 0.0015);
    EXPECT_EQ(d.max, 0.0025);
  }
  {  // number fractions, normalised and summed
    const RadiusDistribution d =
        sourceOf(withSource("rate = 10, count = 5, radius = { sizes = [0.002, 0.001], fractions = [1, 3] }")).radius;
    EXPECT_EQ(d.kind, Kind::Table);
    EXPECT_EQ(d.sizes, (std::vector<double>{0.002, 0.001}));
    EXPECT_EQ(d.cumulative, (std::vector<double>{0.25, 1.0}));
    EXPECT_EQ(d.min, 0.001);
    EXPECT_EQ(d.max, 0.002);
  }
  {  // mass fractions: number fraction ∝ mass fraction / r³. Sizes 2^-10, 2^-9, 2^-8 m with mass fractions
     // 1/4, 1/4, 1/2 give weights 2^28, 2^25, 2^23: number fractions 32/37, 4/37, 1/37.
    const RadiusDistribution d = sourceOf(withSource("rate = 10, count = 5, radius = { sizes = [0.0009765625, "
                                                     "0.001953125, 0.00390625], mass_fractions = [0.25, 0.25, 0.5] }"))
                                     .radius;
    EXPECT_EQ(d.kind, Kind::Table);
    ASSERT_EQ(d.cumulative.size(), 3u);
    EXPECT_EQ(d.cumulative[0], 32.0 / 37.0);
    EXPECT_EQ(d.cumulative[1], 32.0 / 37.0 + 4.0 / 37.0);
    EXPECT_EQ(d.cumulative[2], 1.0);
    EXPECT_EQ(d.min, 0.0009765625);
    EXPECT_EQ(d.max, 0.00390625);
  }
}

TEST(SceneParse, SourceRateLimitsVelocityInterval) {
  {
    const Scene s = withSource("rate = 250, count = 40, radius = 0.002");
    const SourceAction& a = sourceOf(s);
    EXPECT_EQ(a.name, "source");  // the default name
    EXPECT_EQ(a.region.min, Vec3(-0.5, -0.5, 0.2));
    EXPECT_EQ(a.region.max, Vec3(0.5, 0.5, 0.6));
    EXPECT_EQ(a.rate, 250.0);
    EXPECT_FALSE(a.rateIsMass);
    EXPECT_EQ(a.count, 40);
    EXPECT_EQ(a.mass, 0.0);  // no mass limit
    EXPECT_EQ(a.material, 0);
    EXPECT_EQ(a.velocity, Vec3::Zero());
    EXPECT_EQ(a.interval, 0.0);  // 0: the engine's fall-one-diameter interval
    EXPECT_EQ(a.where.line, 13);
    EXPECT_EQ(s.stages[0].where.line, 13);
    EXPECT_EQ(s.stages[0].where.column, 10);
  }
  {
    const SourceAction a =
        sourceOf(withSource("name = \"feed\", mass_rate = 0.5, mass = 1.25, count = 7, radius = 0.002, velocity = [0, "
                            "0.1, -0.5], interval = 0.004"));
    EXPECT_EQ(a.name, "feed");
    EXPECT_EQ(a.rate, 0.5);
    EXPECT_TRUE(a.rateIsMass);
    EXPECT_EQ(a.mass, 1.25);
    EXPECT_EQ(a.count, 7);
    EXPECT_EQ(a.velocity, Vec3(0, 0.1, -0.5));
    EXPECT_EQ(a.interval, 0.004);
  }
  {  // a mass limit alone
    const SourceAction a = sourceOf(withSource("rate = 100, mass = 0.01, radius = 0.002"));
    EXPECT_EQ(a.count, 0);
    EXPECT_EQ(a.mass, 0.01);
  }
}

TEST(SceneParse, RunForms) {
  const Scene s = parseSceneText(
      kHead + "[[stage]]\nrun = 0.5\n[[stage]]\nrun = { until_settled = 1e-7, max_time = 2.0 }\n", "scene.toml");
  ASSERT_EQ(s.stages.size(), 2u);
  const auto& plain = std::get<RunAction>(s.stages[0].action);
  EXPECT_EQ(plain.duration, 0.5);
  EXPECT_EQ(plain.settledEnergy, 0.0);  // run the full duration
  const auto& settled = std::get<RunAction>(s.stages[1].action);
  EXPECT_EQ(settled.duration, 2.0);
  EXPECT_EQ(settled.settledEnergy, 1e-7);
}

TEST(SceneParse, OutputCheckpoints) {
  const Scene defaults = parseSceneText(kHead + "[output]\nfile = \"a.h5\"\n", "scene.toml");
  EXPECT_EQ(defaults.output.checkpointEvery, 0.0);
  EXPECT_EQ(defaults.output.checkpointFile, "");  // the engine derives a.checkpoint.h5
  EXPECT_EQ(defaults.output.wallStress.bins, 0);  // not sampled
  const Scene s = parseSceneText(
      kHead + "[output]\nfile = \"a.h5\"\ncheckpoint_every = 0.25\ncheckpoint_file = \"b.h5\"\n", "scene.toml");
  EXPECT_EQ(s.output.checkpointEvery, 0.25);
  EXPECT_EQ(s.output.checkpointFile, "b.h5");
}

// Three walls spanning z from -0.2 to 0.7: a floor and two sides.
const std::string kWalls = R"([[wall]]
name = "floor"
material = "glass"
vertices = [[-1, -1, -0.2], [1, -1, -0.2], [1, 1, -0.2], [-1, 1, -0.2]]
[[wall]]
name = "left"
material = "glass"
vertices = [[-1, -1, -0.2], [-1, 1, -0.2], [-1, 1, 0.7], [-1, -1, 0.7]]
[[wall]]
name = "right"
material = "glass"
vertices = [[1, -1, -0.2], [1, -1, 0.7], [1, 1, 0.7], [1, 1, -0.2]]
)";

TEST(SceneParse, WallStressValues) {
  const Scene s = parseSceneText(kHead + kWalls +
                                     "[output]\nfile = \"a.h5\"\nseries_every = 0.01\n"
                                     "[output.wall_stress]\nbins = 12\nz_min = 0.1\nz_max = 0.4\nwindow = 0.05\n"
                                     "profile_walls = [\"right\", \"left\", \"right\"]\n",
                                 "scene.toml");
  const WallStress& w = s.output.wallStress;
  EXPECT_EQ(w.bins, 12);
  EXPECT_EQ(w.zMin, 0.1);
  EXPECT_EQ(w.zMax, 0.4);
  EXPECT_EQ(w.window, 0.05);
  EXPECT_EQ(w.profileWalls, (std::vector<int>{2, 1}));  // a wall named twice is summed once
  EXPECT_EQ(w.where.line, 27);                          // the [output.wall_stress] header
}

TEST(SceneParse, WallStressDefaults) {
  // The z range is the walls' z extent, the window one series interval, the profile every wall.
  const Scene s = parseSceneText(
      kHead + kWalls + "[output]\nfile = \"a.h5\"\nseries_every = 0.01\nwall_stress = { bins = 3 }\n", "scene.toml");
  const WallStress& w = s.output.wallStress;
  EXPECT_EQ(w.bins, 3);
  EXPECT_EQ(w.zMin, -0.2);
  EXPECT_EQ(w.zMax, 0.7);
  EXPECT_EQ(w.window, 0.01);
  EXPECT_EQ(w.profileWalls, (std::vector<int>{0, 1, 2}));
  // Without series_every the window is 0: the rows (at the start and the end) average since the last one.
  const Scene once =
      parseSceneText(kHead + kWalls + "[output]\nfile = \"a.h5\"\nwall_stress = { bins = 3 }\n", "scene.toml");
  EXPECT_EQ(once.output.wallStress.window, 0.0);
}

TEST(SceneParse, WallStressProfileDefaultsToTheSiloBin) {
  // A [silo] with a hopper and one [[wall]], which comes first (walls are numbered before the generated
  // ones): lid (0), bin_x0..bin_y1 (1-4), hopper_x0..hopper_y1 (5-8), outlet (9). The profile is the
  // "bin" group only.
  const Scene s = parseSceneText(kHead + R"([silo]
material = "glass"
width = 0.2
depth = 0.1
bin_height = 0.3
outlet_width = 0.05
hopper_half_angle = 30
[[wall]]
name = "lid"
material = "glass"
vertices = [[-0.1, -0.05, 0.9], [-0.1, 0.05, 0.9], [0.1, 0.05, 0.9]]
[output]
file = "a.h5"
wall_stress = { bins = 5 }
)",
                                 "scene.toml");
  ASSERT_EQ(s.walls.size(), 10u);
  EXPECT_EQ(s.output.wallStress.profileWalls, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(s.walls[1].name, "bin_x0");
  // The z range still spans every wall, the lid included.
  EXPECT_EQ(s.output.wallStress.zMax, 0.9);
}

}  // namespace
}  // namespace silodem::scene
