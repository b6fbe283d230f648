// Parsing valid scenes: values, defaults, name resolution and source locations.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "scene/scene_test_support.hpp"
#include "silodem/scene/parse.hpp"

namespace silodem::scene {
namespace {

const std::string kFull = R"(# every section and every stage form
[simulation]
dt = 1.0e-6
gravity = [0, 0, -9.81]
domain = { min = [-0.1, -0.1, -0.1], max = [0.1, 0.1, 0.2] }
seed = 42
skin = 0.002

[output]
file = "run.h5"
snapshot_every = 1.0e-3
series_every = 1e-5

[[material]]
name = "glass"
density = 2800.0
youngs_modulus = 4.8e10
poisson_ratio = 0.2

[[material]]
name = "steel"
density = 7800
youngs_modulus = 2.1e11
poisson_ratio = 0.3

[[contact]]
between = ["steel", "glass"]
normal = "hkk"
normal_damping = 0.5
tangential = "cundall"
tangential_stiffness = 1.0e5
tangential_damping = 0.1
friction = 0.35

[[contact]]
between = ["glass", "glass"]
normal = "hertz"

[[wall]]
name = "floor"
material = "steel"
vertices = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]]

[[wall]]
name = "lid"
material = "steel"
vertices = [[-0.1, -0.1, 0.15], [-0.1, 0.1, 0.15], [0.1, 0.1, 0.15]]
active = false

[[stage]]
create = { particles = [
  { position = [0.0, 0.0, 0.05], velocity = [0.0, 0.0, -1.0], angular_velocity = [0, 1, 0],
    radius = 0.01, material = "glass" },
  { position = [0.02, 0, 0.05], radius = 0.005, material = "glass" },
] }

[[stage]]
create = { lattice = { min = [-0.05, -0.05, 0.06], max = [0.05, 0.05, 0.1], spacing = 0.01 }, radius = 0.004,
           material = "glass", velocity = [0, 0, -0.5], velocity_spread = 0.1, jitter = 0.0005 }

[[stage]]
create = { random = { min = [-0.05, -0.05, 0.1], max = [0.05, 0.05, 0.14], count = 200 },
           radius = { min = 0.002, max = 0.003 }, material = "glass", velocity = [0.1, 0, 0] }

[[stage]]
create = { random = { min = [-0.05, -0.05, 0.1], max = [0.05, 0.05, 0.14], count = 5 }, radius = 0.003,
           material = "glass" }

[[stage]]
run = 0.01

[[stage]]
activate = ["lid"]

[[stage]]
deactivate = ["floor", "lid"]

[[stage]]
remove = { region = { min = [-0.1, -0.1, 0.1], max = [0.1, 0.1, 0.2] } }

[[stage]]
run = 1
)";

TEST(SceneParse, FullSceneValues) {
  const Scene s = parseSceneText(kFull, "scene.toml");
  EXPECT_EQ(s.path, "scene.toml");

  EXPECT_DOUBLE_EQ(s.simulation.dt, 1e-6);
  EXPECT_EQ(s.simulation.gravity, Vec3(0, 0, -9.81));
  EXPECT_EQ(s.simulation.domain.min, Vec3(-0.1, -0.1, -0.1));
  EXPECT_EQ(s.simulation.domain.max, Vec3(0.1, 0.1, 0.2));
  EXPECT_EQ(s.simulation.seed, 42u);
  EXPECT_DOUBLE_EQ(s.simulation.skin, 0.002);
  EXPECT_EQ(s.simulation.where.line, 2);
  EXPECT_EQ(s.simulation.where.column, 1);
  EXPECT_EQ(s.simulation.where.file, "scene.toml");

  EXPECT_EQ(s.output.file, "run.h5");
  EXPECT_DOUBLE_EQ(s.output.snapshotEvery, 1e-3);
  EXPECT_DOUBLE_EQ(s.output.seriesEvery, 1e-5);
  EXPECT_EQ(s.output.where.line, 9);

  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "glass");
  EXPECT_DOUBLE_EQ(s.materials[0].density, 2800);
  EXPECT_DOUBLE_EQ(s.materials[0].youngsModulus, 4.8e10);
  EXPECT_DOUBLE_EQ(s.materials[0].poissonRatio, 0.2);
  EXPECT_EQ(s.materials[0].where.line, 14);
  EXPECT_EQ(s.materials[1].name, "steel");
  EXPECT_DOUBLE_EQ(s.materials[1].density, 7800);  // an integer where a float is expected
  EXPECT_EQ(s.materials[1].where.line, 20);

  ASSERT_EQ(s.contacts.size(), 2u);
  const Contact& gs = s.contacts[0];
  EXPECT_EQ(gs.materialA, 1);
  EXPECT_EQ(gs.materialB, 0);
  EXPECT_EQ(gs.normal, NormalLaw::Hkk);
  EXPECT_DOUBLE_EQ(gs.normalDamping, 0.5);
  EXPECT_EQ(gs.tangential, TangentialLaw::Cundall);
  EXPECT_DOUBLE_EQ(gs.tangentialStiffness, 1e5);
  EXPECT_DOUBLE_EQ(gs.tangentialDamping, 0.1);
  EXPECT_DOUBLE_EQ(gs.friction, 0.35);
  EXPECT_EQ(gs.where.line, 26);
  const Contact& gg = s.contacts[1];
  EXPECT_EQ(gg.normal, NormalLaw::Hertz);
  EXPECT_DOUBLE_EQ(gg.normalDamping, 0.0);
  EXPECT_EQ(gg.tangential, TangentialLaw::None);
  EXPECT_EQ(s.contactBetween(0, 1), &s.contacts[0]);
  EXPECT_EQ(s.contactBetween(0, 0), &s.contacts[1]);
  EXPECT_EQ(s.contactBetween(1, 1), nullptr);

  ASSERT_EQ(s.walls.size(), 2u);
  EXPECT_EQ(s.walls[0].name, "floor");
  EXPECT_EQ(s.walls[0].material, 1);
  ASSERT_EQ(s.walls[0].vertices.size(), 4u);
  EXPECT_EQ(s.walls[0].vertices[2], Vec3(0.1, 0.1, 0.0));
  EXPECT_TRUE(s.walls[0].active);
  EXPECT_EQ(s.walls[0].where.line, 39);
  EXPECT_EQ(s.walls[1].vertices.size(), 3u);
  EXPECT_FALSE(s.walls[1].active);

  ASSERT_EQ(s.stages.size(), 9u);
  // Stage::where is the action's value.
  EXPECT_EQ(s.stages[0].where.line, 51);
  EXPECT_EQ(s.stages[0].where.column, 10);
  const auto& list = std::get<std::vector<ParticleInit>>(std::get<CreateAction>(s.stages[0].action).what);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].position, Vec3(0, 0, 0.05));
  EXPECT_EQ(list[0].velocity, Vec3(0, 0, -1));
  EXPECT_EQ(list[0].angularVelocity, Vec3(0, 1, 0));
  EXPECT_DOUBLE_EQ(list[0].radius, 0.01);
  EXPECT_EQ(list[0].material, 0);
  EXPECT_EQ(list[0].where.line, 52);
  EXPECT_EQ(list[0].where.column, 3);
  EXPECT_EQ(list[1].velocity, Vec3::Zero());
  EXPECT_EQ(list[1].angularVelocity, Vec3::Zero());
  EXPECT_DOUBLE_EQ(list[1].radius, 0.005);

  const auto& lattice = std::get<LatticeFill>(std::get<CreateAction>(s.stages[1].action).what);
  EXPECT_EQ(lattice.box.min, Vec3(-0.05, -0.05, 0.06));
  EXPECT_EQ(lattice.box.max, Vec3(0.05, 0.05, 0.1));
  EXPECT_DOUBLE_EQ(lattice.spacing, 0.01);
  EXPECT_DOUBLE_EQ(lattice.radius, 0.004);
  EXPECT_EQ(lattice.material, 0);
  EXPECT_EQ(lattice.velocity, Vec3(0, 0, -0.5));
  EXPECT_DOUBLE_EQ(lattice.velocitySpread, 0.1);
  EXPECT_DOUBLE_EQ(lattice.jitter, 0.0005);
  EXPECT_EQ(lattice.where.line, 58);
  EXPECT_EQ(lattice.where.column, 10);

  const auto& random = std::get<RandomFill>(std::get<CreateAction>(s.stages[2].action).what);
  EXPECT_EQ(random.count, 200);
  EXPECT_DOUBLE_EQ(random.radiusMin, 0.002);
  EXPECT_DOUBLE_EQ(random.radiusMax, 0.003);
  EXPECT_EQ(random.velocity, Vec3(0.1, 0, 0));
  const auto& random2 = std::get<RandomFill>(std::get<CreateAction>(s.stages[3].action).what);
  EXPECT_DOUBLE_EQ(random2.radiusMin, 0.003);
  EXPECT_DOUBLE_EQ(random2.radiusMax, 0.003);
  EXPECT_EQ(random2.velocity, Vec3::Zero());

  EXPECT_DOUBLE_EQ(std::get<RunAction>(s.stages[4].action).duration, 0.01);
  EXPECT_EQ(s.stages[4].where.line, 70);
  EXPECT_EQ(s.stages[4].where.column, 7);
  const auto& on = std::get<SwitchWallsAction>(s.stages[5].action);
  EXPECT_TRUE(on.activate);
  EXPECT_EQ(on.walls, std::vector<int>{1});
  const auto& off = std::get<SwitchWallsAction>(s.stages[6].action);
  EXPECT_FALSE(off.activate);
  EXPECT_EQ(off.walls, (std::vector<int>{0, 1}));
  const auto& remove = std::get<RemoveAction>(s.stages[7].action);
  EXPECT_EQ(remove.region.min, Vec3(-0.1, -0.1, 0.1));
  EXPECT_EQ(remove.region.max, Vec3(0.1, 0.1, 0.2));
  EXPECT_DOUBLE_EQ(std::get<RunAction>(s.stages[8].action).duration, 1.0);  // integer seconds
}

// The example scene of the interface contract (INTERFACES.md), verbatim: it must parse unchanged,
// including its multi-line inline particle table.
const std::string kInterfacesExample = R"([simulation]
dt = 1.0e-6                          # s, fixed step
gravity = [0.0, 0.0, -9.81]          # m/s², default [0, 0, 0]
domain = { min = [-0.1, -0.1, -0.1], max = [0.1, 0.1, 0.1] }   # m; particles leaving it are removed
seed = 1                             # default 1

[output]
file = "run.h5"
snapshot_every = 1.0e-3              # s of simulated time; also at t = 0 and at the end
series_every = 1.0e-5                # s of simulated time; also at t = 0 and at the end

[[material]]
name = "glass"
density = 2800.0                     # kg/m³
youngs_modulus = 4.8e10              # Pa
poisson_ratio = 0.2

[[material]]
name = "steel"                       # walls have a material too
density = 7800.0
youngs_modulus = 2.1e11
poisson_ratio = 0.3

[[contact]]                          # one per pair of materials that can touch
between = ["glass", "steel"]         # order does not matter; ["glass", "glass"] for particle pairs
normal = "hkk"                       # "hkk" | "hertz" | "linear"
normal_damping = 0.0                 # hkk: γn in F = kn ξ^1.5 + γn ξ^0.5 ξ̇  [kg m^-1/2 s^-1]
                                     # linear: γn in F = kn ξ + γn ξ̇ [kg/s]
# normal_stiffness = 1.0e5           # linear only [N/m]; hertz and hkk take kn = 4/3 E* √R*
tangential = "cundall"               # "none" | "cundall"
tangential_stiffness = 1.0e5         # kt [N/m]
tangential_damping = 0.0             # γt [kg/s]
friction = 0.35                      # Coulomb μ

[[wall]]
name = "floor"
material = "steel"
vertices = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]]
                                     # 3 or 4 vertices, planar and convex; the active side is
                                     # where the right-hand-rule normal of this order points
active = true                        # default true

[[stage]]                            # the timeline: stages run in order, one action each
create = { particles = [
  { position = [0.0, 0.0, 0.05], velocity = [0.0, 0.0, -1.0], angular_velocity = [0.0, 0.0, 0.0],
    radius = 0.01, material = "glass" },
] }

[[stage]]
run = 0.01                           # advance simulated time by this many seconds

[[stage]]
deactivate = ["floor"]               # and: activate = ["..."]

[[stage]]
run = 0.01
)";

TEST(SceneParse, InterfacesExampleParsesUnchanged) {
  const Scene s = parseSceneText(kInterfacesExample, "scene.toml");
  EXPECT_DOUBLE_EQ(s.simulation.dt, 1e-6);
  ASSERT_EQ(s.materials.size(), 2u);
  ASSERT_EQ(s.contacts.size(), 1u);
  EXPECT_EQ(s.contacts[0].normal, NormalLaw::Hkk);
  EXPECT_EQ(s.contacts[0].tangential, TangentialLaw::Cundall);
  EXPECT_DOUBLE_EQ(s.contacts[0].friction, 0.35);
  ASSERT_EQ(s.walls.size(), 1u);
  EXPECT_EQ(s.walls[0].material, 1);
  ASSERT_EQ(s.stages.size(), 4u);
  const auto& list = std::get<std::vector<ParticleInit>>(std::get<CreateAction>(s.stages[0].action).what);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].velocity, Vec3(0, 0, -1));
  EXPECT_FALSE(std::get<SwitchWallsAction>(s.stages[2].action).activate);
  // One glass particle cannot touch another, so no glass-glass contact is needed; a second one needs it.
  const std::string two = kInterfacesExample.substr(0, kInterfacesExample.find("] }")) +
                          "  { position = [0.0, 0.0, 0.08], radius = 0.01, material = \"glass\" },\n" +
                          kInterfacesExample.substr(kInterfacesExample.find("] }"));
  EXPECT_THROW((void)parseSceneText(two, "scene.toml"), InputError);
}

TEST(SceneParse, Defaults) {
  const Scene s = parseSceneText(testing::kHead, "scene.toml");
  EXPECT_EQ(s.simulation.gravity, Vec3::Zero());
  EXPECT_EQ(s.simulation.seed, 1u);
  EXPECT_LT(s.simulation.skin, 0);  // engine default
  EXPECT_TRUE(s.output.file.empty());
  EXPECT_DOUBLE_EQ(s.output.snapshotEvery, 0);
  EXPECT_DOUBLE_EQ(s.output.seriesEvery, 0);
  ASSERT_EQ(s.contacts.size(), 1u);
  EXPECT_EQ(s.contacts[0].tangential, TangentialLaw::None);
  EXPECT_DOUBLE_EQ(s.contacts[0].normalDamping, 0);
  EXPECT_TRUE(s.stages.empty());
}

TEST(SceneParse, IntegersAcceptedWhereFloatsAreExpected) {
  const Scene s = parseSceneText(R"([simulation]
dt = 1
gravity = [0, 0, -9]
domain = { min = [-1, -1, -1], max = [1, 1, 1] }
skin = 0
)",
                                 "scene.toml");
  EXPECT_DOUBLE_EQ(s.simulation.dt, 1.0);
  EXPECT_EQ(s.simulation.gravity, Vec3(0, 0, -9));
  EXPECT_DOUBLE_EQ(s.simulation.skin, 0.0);
}

TEST(SceneParse, ArraysOfInlineTablesAndSubTablesAreEquivalent) {
  const Scene s =
      parseSceneText(R"(material = [ { name = "a", density = 1000, youngs_modulus = 1e7, poisson_ratio = 0.3 },
             { name = "b", density = 2000, youngs_modulus = 1e8, poisson_ratio = -0.1 } ]
[simulation]
dt = 1e-6
[simulation.domain]
min = [-1, -1, -1]
max = [1, 1, 1]
[[contact]]
between = ["a", "b"]
normal = "linear"
normal_stiffness = 1000
[[stage]]
[stage.remove.region]
min = [0, 0, 0]
max = [1, 1, 1]
)",
                     "scene.toml");
  EXPECT_EQ(s.simulation.domain.max, Vec3(1, 1, 1));
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_DOUBLE_EQ(s.materials[1].poissonRatio, -0.1);
  EXPECT_EQ(s.contacts[0].normal, NormalLaw::Linear);
  EXPECT_DOUBLE_EQ(s.contacts[0].normalStiffness, 1000);
  ASSERT_EQ(s.stages.size(), 1u);
  EXPECT_EQ(std::get<RemoveAction>(s.stages[0].action).region.max, Vec3(1, 1, 1));
}

TEST(SceneParse, PlanarQuadWithinToleranceIsAccepted) {
  const Scene s = parseSceneText(testing::kHead + R"([[wall]]
name = "tilted"
material = "glass"
vertices = [[0, 0, 0], [1, 0, 1], [1, 1, 1], [0, 1, 1e-12]]
)",
                                 "scene.toml");
  EXPECT_EQ(s.walls.size(), 1u);
}

TEST(SceneParse, ReadsAFile) {
  const std::string path = ::testing::TempDir() + "silodem_scene_test.toml";
  {
    std::ofstream out(path);
    out << testing::kHead;
  }
  const Scene s = parseSceneFile(path);
  EXPECT_EQ(s.path, path);
  EXPECT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.simulation.where.file, path);
  std::remove(path.c_str());
}

// Every TOML example in the scene format reference (docs/scene-format.md) parses, after a head that defines what it
// names.
TEST(SceneParse, DocumentationExamplesParse) {
  std::ifstream in(std::string(SILODEM_SOURCE_DIR) + "/docs/scene-format.md");
  ASSERT_TRUE(in) << "docs/scene-format.md not found";
  const std::string head = R"([simulation]
dt = 1e-7
gravity = [0, 0, -9.81]
domain = { min = [-0.1, -0.1, -0.1], max = [0.1, 0.1, 0.2] }
[[material]]
name = "glass"
density = 2800
youngs_modulus = 4.8e10
poisson_ratio = 0.2
[[contact]]
between = ["glass", "glass"]
normal = "hkk"
[[wall]]
name = "floor"
material = "glass"
vertices = [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
[[wall]]
name = "lid"
material = "glass"
vertices = [[-0.1, -0.1, 0.15], [-0.1, 0.1, 0.15], [0.1, 0.1, 0.15]]
[[wall]]
name = "paddle_a"
material = "glass"
vertices = [[-0.02, 0, 0.01], [0.02, 0, 0.01], [0.02, 0, 0.03], [-0.02, 0, 0.03]]
[[wall]]
name = "paddle_b"
material = "glass"
vertices = [[-0.02, 0, 0.01], [-0.02, 0, 0.03], [0.02, 0, 0.03], [0.02, 0, 0.01]]
[[wall]]
name = "outlet"
material = "glass"
vertices = [[-0.02, -0.02, 0], [0.02, -0.02, 0], [0.02, 0.02, 0], [-0.02, 0.02, 0]]
active = false
)";
  int examples = 0;
  std::string line, block;
  bool inBlock = false;
  while (std::getline(in, line)) {
    if (!inBlock && line == "```toml") {
      inBlock = true;
      block.clear();
    } else if (inBlock && line == "```") {
      inBlock = false;
      ++examples;
      EXPECT_NO_THROW((void)parseSceneText(head + block, "scene.toml")) << block;
    } else if (inBlock) {
      block += line + "\n";
    }
  }
  EXPECT_EQ(examples, 8);  // one per stage action and create form, the motions and the sensor
}

TEST(SceneParse, ErrorCarriesItsLocation) {
  try {
    (void)parseSceneText(testing::kHead + "[[stage]]\nrun = \"long\"\n", "scene.toml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "scene.toml");
    EXPECT_EQ(e.where().line, 13);
    EXPECT_EQ(e.where().column, 7);
    EXPECT_STREQ(e.what(),
                 "scene.toml:13:7: run must be a time in s or a table { until_settled = J per particle, max_time = s "
                 "}, got a string");
  }
}

}  // namespace
}  // namespace silodem::scene
