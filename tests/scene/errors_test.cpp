// One test per class of scene-file error: each checks the exact FILE:LINE:COL and a key part of the
// message. kHead (lines 1-11) is a valid head; appended text starts at line 12.
#include <gtest/gtest.h>

#include <string>

#include "scene/scene_test_support.hpp"
#include "silodem/scene/parse.hpp"

namespace silodem::scene {
namespace {

using testing::failsAt;
using testing::kHead;

using testing::replaced;

using testing::kFloor;

const std::string kSteel = R"([[material]]
name = "steel"
density = 7800
youngs_modulus = 2.1e11
poisson_ratio = 0.3
)";

std::string wallWith(const std::string& vertices) {
  return kHead + "[[wall]]\nname = \"w\"\nmaterial = \"glass\"\nvertices = " + vertices + "\n";
}

std::string stage(const std::string& line) { return kHead + "[[stage]]\n" + line + "\n"; }

TEST(SceneErrors, UnknownKeyAtEveryLevelSuggestsTheNearest) {
  EXPECT_TRUE(failsAt(kHead + "[outptu]\nfile = \"a.h5\"\n", 12, 2,
                      "unknown key 'outptu' in the scene file; did you mean 'output'?"));
  EXPECT_TRUE(failsAt(replaced(kHead, "dt = 1e-6\n", "dt = 1e-6\ngravty = [0, 0, -9.81]\n"), 3, 1,
                      "unknown key 'gravty' in [simulation]; did you mean 'gravity'?"));
  EXPECT_TRUE(failsAt(replaced(kHead, "max = [1, 1, 1] }", "max = [1, 1, 1], maxx = [2, 2, 2] }"), 3, 49,
                      "unknown key 'maxx' in domain; did you mean 'max'?"));
  EXPECT_TRUE(
      failsAt(kHead + "frction = 0.3\n", 12, 1, "unknown key 'frction' in [[contact]]; did you mean 'friction'?"));
  EXPECT_TRUE(failsAt(stage("create = { particles = [ { position = [0, 0, 0], radius = 0.01, material = \"glass\", "
                            "velocty = [1, 0, 0] } ] }"),
                      13, 85, "unknown key 'velocty' in particle; did you mean 'velocity'?"));
  // Nothing close: no suggestion, but the allowed keys.
  EXPECT_TRUE(failsAt(
      kHead + "[[stage]]\nrun = 1\nbanana = 2\n", 14, 1,
      "unknown key 'banana' in [[stage]] (allowed: create, source, remove, activate, deactivate, run, render, move)"));
  // A key of another create form.
  EXPECT_TRUE(failsAt(stage("create = { random = { min = [0, 0, 0], max = [1, 1, 1], count = 5 }, radius = 0.01, "
                            "material = \"glass\", jitter = 0.001 }"),
                      13, 105, "unknown key 'jitter' in create (random form)"));
}

TEST(SceneErrors, WrongType) {
  EXPECT_TRUE(failsAt(replaced(kHead, "dt = 1e-6", "dt = \"fast\""), 2, 6, "dt must be a number (s), got a string"));
  EXPECT_TRUE(failsAt(replaced(kHead, "dt = 1e-6\n", "dt = 1e-6\ngravity = [0, 0]\n"), 3, 11,
                      "gravity must be an array of 3 numbers (m/s²), got an array of 2 elements"));
  EXPECT_TRUE(failsAt(replaced(kHead, "dt = 1e-6\n", "dt = 1e-6\ngravity = [0, 0, \"down\"]\n"), 3, 18,
                      "gravity[2] must be a number (m/s²), got a string"));
  EXPECT_TRUE(
      failsAt(replaced(kHead, "dt = 1e-6\n", "dt = 1e-6\nseed = 1.5\n"), 3, 8, "seed must be an integer, got a float"));
  EXPECT_TRUE(failsAt(kHead + kFloor + "active = \"yes\"\n", 16, 10, "active must be true or false, got a string"));
  EXPECT_TRUE(failsAt(stage("create = 5"), 13, 10, "create must be a table { ... }, got an integer"));
  EXPECT_TRUE(failsAt(replaced(kHead, "[[material]]", "[material]"), 4, 1,
                      "material must be an array of tables ([[material]]), got a table"));
  EXPECT_TRUE(
      failsAt(replaced(kHead, "normal = \"hertz\"", "normal = 1"), 11, 10, "normal must be a string, got an integer"));
}

TEST(SceneErrors, MissingRequiredKeyIsReportedAtTheTable) {
  EXPECT_TRUE(failsAt(replaced(kHead, "density = 2800\n", ""), 4, 1, "[[material]] is missing required key 'density'"));
  EXPECT_TRUE(failsAt("[simulation]\ndt = 1e-6\n", 1, 1, "[simulation] is missing required key 'domain'"));
  EXPECT_TRUE(failsAt(replaced(kHead, ", max = [1, 1, 1]", ""), 3, 10, "domain is missing required key 'max'"));
  EXPECT_TRUE(failsAt("# no simulation\n[[material]]\nname = \"a\"\n", 1, 1, "no [simulation] table"));
  EXPECT_TRUE(failsAt(stage("create = { particles = [ { position = [0, 0, 0], material = \"glass\" } ] }"), 13, 26,
                      "particle is missing required key 'radius'"));
  EXPECT_TRUE(failsAt(kHead + "tangential = \"cundall\"\ntangential_stiffness = 1e5\n", 9, 1,
                      "[[contact]] is missing required key 'friction'"));
  EXPECT_TRUE(failsAt(replaced(kHead, "\"hertz\"", "\"linear\""), 9, 1,
                      "[[contact]] is missing required key 'normal_stiffness'"));
}

TEST(SceneErrors, UnknownMaterialOrWallNameListsTheKnownOnes) {
  EXPECT_TRUE(
      failsAt(stage("create = { particles = [ { position = [0, 0, 0], radius = 0.01, material = \"glas\" } ] }"), 13,
              76, "unknown material \"glas\"; did you mean \"glass\"? (materials defined: \"glass\")"));
  EXPECT_TRUE(failsAt(replaced(kHead, "[\"glass\", \"glass\"]", "[\"glass\", \"steel\"]"), 10, 21,
                      "unknown material \"steel\" (materials defined: \"glass\")"));
  EXPECT_TRUE(failsAt(kHead + kFloor + "[[stage]]\ndeactivate = [\"flor\"]\n", 17, 15,
                      "unknown wall \"flor\"; did you mean \"floor\"? (walls defined: \"floor\")"));
  EXPECT_TRUE(failsAt(stage("activate = [\"lid\"]"), 13, 13, "unknown wall \"lid\" (walls defined: none)"));
}

TEST(SceneErrors, NonPositiveRadiusDensityOrModulus) {
  EXPECT_TRUE(failsAt(stage("create = { particles = [ { position = [0, 0, 0], radius = 0, material = \"glass\" } ] }"),
                      13, 59, "radius must be > 0 m, got 0"));
  EXPECT_TRUE(failsAt(replaced(kHead, "density = 2800", "density = -1"), 6, 11, "density must be > 0 kg/m³, got -1"));
  EXPECT_TRUE(failsAt(replaced(kHead, "youngs_modulus = 4.8e10", "youngs_modulus = 0"), 7, 18,
                      "youngs_modulus must be > 0 Pa, got 0"));
  EXPECT_TRUE(failsAt(stage("create = { lattice = { min = [0, 0, 0], max = [1, 1, 1], spacing = 0.1 }, radius = -0.01, "
                            "material = \"glass\" }"),
                      13, 84, "radius must be > 0 m, got -0.01"));
}

TEST(SceneErrors, PoissonRatioOutsideOpenInterval) {
  for (const char* bad : {"0.5", "-1", "0.7"})
    EXPECT_TRUE(failsAt(replaced(kHead, "poisson_ratio = 0.2", std::string("poisson_ratio = ") + bad), 8, 17,
                        "poisson_ratio must be in the open interval (-1, 0.5)"));
}

TEST(SceneErrors, NegativeFrictionDampingOrStiffness) {
  EXPECT_TRUE(failsAt(kHead + "normal_damping = -0.1\n", 12, 18, "normal_damping must be >= 0"));
  EXPECT_TRUE(failsAt(kHead + "tangential = \"cundall\"\ntangential_stiffness = 1e5\nfriction = -0.3\n", 14, 12,
                      "friction must be >= 0, got -0.3"));
  EXPECT_TRUE(failsAt(kHead + "tangential = \"cundall\"\ntangential_stiffness = -1e5\nfriction = 0.3\n", 13, 24,
                      "tangential_stiffness must be > 0 N/m"));
  EXPECT_TRUE(failsAt(kHead + "tangential = \"cundall\"\ntangential_stiffness = 1e5\nfriction = 0.3\n"
                              "tangential_damping = -2\n",
                      15, 22, "tangential_damping must be >= 0 kg/s"));
  EXPECT_TRUE(failsAt(replaced(kHead, "\"hertz\"", "\"linear\"") + "normal_stiffness = -5\n", 12, 20,
                      "normal_stiffness must be > 0 N/m"));
}

TEST(SceneErrors, WallGeometry) {
  EXPECT_TRUE(failsAt(wallWith("[[0, 0, 0], [1, 0, 0]]"), 15, 12, "a wall needs 3 or 4 vertices"));
  EXPECT_TRUE(failsAt(wallWith("[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0.5, 0]]"), 15, 12,
                      "a wall needs 3 or 4 vertices"));
  EXPECT_TRUE(failsAt(wallWith("[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.001]]"), 15, 12,
                      "non-planar wall: vertex 4 is 0.001 m off the plane of vertices 1-3"));
  EXPECT_TRUE(failsAt(wallWith("[[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]"), 15, 12, "non-convex wall"));
  EXPECT_TRUE(failsAt(wallWith("[[0, 0, 0], [1, 0, 0], [0.2, 0.2, 0], [0, 1, 0]]"), 15, 12,
                      "non-convex wall: the corner at vertex 3"));
  EXPECT_TRUE(failsAt(wallWith("[[0, 0, 0], [1, 0, 0], [2, 0, 0]]"), 15, 12,
                      "degenerate wall: the 3 vertices are collinear (zero area)"));
  EXPECT_TRUE(failsAt(wallWith("[[0, 0, 0], [1, 0, 0], [1, 0, 0], [0, 1, 0]]"), 15, 12,
                      "degenerate wall: vertices 2 and 3 coincide"));
  EXPECT_TRUE(failsAt(wallWith("[[0, 0, 0], [0, 0, 0], [0, 0, 0]]"), 15, 12, "degenerate wall: all vertices coincide"));
  EXPECT_TRUE(failsAt(wallWith("[[0, 0, 0], [1, 0, 0], [1, 1]]"), 15, 35,
                      "vertices[2] must be an array of 3 numbers (m), got an array of 2 elements"));
}

TEST(SceneErrors, DuplicateMaterialWallOrContact) {
  EXPECT_TRUE(failsAt(kHead + replaced(kSteel, "\"steel\"", "\"glass\""), 13, 8,
                      "duplicate material name \"glass\" (first defined at line 4)"));
  EXPECT_TRUE(failsAt(kHead + kFloor + kFloor, 17, 8, "duplicate wall name \"floor\" (first defined at line 12)"));
  EXPECT_TRUE(failsAt(kHead + "[[contact]]\nbetween = [\"glass\", \"glass\"]\nnormal = \"hertz\"\n", 13, 11,
                      "duplicate [[contact]] for \"glass\" and \"glass\" (first defined at line 9)"));
}

TEST(SceneErrors, ParticleOrBoxOutsideTheDomain) {
  EXPECT_TRUE(
      failsAt(stage("create = { particles = [ { position = [0, 0, 1.5], radius = 0.01, material = \"glass\" } ] }"), 13,
              39, "particle centre [0, 0, 1.5] m is outside the domain [-1, -1, -1] to [1, 1, 1]"));
  EXPECT_TRUE(failsAt(stage("create = { lattice = { min = [0, 0, 0], max = [1, 1, 2], spacing = 0.1 }, radius = 0.01, "
                            "material = \"glass\" }"),
                      13, 22, "the lattice box is not inside the domain: max.z = 2 m > domain max.z = 1 m"));
  EXPECT_TRUE(failsAt(stage("create = { random = { min = [-2, 0, 0], max = [1, 1, 1], count = 10 }, radius = 0.01, "
                            "material = \"glass\" }"),
                      13, 21, "the random box is not inside the domain: min.x = -2 m < domain min.x = -1 m"));
}

TEST(SceneErrors, DomainMinNotBelowMax) {
  EXPECT_TRUE(
      failsAt(replaced(kHead, "min = [-1, -1, -1]", "min = [-1, -1, 1]"), 3, 37,
              "domain.max must be greater than domain.min in x, y and z; got domain.min.z = 1 >= domain.max.z = 1"));
  EXPECT_TRUE(failsAt(stage("remove = { region = { min = [0, 0, 0], max = [1, -1, 1] } }"), 13, 46,
                      "region.max must be greater than region.min"));
}

TEST(SceneErrors, StageNeedsExactlyOneAction) {
  EXPECT_TRUE(failsAt(kHead + kFloor + "[[stage]]\nrun = 0.1\ndeactivate = [\"floor\"]\n", 18, 1,
                      "[[stage]] has two actions, 'run' and 'deactivate'"));
  EXPECT_TRUE(
      failsAt(kHead + "[[stage]]\n[[stage]]\nrun = 1\n", 12, 1, "[[stage]] has no action; give exactly one of"));
  EXPECT_TRUE(
      failsAt(stage("create = { lattice = { min = [0, 0, 0], max = [1, 1, 1], spacing = 0.1 }, particles = [] }"), 13,
              75, "create has both lattice and particles"));
  EXPECT_TRUE(failsAt(stage("create = { radius = 0.01 }"), 13, 10, "create needs one of particles, lattice or random"));
  EXPECT_TRUE(failsAt(stage("source = { name = \"hopper\" }"), 13, 10, "source is missing required key 'region'"));
}

TEST(SceneErrors, SourceKeys) {
  const std::string region = "region = { min = [0.1, 0.1, 0.1], max = [0.9, 0.9, 0.9] }";
  EXPECT_TRUE(failsAt(stage("source = { " + region + ", count = 10, radius = 0.01, material = \"glass\" }"), 13, 10,
                      "source needs exactly one of rate (particles/s) or mass_rate (kg/s)"));
  EXPECT_TRUE(failsAt(stage("source = { " + region + ", rate = 10, radius = 0.01, material = \"glass\" }"), 13, 10,
                      "source needs a limit: count (particles) or mass (kg)"));
  EXPECT_TRUE(failsAt(
      stage("source = { " + region +
            ", rate = 10, count = 5, radius = { sizes = [0.01, 0.02], fractions = [1] }, material = \"glass\" }"),
      13, 138, "radius.fractions has 1 entries but radius.sizes has 2"));
  EXPECT_TRUE(failsAt(stage("source = { " + region + ", rate = 10, count = 5, radius = 0.5, material = \"glass\" }"),
                      13, 52, "not wider than the largest diameter"));
  EXPECT_TRUE(failsAt(stage("run = { until_settled = 1e-6 }"), 13, 7, "missing required key 'max_time'"));
}

TEST(SceneErrors, TomlSyntaxError) {
  EXPECT_TRUE(failsAt("[simulation]\ndt = 1e-6\ndomain = { min = [0,0,0] max = [1,1,1] }\n", 3, 26,
                      "TOML syntax error: Error while parsing inline table"));
  EXPECT_TRUE(failsAt(kHead + "[[stage]\n", 12, 9, "TOML syntax error"));
  EXPECT_TRUE(failsAt(replaced(kHead, "dt = 1e-6\n", "dt = 1e-6\ndt = 2e-6\n"), 3, 6, "cannot redefine existing"));
}

TEST(SceneErrors, NonPositiveTimeStep) {
  EXPECT_TRUE(failsAt(replaced(kHead, "dt = 1e-6", "dt = 0"), 2, 6, "dt must be > 0 s, got 0"));
  EXPECT_TRUE(failsAt(replaced(kHead, "dt = 1e-6", "dt = -1e-6"), 2, 6, "dt must be > 0 s, got -1e-6"));
}

TEST(SceneErrors, TimeStepAboveStabilityLimit) {
  const std::string scene = replaced(kHead, "dt = 1e-6", "dt = 1e-3") +
                            "[[stage]]\ncreate = { particles = [ { position = [0, 0, 0], velocity = [0, 0, -3.1], "
                            "radius = 0.01, material = \"glass\" } ] }\n";
  EXPECT_TRUE(failsAt(scene, 2, 6, "dt = 0.001 s is above the stability limit "));
  EXPECT_TRUE(failsAt(scene, 2, 6, "s (one contact: the hertz normal contact of glass–glass at 3.1 m/s (k = 2.78e7 N/m, damping ratio 0)); use dt <= "));
  EXPECT_TRUE(failsAt(scene, 2, 6, "(common practice: dt <= t_c/50 = "));
  // Every other error is reported first, even one later in the file.
  EXPECT_TRUE(failsAt(scene + "[[stage]]\nrun = -1\n", 15, 7, "run must be > 0 s"));
  // A slow, tiny-step scene passes.
  EXPECT_NO_THROW((void)parseSceneText(replaced(scene, "dt = 1e-3", "dt = 1e-7"), "scene.toml"));
}

TEST(SceneErrors, MissingContactForMaterialsThatCanTouch) {
  const std::string twoKinds = kHead + kSteel +
                               "[[contact]]\nbetween = [\"steel\", \"steel\"]\nnormal = \"hertz\"\n"
                               "[[stage]]\ncreate = { particles = [ { position = [0, 0, 0], radius = 0.01, "
                               "material = \"glass\" } ] }\n"
                               "[[stage]]\ncreate = { particles = [ { position = [0, 0, 0.5], radius = 0.01, "
                               "material = \"steel\" } ] }\n";
  EXPECT_TRUE(
      failsAt(twoKinds, 23, 10,
              "no [[contact]] between \"steel\" and \"glass\": \"steel\" particles created here can touch "
              "\"glass\" particles (created at line 21); add a [[contact]] with between = [\"steel\", \"glass\"]"));
  const std::string onWall = kHead + kSteel +
                             "[[wall]]\nname = \"floor\"\nmaterial = \"steel\"\n"
                             "vertices = [[-1, -1, 0], [1, -1, 0], [1, 1, 0]]\n"
                             "[[stage]]\ncreate = { lattice = { min = [0, 0, 0], max = [1, 1, 1], spacing = 0.1 }, "
                             "radius = 0.01, material = \"glass\" }\n";
  EXPECT_TRUE(failsAt(onWall, 22, 10, "\"glass\" particles created here can touch wall \"floor\" (material \"steel\""));
  const std::string alone =
      replaced(replaced(kHead, "\"glass\", \"glass\"", "\"steel\", \"steel\""), "[[contact]]", kSteel + "[[contact]]") +
      "[[stage]]\ncreate = { random = { min = [0, 0, 0], max = [1, 1, 1], count = 3 }, "
      "radius = 0.01, material = \"glass\" }\n";
  EXPECT_TRUE(failsAt(alone, 18, 10,
                      "no [[contact]] between \"glass\" and \"glass\": \"glass\" particles created here "
                      "can touch each other"));
}

TEST(SceneErrors, MixingLinearWithHertzFamily) {
  const std::string scene =
      kHead + kSteel + "[[contact]]\nbetween = [\"glass\", \"steel\"]\nnormal = \"linear\"\nnormal_stiffness = 1e5\n";
  EXPECT_TRUE(failsAt(scene, 19, 10,
                      "normal = \"linear\" cannot be mixed with normal = \"hertz\" (the [[contact]] at line 9): the "
                      "engine compiles one normal law family per scene"));
  // hertz and hkk are one family.
  EXPECT_NO_THROW((void)parseSceneText(
      replaced(replaced(scene, "\"linear\"", "\"hkk\""), "normal_stiffness = 1e5\n", ""), "scene.toml"));
}

TEST(SceneErrors, NegativeOutputInterval) {
  EXPECT_TRUE(
      failsAt(kHead + "[output]\nfile = \"a.h5\"\nsnapshot_every = -1\n", 14, 18, "snapshot_every must be >= 0 s"));
  EXPECT_TRUE(
      failsAt(kHead + "[output]\nfile = \"a.h5\"\nseries_every = -1e-5\n", 14, 16, "series_every must be >= 0 s"));
}

TEST(SceneErrors, ContactsEvery) {
  const std::string head = kHead + "[output]\nfile = \"a.h5\"\nsnapshot_every = 0.1\n";
  EXPECT_TRUE(failsAt(head + "contacts_every = 0.5\n", 15, 18, "contacts_every needs contacts = true"));
  EXPECT_TRUE(failsAt(head + "contacts = true\ncontacts_every = 0.25\n", 16, 18,
                      "contacts_every must be a whole multiple of snapshot_every (0.1 s): the snapshots that store "
                      "contacts, got 0.25"));
  EXPECT_TRUE(failsAt(head + "contacts = true\ncontacts_every = 0.05\n", 16, 18, "whole multiple of snapshot_every"));
  const scene::Scene scene = parseSceneText(head + "contacts = true\ncontacts_every = 0.3\n", "scene.toml");
  EXPECT_EQ(scene.output.contactsEvery, 0.3);
}

TEST(SceneErrors, NonPositiveRun) {
  EXPECT_TRUE(failsAt(stage("run = 0"), 13, 7, "run must be > 0 s"));
  EXPECT_TRUE(failsAt(stage("run = -0.5"), 13, 7, "run must be > 0 s"));
}

TEST(SceneErrors, NonPositiveRandomCount) {
  EXPECT_TRUE(failsAt(stage("create = { random = { min = [0, 0, 0], max = [1, 1, 1], count = 0 }, radius = 0.01, "
                            "material = \"glass\" }"),
                      13, 65, "random.count must be > 0, got 0"));
  EXPECT_TRUE(failsAt(stage("create = { random = { min = [0, 0, 0], max = [1, 1, 1], count = 2.5 }, radius = 0.01, "
                            "material = \"glass\" }"),
                      13, 65, "random.count must be an integer, got a float"));
}

TEST(SceneErrors, RadiusRangeMinAboveMax) {
  EXPECT_TRUE(failsAt(stage("create = { random = { min = [0, 0, 0], max = [1, 1, 1], count = 10 }, "
                            "radius = { min = 0.02, max = 0.01 }, material = \"glass\" }"),
                      13, 88, "radius.min = 0.02 m is larger than radius.max = 0.01 m"));
}

TEST(SceneErrors, NonPositiveLatticeSpacing) {
  EXPECT_TRUE(failsAt(stage("create = { lattice = { min = [0, 0, 0], max = [1, 1, 1], spacing = 0 }, radius = 0.01, "
                            "material = \"glass\" }"),
                      13, 68, "lattice.spacing must be > 0 m, got 0"));
}

TEST(SceneErrors, ContactKeysThatDoNotApply) {
  EXPECT_TRUE(
      failsAt(kHead + "normal_stiffness = 1e5\n", 12, 1, "normal_stiffness is only used by normal = \"linear\""));
  EXPECT_TRUE(failsAt(kHead + "friction = 0.3\n", 12, 1, "friction needs tangential = \"cundall\""));
  EXPECT_TRUE(failsAt(replaced(kHead, "\"hertz\"", "\"hertzz\""), 11, 10,
                      "normal must be \"hkk\", \"hertz\" or \"linear\", got \"hertzz\"; did you mean \"hertz\"?"));
  EXPECT_TRUE(failsAt(kHead + "tangential = \"coulomb\"\n", 12, 14, "tangential must be \"none\" or \"cundall\""));
}

TEST(SceneErrors, LatticeThatCannotBeBuilt) {
  EXPECT_TRUE(
      failsAt(stage("create = { lattice = { min = [0, 0, 0], max = [1, 1, 1], spacing = 0.02 }, radius = 0.011, "
                    "material = \"glass\" }"),
              13, 85, "lattice particles would overlap: 2 × (radius + jitter) = 0.022 m exceeds"));
  EXPECT_TRUE(
      failsAt(stage("create = { lattice = { min = [0, 0, 0], max = [1, 1, 0.07], spacing = 0.1 }, radius = 0.01, "
                    "material = \"glass\" }"),
              13, 71, "the lattice has no sites"));
}

TEST(SceneErrors, UnreadableFile) {
  try {
    (void)parseSceneFile("/nonexistent/scene.toml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/scene.toml: cannot open the scene file", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace silodem::scene
