// [output.wall_stress] end to end: runs write their output file, the test reads /series/wall_pressure
// and friends back and checks them against closed forms — a bed at rest carries its weight on the
// floor, and over any window a bouncing sphere's mean floor force is its weight plus its momentum
// change over the window.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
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
using testing::readAttribute;
using testing::readDoubles;

// ---- reading the output file -----------------------------------------------------------------------

// The whole run, its output file read back.
struct Output {
  Dataset time, pressure, shear, normalForce, siloPressure, area, edges, meanPressure, lastSnapshotPressure;
  std::vector<Dataset> velocity;  // per snapshot
  double window = 0;
  std::size_t walls = 0, bins = 0;
  std::size_t rows() const { return time.values.size(); }
  double p(std::size_t row, std::size_t wall, std::size_t bin) const {
    return pressure.values[(row * walls + wall) * bins + bin];
  }
  double a(std::size_t wall, std::size_t bin) const { return area.values[wall * bins + bin]; }
};

Output runAndRead(scene::Scene s, const std::string& name) {
  const std::string path = testing::runToFile(std::move(s), "silodem_wall_stress_" + name);
  const fs::path dir = fs::path(path).parent_path();
  Output out;
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(file, 0);
  if (file < 0) return out;
  out.time = readDoubles(file, "/series/time");
  out.pressure = readDoubles(file, "/series/wall_pressure");
  out.shear = readDoubles(file, "/series/wall_shear");
  out.normalForce = readDoubles(file, "/series/wall_normal_force");
  out.siloPressure = readDoubles(file, "/series/silo_wall_pressure");
  out.meanPressure = readDoubles(file, "/series/wall_mean_pressure");
  out.area = readDoubles(file, "/wall_stress/wall_area");
  out.edges = readDoubles(file, "/wall_stress/bin_edges");
  out.window = readAttribute(file, "/wall_stress", "window");
  for (std::size_t k = 0;; ++k) {
    char group[32];
    std::snprintf(group, sizeof group, "/snapshots/%06zu", k);
    if (H5Lexists(file, group, H5P_DEFAULT) <= 0) break;
    out.velocity.push_back(readDoubles(file, std::string(group) + "/velocity"));
    out.lastSnapshotPressure = readDoubles(file, std::string(group) + "/wall_mean_pressure");
  }
  H5Fclose(file);
  fs::remove_all(dir);
  if (out.pressure.dims.size() == 3) {
    out.walls = out.pressure.dims[1];
    out.bins = out.pressure.dims[2];
  }
  return out;
}

void addStage(scene::Scene& s, decltype(scene::Stage::action) action) {
  scene::Stage stage;
  stage.action = std::move(action);
  s.stages.push_back(std::move(stage));
}

scene::RunAction runFor(double seconds) {
  scene::RunAction r;
  r.duration = seconds;
  return r;
}

constexpr double g = 9.81;

// A linear, frictionless contact (kn = 1000 N/m) with damping `ratio` of critical for a pair of
// 2 mm spheres of density 2500.
int material(scene::Scene& s, double ratio) {
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  const double mass = 2500 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.002, 3);
  auto& c = testing::addContact(s, m, m, scene::NormalLaw::Linear, 2 * ratio * std::sqrt(1000.0 * mass / 2));
  c.normalStiffness = 1000.0;
  return m;
}

// A bed of three layers (6 x 6 spheres of radius 2 mm filling the floor, 5 x 5 in the hollows, 6 x 6)
// in a closed box 24 x 24 x 40 mm, frictionless, settling for 0.4 s; four bins over the box height
// (the default z range, the walls' extent), a window of five series intervals (0.05 s), the profile
// over the four side walls.
TEST(WallStress, BedAtRestCarriesItsWeightOnTheFloor) {
  const double R = 0.002, L = 12 * R, H = 0.04;
  auto s =
      testing::emptyScene(1e-5, Vec3(-0.001, -0.001, -0.001), Vec3(L + 0.001, L + 0.001, H + 0.001), Vec3(0, 0, -g));
  const int m = material(s, 0.5);
  testing::addBox(s, m, Vec3(0, 0, 0), Vec3(L, L, H));  // walls x0, x1, y0, y1, z0 (floor), z1 (lid)
  std::vector<scene::ParticleInit> ps;
  for (int layer = 0; layer < 3; ++layer) {
    const int n = layer % 2 == 0 ? 6 : 5;
    const double offset = layer % 2 == 0 ? R : 2 * R;
    const double z = R + layer * (std::sqrt(2.0) * R + 0.1 * R);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        ps.push_back(testing::particle(Vec3(offset + 2 * R * i, offset + 2 * R * j, z), Vec3::Zero(), R, m));
  }
  const double weight = static_cast<double>(ps.size()) * 2500 * 4.0 / 3.0 * std::numbers::pi * R * R * R * g;
  testing::addParticles(s, ps);
  addStage(s, runFor(0.4));
  s.output.seriesEvery = 0.01;
  s.output.wallStress.bins = 4;
  s.output.wallStress.zMin = 0.0;
  s.output.wallStress.zMax = H;
  s.output.wallStress.window = 0.05;
  s.output.wallStress.profileWalls = {0, 1, 2, 3};
  const Output out = runAndRead(s, "bed");
  ASSERT_EQ(out.walls, 6u);
  ASSERT_EQ(out.bins, 4u);
  ASSERT_EQ(out.rows(), 41u);  // t = 0, 0.01, ..., 0.4
  EXPECT_NEAR(out.window, 0.05, 1e-15);
  ASSERT_EQ(out.edges.values.size(), 5u);
  for (int b = 0; b <= 4; ++b) EXPECT_NEAR(out.edges.values[b], 0.01 * b, 1e-15);
  const std::size_t floor = 4, lid = 5, last = out.rows() - 1;

  // Areas: a side wall L x 0.01 m per bin; the floor L² in the bottom bin; the lid, at the top edge of
  // the range, in none (its contacts would not be binned either).
  for (std::size_t w = 0; w < 4; ++w)
    for (std::size_t b = 0; b < 4; ++b) EXPECT_NEAR(out.a(w, b), L * 0.01, 1e-15) << "wall " << w << " bin " << b;
  EXPECT_NEAR(out.a(floor, 0), L * L, 1e-16);
  for (std::size_t b = 1; b < 4; ++b) EXPECT_EQ(out.a(floor, b), 0.0);

  // At rest the floor carries the weight: the side walls are frictionless and vertical, so their forces
  // are horizontal. Within 1e-3: what is left of the motion after 0.4 s (the window mean of the floor
  // force differs from the weight by the bed's momentum change over the window, divided by 0.05 s).
  EXPECT_NEAR(out.p(last, floor, 0) * L * L / weight, 1.0, 1e-3);
  EXPECT_NEAR(out.normalForce.values[last * out.walls + floor] / weight, 1.0, 1e-3);
  // The spheres of the hollow layer wedge the others against the side walls (bed height 13 mm: the
  // bottom two bins); nothing touches the upper bins or the lid.
  for (std::size_t w = 0; w < 4; ++w) {
    EXPECT_GT(out.p(last, w, 0), 0.0) << "side wall " << w;
    EXPECT_EQ(out.p(last, w, 3), 0.0) << "side wall " << w << ": area, but no contact";
  }
  // Bins where a wall has no area are NaN: the floor above the bottom bin, the lid everywhere.
  for (std::size_t b = 1; b < 4; ++b) EXPECT_TRUE(std::isnan(out.p(last, floor, b))) << "bin " << b;
  for (std::size_t b = 0; b < 4; ++b) EXPECT_TRUE(std::isnan(out.p(last, lid, b))) << "bin " << b;
  // The first row has no steps behind it: NaN everywhere.
  for (std::size_t k = 0; k < out.walls * out.bins; ++k) EXPECT_TRUE(std::isnan(out.pressure.values[k]));
  // Frictionless contacts push along the wall normal: no shear (rounding only, 1e-12 of the pressure).
  for (std::size_t w = 0; w < 5; ++w)
    EXPECT_LE(out.shear.values[(last * out.walls + w) * out.bins], 1e-12 * out.p(last, w, 0)) << "wall " << w;
  // The silo profile is the side walls' area-weighted mean, bin by bin (to rounding, 1e-12).
  for (std::size_t b = 0; b < 4; ++b) {
    double force = 0, area = 0;
    for (std::size_t w = 0; w < 4; ++w) {
      force += out.p(last, w, b) * out.a(w, b);
      area += out.a(w, b);
    }
    EXPECT_NEAR(out.siloPressure.values[last * out.bins + b], force / area, 1e-12 * std::abs(force / area) + 1e-300)
        << "bin " << b;
  }
  // Each wall's mean over its bins: their area-weighted mean (to rounding, 1e-12); the floor's is its one
  // bin's; the lid, in no bin, has none. The last snapshot (at the last row's step) carries the same.
  ASSERT_EQ(out.meanPressure.dims, (std::vector<hsize_t>{out.rows(), out.walls}));
  for (std::size_t w = 0; w < 4; ++w) {
    double force = 0, area = 0;
    for (std::size_t b = 0; b < 4; ++b) {
      force += out.p(last, w, b) * out.a(w, b);
      area += out.a(w, b);
    }
    EXPECT_NEAR(out.meanPressure.values[last * out.walls + w], force / area, 1e-12 * force / area) << "wall " << w;
  }
  EXPECT_EQ(out.meanPressure.values[last * out.walls + floor], out.p(last, floor, 0));
  EXPECT_TRUE(std::isnan(out.meanPressure.values[last * out.walls + lid]));
  ASSERT_EQ(out.lastSnapshotPressure.values.size(), out.walls);
  for (std::size_t w = 0; w < 5; ++w)
    EXPECT_EQ(out.lastSnapshotPressure.values[w], out.meanPressure.values[last * out.walls + w]) << "wall " << w;
}

// One sphere bouncing on a floor (restitution about 0.5), series and snapshots every 0.01 s, a window
// of four intervals. Between two rows at which the sphere is in flight, Newton's second law summed over
// the window's steps gives the window mean of the floor's force exactly: m g + m Δv_z / 0.04 s (the
// leapfrog's kicks add up to the sampled velocities when no contact is active at either end). Checked
// to 1e-9 of the weight (rounding); windows that hold a bounce make it a test of which steps count.
TEST(WallStress, WindowMeanIsTheWeightPlusTheMomentumChange) {
  const double R = 0.002;
  auto s = testing::emptyScene(1e-5, Vec3(-0.01, -0.01, -0.01), Vec3(0.01, 0.01, 0.05), Vec3(0, 0, -g));
  const int m = material(s, 0.2);
  testing::addWall(s, "floor", m, {{-0.01, -0.01, 0}, {0.01, -0.01, 0}, {0.01, 0.01, 0}, {-0.01, 0.01, 0}});
  testing::addParticles(s, {testing::particle(Vec3(0, 0, R + 0.02), Vec3::Zero(), R, m)});
  addStage(s, runFor(0.3));
  s.output.seriesEvery = s.output.snapshotEvery = 0.01;
  s.output.wallStress.bins = 2;
  s.output.wallStress.zMin = 0.0;
  s.output.wallStress.zMax = 0.04;
  s.output.wallStress.window = 0.04;
  s.output.wallStress.profileWalls = {0};
  const Output out = runAndRead(s, "bounce");
  ASSERT_EQ(out.rows(), 31u);
  ASSERT_EQ(out.velocity.size(), 31u);
  const double mass = 2500 * 4.0 / 3.0 * std::numbers::pi * R * R * R, area = 0.02 * 0.02, T = 0.04;
  int checked = 0, withBounce = 0;
  for (std::size_t k = 4; k < out.rows(); ++k) {
    const bool inFlight = out.normalForce.values[k] == 0.0 && out.normalForce.values[k - 4] == 0.0;
    if (!inFlight) continue;
    const double dv = out.velocity[k].values[2] - out.velocity[k - 4].values[2];
    const double expected = mass * g + mass * dv / T;
    EXPECT_NEAR(out.p(k, 0, 0) * area, expected, 1e-9 * mass * g) << "row " << k;
    EXPECT_TRUE(std::isnan(out.p(k, 0, 1))) << "the floor has no area in the upper bin";
    EXPECT_EQ(out.siloPressure.values[k * out.bins], out.p(k, 0, 0));
    ++checked;
    if (std::abs(dv + g * T) > 0.01 * g * T) ++withBounce;
  }
  EXPECT_GE(checked, 5);
  EXPECT_GE(withBounce, 3) << "windows holding a bounce";
}

// A floor on an inner bin edge (bins of 0.01 m from z = -0.02): its area belongs to one bin, the one
// its contacts are binned in (z = 0 is the start of bin 2), and the bed's weight is found there.
TEST(WallStress, FloorOnABinEdgeIsCountedOnce) {
  const double R = 0.002;
  auto s = testing::emptyScene(1e-5, Vec3(-0.01, -0.01, -0.03), Vec3(0.01, 0.01, 0.03), Vec3(0, 0, -g));
  const int m = material(s, 0.7);
  testing::addWall(s, "floor", m, {{-0.01, -0.01, 0}, {0.01, -0.01, 0}, {0.01, 0.01, 0}, {-0.01, 0.01, 0}});
  testing::addParticles(s, {testing::particle(Vec3(0, 0, R), Vec3::Zero(), R, m)});
  addStage(s, runFor(0.1));
  s.output.seriesEvery = 0.02;
  s.output.wallStress.bins = 4;
  s.output.wallStress.zMin = -0.02;
  s.output.wallStress.zMax = 0.02;
  s.output.wallStress.window = 0.02;
  s.output.wallStress.profileWalls = {0};
  const Output out = runAndRead(s, "edge");
  ASSERT_EQ(out.bins, 4u);
  const double area = 0.02 * 0.02;
  EXPECT_EQ(out.a(0, 0) + out.a(0, 1) + out.a(0, 2) + out.a(0, 3), area) << "the floor's area, once";
  EXPECT_EQ(out.a(0, 2), area);
  // The sphere rests on the floor from the start (damping 0.7 of critical): its weight within 1e-3.
  const std::size_t last = out.rows() - 1;
  const double weight = 2500 * 4.0 / 3.0 * std::numbers::pi * R * R * R * g;
  EXPECT_NEAR(out.p(last, 0, 2) * area / weight, 1.0, 1e-3);
  for (std::size_t b : {0u, 1u, 3u}) EXPECT_TRUE(std::isnan(out.p(last, 0, b))) << "bin " << b;
}

}  // namespace
}  // namespace silodem
