// Particles created overlapping each other are refused when the scene is parsed: a particle list whose
// spheres overlap, and a lattice whose neighbouring sites (after jitter) are closer than a diameter.
// kHead (lines 1-11) is a valid head (domain ±1 m, material "glass"); appended text starts at line 12.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "scene/scene_test_support.hpp"
#include "silodem/scene/parse.hpp"

namespace silodem::scene {
namespace {

using testing::failsAt;
using testing::kHead;

std::string stage(const std::string& line) { return kHead + "[[stage]]\n" + line + "\n"; }

std::string sphere(const std::string& position, const std::string& radius = "0.01") {
  return "{ position = " + position + ", radius = " + radius + ", material = \"glass\" }";
}

std::string list(const std::string& spheres) { return stage("create = { particles = [ " + spheres + " ] }"); }

TEST(OverlapErrors, ParticleListOverlapNamesBothParticlesAndTheDepth) {
  EXPECT_TRUE(failsAt(list(sphere("[0, 0, 0]") + ", " + sphere("[0.015, 0, 0]")), 13, 100,
                      "particles[1] overlaps particles[0]: centres [0.015, 0, 0] m and [0, 0, 0] m are 0.015 m apart, "
                      "less than the sum of their radii 0.02 m (overlap 0.005 m); particles may touch but not "
                      "overlap: place their centres at least the sum of their radii apart, or make them smaller"));
  // Different radii: 0.01 + 0.005 > 0.0149.
  EXPECT_TRUE(failsAt(list(sphere("[0, 0, 0]") + ", " + sphere("[0, 0.0149, 0]", "0.005")), 13, 100,
                      "are 0.0149 m apart, less than the sum of their radii 0.015 m (overlap 0.0001 m)"));
  // The same place twice.
  EXPECT_TRUE(
      failsAt(list(sphere("[0.5, 0.5, 0.5]") + ", " + sphere("[0.5, 0.5, 0.5]")), 13, 106,
              "particles[1] overlaps particles[0]: centres [0.5, 0.5, 0.5] m and [0.5, 0.5, 0.5] m are 0 m apart"));
}

// The error is at the first particle (in list order) that overlaps an earlier one, and names the
// earliest it overlaps, with its line when that is another.
TEST(OverlapErrors, ParticleListOverlapIsReportedAtTheLaterParticle) {
  const std::string text = kHead + "[[stage]]\ncreate = { particles = [\n  " + sphere("[0, 0, 0]") + ",\n  " +
                           sphere("[0.03, 0, 0]") + ",\n  " + sphere("[0.015, 0, 0]") + ",\n  " +
                           sphere("[0, 0.0199, 0]") + " ] }\n";
  // particles[2] overlaps particles[0] and particles[1]; particles[3] overlaps particles[0] too.
  EXPECT_TRUE(failsAt(text, 16, 16, "particles[2] overlaps particles[0] (line 14): centres [0.015, 0, 0] m"));
}

TEST(OverlapErrors, TouchingParticlesAreAllowed) {
  EXPECT_NO_THROW(parseSceneText(list(sphere("[0, 0, 0]") + ", " + sphere("[0.02, 0, 0]")), "scene.toml"));
  EXPECT_NO_THROW(parseSceneText(list(sphere("[0, 0, 0]") + ", " + sphere("[0, 0, 0.015]", "0.005")), "scene.toml"));
  // Far apart, very different sizes.
  EXPECT_NO_THROW(parseSceneText(list(sphere("[-0.9, -0.9, -0.9]", "0.001") + ", " + sphere("[0.5, 0.5, 0.5]", "0.3")),
                                 "scene.toml"));
}

// A large list is checked in time linear in its length (cells of a diameter); decimal positions that
// touch to within rounding pass, one overlapping sphere at the end is found.
TEST(OverlapErrors, LargeParticleListTouchingOnAGridAndOneOverlap) {
  std::string spheres;
  char position[96];
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) {
      std::snprintf(position, sizeof position, "[%.17g, %.17g, 0.1]", -0.99 + 0.02 * i, -0.99 + 0.02 * j);
      spheres += (spheres.empty() ? "" : ",\n  ") + sphere(position);
    }
  EXPECT_NO_THROW(parseSceneText(list(spheres), "scene.toml"));
  // Between sites (50, 50) and (50, 51), 0.01 m above: 0.0141 m from each.
  EXPECT_TRUE(failsAt(list(spheres + ",\n  " + sphere("[0.01, 0.02, 0.11]")), 13 + 10000, 16,
                      "particles[10000] overlaps particles[5050] (line 5063): centres [0.01, 0.02, 0.11] m and "
                      "[0.01, 0.01, 0.1] m are 0.0141421 m apart"));
}

TEST(OverlapErrors, LatticeSpacingBelowADiameterNamesNeighbouringSites) {
  EXPECT_TRUE(failsAt(stage("create = { lattice = { min = [0, 0, 0], max = [0.1, 0.1, 0.1], spacing = 0.02 }, "
                            "radius = 0.011, material = \"glass\" }"),
                      13, 91,
                      "lattice particles would overlap: 2 × (radius + jitter) = 0.022 m exceeds lattice.spacing = "
                      "0.02 m: neighbouring sites 0 at [0.01, 0.01, 0.01] m and 1 at [0.03, 0.01, 0.01] m are 0.02 m "
                      "apart, so their particles overlap by 0.002 m; particles may touch but not overlap: use "
                      "lattice.spacing >= 2 × (radius + jitter), or a smaller radius"));
  // One site along x and y: the neighbours are along z, sites 0 and 1.
  EXPECT_TRUE(failsAt(stage("create = { lattice = { min = [0, 0, 0], max = [0.02, 0.02, 0.1], spacing = 0.02 }, "
                            "radius = 0.011, material = \"glass\" }"),
                      13, 93, "neighbouring sites 0 at [0.01, 0.01, 0.01] m and 1 at [0.01, 0.01, 0.03] m"));
  // One site along x: the neighbours are along y.
  EXPECT_TRUE(failsAt(stage("create = { lattice = { min = [0, 0, 0], max = [0.02, 0.1, 0.1], spacing = 0.02 }, "
                            "radius = 0.011, material = \"glass\" }"),
                      13, 92, "neighbouring sites 0 at [0.01, 0.01, 0.01] m and 1 at [0.01, 0.03, 0.01] m"));
}

TEST(OverlapErrors, LatticeJitterMustNotMakeNeighboursOverlap) {
  EXPECT_TRUE(failsAt(stage("create = { lattice = { min = [0, 0, 0], max = [0.1, 0.1, 0.1], spacing = 0.02 }, "
                            "radius = 0.009, material = \"glass\", jitter = 0.002 }"),
                      13, 127,
                      "lattice particles would overlap: 2 × (radius + jitter) = 0.022 m exceeds lattice.spacing = "
                      "0.02 m: neighbouring sites 0 at [0.01, 0.01, 0.01] m and 1 at [0.03, 0.01, 0.01] m are 0.02 m "
                      "apart, so their particles can overlap by up to 0.002 m after jitter; particles may touch but "
                      "not overlap: use lattice.spacing >= 2 × (radius + jitter), or a smaller radius or jitter"));
}

TEST(OverlapErrors, LatticesThatDoNotOverlapAreAllowed) {
  // Touching neighbours: spacing = 2 × radius, and 2 × (radius + jitter).
  EXPECT_NO_THROW(
      parseSceneText(stage("create = { lattice = { min = [0, 0, 0], max = [0.1, 0.1, 0.1], spacing = 0.02 }, "
                           "radius = 0.01, material = \"glass\" }"),
                     "scene.toml"));
  EXPECT_NO_THROW(
      parseSceneText(stage("create = { lattice = { min = [0, 0, 0], max = [0.1, 0.1, 0.1], spacing = 0.02 }, "
                           "radius = 0.0075, material = \"glass\", jitter = 0.0025 }"),
                     "scene.toml"));
  // A single site has no neighbour to overlap.
  EXPECT_NO_THROW(
      parseSceneText(stage("create = { lattice = { min = [0, 0, 0], max = [0.02, 0.02, 0.02], spacing = 0.02 }, "
                           "radius = 0.05, material = \"glass\" }"),
                     "scene.toml"));
}

}  // namespace
}  // namespace silodem::scene
