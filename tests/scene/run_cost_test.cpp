// The cost model file and the time prediction of `silodem check`: the work of a timeline counted
// exactly (particles created and poured, steps) and priced as the model says.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "scene_test_support.hpp"
#include "silodem/scene/run_cost.hpp"

namespace silodem::scene {
namespace {

namespace fs = std::filesystem;

const std::string kModel = R"(measured = "by hand, for the test"
[stepping.frictionless]
base_us = 0.01
per_contact_us = 0.02
dense_contacts = 6.0
rebuild_us = 0.5
[stepping.friction]
base_us = 0.02
per_contact_us = 0.03
dense_contacts = 5.0
rebuild_us = 1.0
[stepping.friction_rolling]
base_us = 0.03
per_contact_us = 0.04
dense_contacts = 4.5
rebuild_us = 1.5
[stepping.friction_epsd]
base_us = 0.04
per_contact_us = 0.05
dense_contacts = 4.0
rebuild_us = 2.0
[ranks]
two_rank_speedup = 1.8
[fixed]
create_us = 2.0
random_create_us = 4.0
snapshot_us = 3.0
checkpoint_us = 1.0
series_row_us = 10.0
render_us = 5.0
startup_s = 0.5
)";

class RunCost : public ::testing::Test {
 protected:
  fs::path dir_ = fs::temp_directory_path() / ("silodem-run-cost-" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir_); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& text) {
    const auto path = (dir_ / "cost-model.toml").string();
    std::ofstream(path) << text;
    return path;
  }
};

TEST_F(RunCost, ReadsEveryValue) {
  const CostModel model = readCostModel(write(kModel));
  EXPECT_EQ(model.measured, "by hand, for the test");
  EXPECT_DOUBLE_EQ(model.stepping[static_cast<int>(CostKind::FrictionRolling)].perContact, 0.04);
  EXPECT_DOUBLE_EQ(model.stepping[static_cast<int>(CostKind::FrictionEpsd)].rebuild, 2.0);
  EXPECT_DOUBLE_EQ(model.twoRankSpeedup, 1.8);
  EXPECT_DOUBLE_EQ(model.speedup(1), 1.0);
  EXPECT_DOUBLE_EQ(model.speedup(2), 1.8);
  EXPECT_DOUBLE_EQ(model.speedup(8), 7.2);  // the 2-rank efficiency, kept
  EXPECT_DOUBLE_EQ(model.seriesRowMicroseconds, 10.0);
  EXPECT_DOUBLE_EQ(model.startupSeconds, 0.5);
}

TEST_F(RunCost, BadFileNamesFileLineAndKey) {
  const auto path = write(testing::replaced(kModel, "rebuild_us = 1.0", "rebuild_us = -1.0"));
  try {
    (void)readCostModel(path);
    FAIL() << "a negative rebuild cost was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path + ":11:"), std::string::npos) << what;
    EXPECT_NE(what.find("stepping.friction.rebuild_us"), std::string::npos) << what;
  }
  const auto missing = write(testing::replaced(kModel, "[stepping.friction_epsd]", "[stepping.other]"));
  try {
    (void)readCostModel(missing);
    FAIL() << "an unknown composition was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("other"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)readCostModel((dir_ / "none.toml").string()), InputError);
}

// 8 x 1 x 1 lattice (8 particles), a frictionless hertz head, no outputs.
const std::string kLatticeScene = testing::kHead + R"([[stage]]
create = { lattice = { min = [0, 0, 0], max = [0.8, 0.1, 0.1], spacing = 0.1 }, radius = 0.04, material = "glass" }
[[stage]]
run = 0.001
)";

TEST_F(RunCost, CreatedParticlesTimesStepsAtTheDenseBedsCost) {
  const CostModel model = readCostModel(write(kModel));
  const Scene scene = parseSceneText(kLatticeScene, "scene.toml");  // dt 1e-6: 1000 steps
  const RunPrediction one = predictRun(scene, model, 1, 0.01);
  EXPECT_EQ(one.steps, 1000);
  EXPECT_DOUBLE_EQ(one.particleSteps, 8.0 * 1000);
  EXPECT_DOUBLE_EQ(one.contacts, 6.0);  // frictionless
  EXPECT_NEAR(one.stepping, 8000 * (0.01 + 0.02 * 6.0) * 1e-6, 1e-15);
  EXPECT_NEAR(one.creation, 8 * 2.0e-6, 1e-15);
  EXPECT_DOUBLE_EQ(one.output, 0.0);  // no output file
  EXPECT_DOUBLE_EQ(one.startup, 0.5);
  EXPECT_FALSE(one.upperBound);
  const RunPrediction two = predictRun(scene, model, 2, 0.01);
  EXPECT_NEAR(two.stepping, one.stepping / 1.8, 1e-15);
  EXPECT_NEAR(two.total(), two.stepping + one.creation + 0.5, 1e-12);
}

// A source of 1000 particles at 10^5 /s (0.01 s to pour) dropped from a 0.2 m tall region, a run of
// 0.02 s (20,000 steps), then a run until settled for at most 0.01 s; snapshots every 0.01 s.
TEST_F(RunCost, PouringGrowsLinearlyAndItsFallingParticlesRebuild) {
  const CostModel model = readCostModel(write(kModel));
  const std::string text = testing::replaced(testing::kHead, "dt = 1e-6", "dt = 1e-6\ngravity = [0, 0, -10]") +
                           R"([output]
file = "out.h5"
snapshot_every = 0.01
[[stage]]
source = { name = "top", region = { min = [-0.5, -0.5, 0.5], max = [0.5, 0.5, 0.7] }, rate = 1e5, count = 1000, radius = 0.01, material = "glass" }
[[stage]]
run = 0.02
[[stage]]
run = { until_settled = 1e-9, max_time = 0.01 }
)";
  const Scene scene = parseSceneText(text, "scene.toml");
  const double skin = 0.002;
  const RunPrediction p = predictRun(scene, model, 1, skin);
  EXPECT_EQ(p.steps, 30000);
  // 0.5 x 1000 over the 10,000 pouring steps, then 1000 for 20,000 steps.
  EXPECT_NEAR(p.particleSteps, 0.5 * 1000 * 10000 + 1000.0 * 20000, 1e-6);
  EXPECT_TRUE(p.upperBound);
  // Arriving at sqrt(2 g h) = 2 m/s, each moves the skin (2 mm) in 1 ms: 10 rebuilds over the pour, each
  // of the half-poured 500 particles on average.
  EXPECT_NEAR(p.pourRebuilds, 10.0, 1e-9);
  const double stepping = p.particleSteps * (0.01 + 0.02 * 6.0) * 1e-6 + 10 * 500 * 0.5e-6;
  EXPECT_NEAR(p.stepping, stepping, 1e-12);
  // 4 snapshots (t = 0, 0.01, 0.02, 0.03) and the checkpoint at the end, of the mean particle count.
  const double mean = p.particleSteps / 30000;
  EXPECT_NEAR(p.output, 4 * mean * 3.0e-6 + 1 * mean * 1.0e-6, 1e-12);
}

}  // namespace
}  // namespace silodem::scene
