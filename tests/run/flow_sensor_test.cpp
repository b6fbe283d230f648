// Flow sensors ([[sensor]]) end to end: spheres falling through sensor planes, read back from the output
// file. A sensor counts each crossing once, by particle, with the particle's mass, its velocity and its
// place across the opening; one crossing back counts against.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "silodem/run/simulation.hpp"
#include "support/read_output.hpp"
#include "support/run_to_file.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

namespace fs = std::filesystem;
using testing::Dataset;
using testing::readDoubles;

constexpr double g = 9.81;

scene::FlowSensor sensor(const std::string& name, std::vector<Vec3> vertices, int bins) {
  scene::FlowSensor s;
  s.name = name;
  s.vertices = std::move(vertices);
  s.profileBins = bins;
  return s;
}

// A 4 x 4 grid of spheres (radius 2 mm, x and y in -0.06, -0.02, 0.02, 0.06) falls from z = 0.1 through
// two sensors at z = 0 facing up: "all" (the square |x|, |y| <= 0.09) and "half" (0 <= x <= 0.09, two
// profile bins along x), and leaves the domain at z = -0.1. One more sphere starts below the plane at
// (-0.08, 0.08, -0.02) thrown up at 1 m/s: it crosses "all" upwards, falls back and crosses again.
// Without walls nothing else touches them. At the end (0.24 s) the grid has left the domain and the
// thrown sphere is still falling below the plane (at z = -0.06). Checks: "all" counts 17 crossings down
// and 1 up, and its net mass since the start is the removed mass, bit for bit (both exact sums of the
// same masses);
// "half" counts the 8 spheres of x > 0, 4 in each profile bin, crossing at sqrt(2 g 0.1) (within 1e-3:
// the half-step velocity at the crossing step).
TEST(FlowSensor, CountsEachCrossingOnceWithItsMassAndSpeed) {
  const double R = 0.002;
  auto s = testing::emptyScene(1e-5, Vec3(-0.1, -0.1, -0.1), Vec3(0.1, 0.1, 0.2), Vec3(0, 0, -g));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  testing::addContact(s, m, m, scene::NormalLaw::Hkk, 0.0);
  std::vector<scene::ParticleInit> ps;
  for (double x : {-0.06, -0.02, 0.02, 0.06})
    for (double y : {-0.06, -0.02, 0.02, 0.06}) ps.push_back(testing::particle(Vec3(x, y, 0.1), Vec3::Zero(), R, m));
  ps.push_back(testing::particle(Vec3(-0.08, 0.08, -0.02), Vec3(0, 0, 1.0), R, m));
  testing::addParticles(s, ps);
  s.sensors.push_back(sensor("all", {{-0.09, -0.09, 0}, {0.09, -0.09, 0}, {0.09, 0.09, 0}, {-0.09, 0.09, 0}}, 3));
  s.sensors.push_back(sensor("half", {{0, -0.09, 0}, {0.09, -0.09, 0}, {0.09, 0.09, 0}, {0, 0.09, 0}}, 2));
  scene::RunAction run;
  run.duration = 0.24;
  scene::Stage stage;
  stage.action = run;
  s.stages.push_back(stage);
  s.output.seriesEvery = 0.01;

  const std::string path = testing::runToFile(std::move(s), "silodem_flow_sensor");
  const fs::path dir = fs::path(path).parent_path();
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const Dataset removedMass = readDoubles(file, "/series/removed_mass"), removedCount = readDoubles(file, "/series/removed_count");
  const Dataset mass = readDoubles(file, "/series/sensor_mass"), total = readDoubles(file, "/series/sensor_total_mass");
  const Dataset crossings = readDoubles(file, "/series/sensor_crossings"), velocity = readDoubles(file, "/series/sensor_velocity");
  const Dataset profileMass = readDoubles(file, "/series/sensor_profile_mass");
  const Dataset profileSpeed = readDoubles(file, "/series/sensor_profile_speed");
  const Dataset edges = readDoubles(file, "/sensors/profile_edges");
  H5Fclose(file);
  fs::remove_all(dir);

  const std::size_t rows = removedMass.values.size(), last = rows - 1;
  ASSERT_EQ(total.dims, (std::vector<hsize_t>{rows, 2}));
  ASSERT_EQ(profileMass.dims, (std::vector<hsize_t>{rows, 2, 3}));
  EXPECT_EQ(removedCount.values[last], 16.0) << "the grid has left the domain";
  EXPECT_EQ(total.values[2 * last], removedMass.values[last]) << "the net mass through \"all\", bit for bit";
  const double sphere = 2500 * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  // Each mass is formed from 1/ρ and 1/r (a few roundings), then eight are summed: 1e-14 of one.
  EXPECT_NEAR(total.values[2 * last + 1], 8 * sphere, 1e-14 * sphere);
  double forward[2] = {0, 0}, back[2] = {0, 0}, net = 0, bins[2] = {0, 0};
  int speedRows = 0;
  const double speed = std::sqrt(2 * g * 0.1);
  for (std::size_t k = 0; k < rows; ++k) {
    for (int q = 0; q < 2; ++q) {
      forward[q] += crossings.values[(k * 2 + q) * 2];
      back[q] += crossings.values[(k * 2 + q) * 2 + 1];
    }
    net += mass.values[k * 2];
    for (int b = 0; b < 2; ++b) bins[b] += profileMass.values[(k * 2 + 1) * 3 + b];
    EXPECT_TRUE(std::isnan(profileMass.values[(k * 2 + 1) * 3 + 2])) << "\"half\" has 2 bins: the third is padding";
    if (crossings.values[(k * 2 + 1) * 2] > 0) {
      ++speedRows;
      EXPECT_NEAR(velocity.values[(k * 2 + 1) * 3 + 2] / -speed, 1.0, 1e-3) << "row " << k;
      for (int b = 0; b < 2; ++b) EXPECT_NEAR(profileSpeed.values[(k * 2 + 1) * 3 + b] / speed, 1.0, 1e-3) << "row " << k;
    }
  }
  EXPECT_EQ(forward[0], 17);
  EXPECT_EQ(back[0], 1);
  EXPECT_EQ(forward[1], 8);
  EXPECT_EQ(back[1], 0);
  EXPECT_NEAR(net, removedMass.values[last], 1e-15 * removedMass.values[last]) << "the rows' masses add up to the total";
  EXPECT_NEAR(bins[0], 4 * sphere, 1e-15 * sphere);
  EXPECT_NEAR(bins[1], 4 * sphere, 1e-15 * sphere);
  EXPECT_EQ(speedRows, 1) << "the grid crosses in one step";
  EXPECT_NEAR(edges.values[4 + 1], 0.045, 1e-15) << "the middle edge of \"half\"'s profile";
}

}  // namespace
}  // namespace silodem
