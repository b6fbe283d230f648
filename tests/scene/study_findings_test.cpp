// The shipped studies' findings as check reads them: the file, the nearest setting, the wording of an
// error against its noise.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "silodem/core/error.hpp"
#include "silodem/scene/study_findings.hpp"

namespace silodem::scene {
namespace {

namespace fs = std::filesystem;

const std::string kFindings = R"([timestep_bed]
scene = "jobs/studies/silo-bed.toml"
seeds = 10

[[timestep_bed.setting]]
label = "t_c/5"
dt_over_tc = 0.2
reference = false
wall_pressure = { error = 0.05, noise = 0.1 }
bulk_density = { error = 0.02, noise = 0.005 }

[[timestep_bed.setting]]
label = "t_c/50"
dt_over_tc = 0.02
reference = false
wall_pressure = { error = 0.01, noise = 0.1 }
bulk_density = { error = nan, noise = nan }

[[timestep_bed.setting]]
label = "t_c/200"
dt_over_tc = 0.005
reference = true

[softening]
scene = "jobs/studies/silo-bed.toml"
seeds = 10

[[softening.setting]]
label = "E"
softening = 1.0
reference = true

[[softening.setting]]
label = "E/10"
softening = 10.0
reference = false
wall_pressure = { error = 0.5, noise = 0.2 }
)";

class Findings : public ::testing::Test {
 protected:
  fs::path file_ = fs::temp_directory_path() / ("silodem-findings-" + std::to_string(::getpid()) + ".toml");
  void TearDown() override { fs::remove(file_); }
  StudyFindings read(const std::string& text) {
    std::ofstream(file_) << text;
    return readStudyFindings(file_.string());
  }
};

TEST_F(Findings, NearestSettingOnALogScaleWithinTheStudiedRange) {
  const StudyFindings f = read(kFindings);
  ASSERT_TRUE(f.timestep && f.softening);
  EXPECT_EQ(f.timestep->seeds, 10);
  EXPECT_EQ(f.timestep->nearest(1.0 / 7)->label, "t_c/5");    // log(5/7) nearer than log(50/7)
  EXPECT_EQ(f.timestep->nearest(1.0 / 20)->label, "t_c/50");  // |log(50/20)| < |log(5/20)|
  EXPECT_TRUE(f.timestep->nearest(1.0 / 300)->reference);
  EXPECT_EQ(f.timestep->nearest(0.5), nullptr) << "beyond twice the coarsest step studied";
  EXPECT_EQ(f.timestep->nearest(1e-3), nullptr) << "below half the finest";
  const auto& coarse = f.timestep->settings[0];
  ASSERT_EQ(coarse.errors.size(), 2u);
  EXPECT_EQ(coarse.errors[0].first, "bulk_density");  // alphabetical
  EXPECT_EQ(coarse.errors[1].first, "wall_pressure");
  EXPECT_EQ(describe(coarse.errors[1].second), "within the packing noise (±10 %)");
  EXPECT_EQ(describe(coarse.errors[0].second), "2 % ± 0.5 %");
  EXPECT_EQ(describe(f.timestep->settings[1].errors[0].second), "not measured");
  EXPECT_EQ(describe(f.softening->settings[1].errors[0].second), "50 % ± 20 %");
}

TEST_F(Findings, BadFileNamesTheKey) {
  std::string text = kFindings;
  text.replace(text.find("dt_over_tc = 0.02"), 17, "dt_over_tc = -0.02");
  try {
    (void)read(text);
    FAIL() << "a negative dt / t_c was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file_.string() + ":14:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("timestep_bed.setting[1].dt_over_tc"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace silodem::scene
