// Load maps ([output.wall_stress] map = { rows, columns }) end to end: runs write their output file, the
// test reads /series/wall_map_* back. A map's cells sum to the wall's force; a bed at rest carries its
// weight on the floor's map and the side walls' friction; a sphere held at rest lands in its cell with
// the shear it exerts; spheres sliding at the Coulomb limit mobilise all their friction.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <map>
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

constexpr double g = 9.81;

struct Maps {
  std::map<std::string, Dataset> data;
  std::size_t walls = 0, rows = 0, columns = 0;
  const std::vector<double>& operator[](const std::string& name) const { return data.at(name).values; }
  std::size_t cell(std::size_t wall, std::size_t row, std::size_t column) const {
    return (wall * rows + row) * columns + column;
  }
  std::size_t cells() const { return walls * rows * columns; }
  std::size_t seriesRows() const { return (*this)["/series/time"].size(); }
  // The force the particles exert on `wall` in series row `k`, summed over the map's cells.
  Vec3 force(std::size_t k, std::size_t wall) const {
    const auto& p = (*this)["/series/wall_map_pressure"];
    const auto& tau = (*this)["/series/wall_map_shear"];
    const auto& area = (*this)["/wall_stress/map_area"];
    const auto axis = [&](const char* name) {
      const auto& v = (*this)[name];
      return Vec3(v[3 * wall], v[3 * wall + 1], v[3 * wall + 2]);
    };
    const Vec3 across = axis("/wall_stress/map_across_axis"), up = axis("/wall_stress/map_up_axis");
    const Vec3 n = across.cross(up);  // the wall's normal, towards the active side
    Vec3 f = Vec3::Zero();
    for (std::size_t r = 0; r < rows; ++r)
      for (std::size_t c = 0; c < columns; ++c) {
        const std::size_t i = cell(wall, r, c), at = k * cells() + i;
        if (!(area[i] > 0.0)) continue;
        f += area[i] * (-p[at] * n + tau[2 * at] * across + tau[2 * at + 1] * up);
      }
    return f;
  }
};

Maps runAndRead(scene::Scene s, const std::string& name) {
  const std::string path = testing::runToFile(std::move(s), "silodem_wall_map_" + name);
  const fs::path dir = fs::path(path).parent_path();
  Maps out;
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(file, 0);
  if (file < 0) return out;
  for (const char* set : {"/series/time", "/series/wall_force", "/series/wall_map_pressure",
                          "/series/wall_map_pressure_max", "/series/wall_map_pressure_std", "/series/wall_map_shear",
                          "/series/wall_map_friction_ratio", "/series/wall_pressure", "/wall_stress/map_area",
                          "/wall_stress/map_across_axis", "/wall_stress/map_up_axis", "/wall_stress/map_origin",
                          "/wall_stress/map_across_range", "/wall_stress/map_up_range"})
    out.data[set] = testing::readDoubles(file, set);
  H5Fclose(file);
  fs::remove_all(dir);
  const auto& dims = out.data["/series/wall_map_pressure"].dims;
  if (dims.size() == 4) {
    out.walls = dims[1];
    out.rows = dims[2];
    out.columns = dims[3];
  }
  return out;
}

void addStage(scene::Scene& s, double seconds) {
  scene::RunAction r;
  r.duration = seconds;
  scene::Stage stage;
  stage.action = r;
  s.stages.push_back(std::move(stage));
}

double sphereMass(double r) { return 2500 * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// A linear contact (kn = 1000 N/m, damping `ratio` of critical for a pair of 2 mm spheres) with
// Coulomb friction mu and, when `rolling` > 0, an epsd rolling spring of that resistance.
int material(scene::Scene& s, double ratio, double mu, double rolling = 0.0) {
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  const double mass = sphereMass(0.002);
  auto& c = testing::addContact(s, m, m, scene::NormalLaw::Linear, 2 * ratio * std::sqrt(1000.0 * mass / 2));
  c.normalStiffness = 1000.0;
  if (mu > 0) testing::addFriction(c, 2.0 / 7.0 * 1000.0, 0.0, mu);
  if (rolling > 0) {
    c.rollingFriction = rolling;
    c.rollingModel = scene::RollingModel::Epsd;
  }
  return m;
}

// The bed of three layers of wall_stress_test.cpp's BedAtRest (2 mm spheres in a 24 x 24 x 40 mm box),
// here with friction 0.3 between everything.
scene::Scene frictionalBed(double& weight) {
  const double R = 0.002, L = 12 * R, H = 0.04;
  auto s =
      testing::emptyScene(1e-5, Vec3(-0.001, -0.001, -0.001), Vec3(L + 0.001, L + 0.001, H + 0.001), Vec3(0, 0, -g));
  const int m = material(s, 0.5, 0.3);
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
  weight = static_cast<double>(ps.size()) * sphereMass(R) * g;
  testing::addParticles(s, ps);
  s.output.wallStress.bins = 4;
  s.output.wallStress.zMin = 0.0;
  s.output.wallStress.zMax = H;
  s.output.wallStress.profileWalls = {0, 1, 2, 3};
  s.output.wallStress.mapRows = 4;
  s.output.wallStress.mapColumns = 3;
  return s;
}

// Series rows one step apart, a window of one row: each row's map is that step's contacts, so its cells
// sum to the wall's force of the step (/series/wall_force), to rounding (1e-12 of the weight), on every
// wall, while the bed falls onto the floor and wedges against the side walls.
TEST(WallMap, CellsSumToTheWallForce) {
  double weight = 0;
  auto s = frictionalBed(weight);
  addStage(s, 0.01);
  s.output.seriesEvery = s.simulation.dt;
  s.output.wallStress.window = s.simulation.dt;
  const Maps out = runAndRead(s, "sum");
  ASSERT_EQ(out.walls, 6u);
  ASSERT_EQ(out.rows, 4u);
  ASSERT_EQ(out.columns, 3u);
  const auto& wallForce = out["/series/wall_force"];
  int compared = 0, loaded = 0;
  for (std::size_t k = 1; k < out.seriesRows(); ++k)
    for (std::size_t w = 0; w < 6; ++w) {
      const Vec3 expected(&wallForce[(k * 6 + w) * 3]);
      const Vec3 summed = out.force(k, w);
      EXPECT_LE((summed - expected).norm(), 1e-12 * weight) << "row " << k << " wall " << w;
      ++compared;
      if (expected.norm() > 1e-3 * weight) ++loaded;
    }
  EXPECT_EQ(compared, 6000);
  EXPECT_GE(loaded, 1000) << "rows with a loaded wall (the floor at least)";
}

// The bed at rest after 0.4 s: the floor's map carries the weight less what the side walls' friction
// holds up (the up-shear of their maps), within 1e-3 of the weight (what is left of the motion).
TEST(WallMap, BedAtRestBalancesItsWeight) {
  double weight = 0;
  auto s = frictionalBed(weight);
  addStage(s, 0.4);
  s.output.seriesEvery = 0.01;
  s.output.wallStress.window = 0.05;
  const Maps out = runAndRead(s, "bed");
  ASSERT_EQ(out.walls, 6u);
  const std::size_t last = out.seriesRows() - 1, floor = 4;
  const double floorCarries = -out.force(last, floor).z();
  double wallsCarry = 0;
  for (std::size_t w = 0; w < 4; ++w) wallsCarry -= out.force(last, w).z();
  EXPECT_NEAR((floorCarries + wallsCarry) / weight, 1.0, 1e-3);
  // The floor's map and its height bin agree: the same contacts, the same area.
  const auto& p = out["/series/wall_map_pressure"];
  const auto& area = out["/wall_stress/map_area"];
  double mapForce = 0, mapArea = 0;
  for (std::size_t r = 0; r < 4; ++r)
    for (std::size_t c = 0; c < 3; ++c) {
      const std::size_t i = out.cell(floor, r, c);
      EXPECT_NEAR(area[i], 0.024 * 0.024 / 12, 1e-15);
      mapForce += p[last * out.cells() + i] * area[i];
      mapArea += area[i];
    }
  EXPECT_NEAR(mapForce / mapArea, out["/series/wall_pressure"][(last * 6 + floor) * 4], 1e-9 * mapForce / mapArea);
  // Over the window the pressure of a cell at rest hardly varies: max within 1e-3 of the mean, std small.
  const std::size_t middle = last * out.cells() + out.cell(floor, 1, 1);
  EXPECT_GE(out["/series/wall_map_pressure_max"][middle], p[middle]);
  EXPECT_NEAR(out["/series/wall_map_pressure_max"][middle] / p[middle], 1.0, 1e-3);
  EXPECT_LT(out["/series/wall_map_pressure_std"][middle], 1e-3 * p[middle]);
}

// One sphere held at rest by friction and rolling resistance under a tilted gravity, on a 40 x 40 mm
// floor with a 4 x 4 map, then against a vertical wall: it lands in the cell under it, with the pressure
// m g_n / cell area and the shear it exerts, m g_t / cell area along gravity's in-plane part, signed
// (within 1e-3: what is left of the settling).
struct HeldSphere {
  Vec3 gravity, centre;
  std::vector<Vec3> wall;
  std::size_t row, column;
  double pressure, across, up;  // expected, Pa
};

void expectHeldSphere(const HeldSphere& h, const std::string& name) {
  const double R = 0.002, m = sphereMass(R), cellArea = 0.01 * 0.01;
  auto s = testing::emptyScene(1e-5, Vec3(-0.03, -0.03, -0.03), Vec3(0.03, 0.03, 0.03), h.gravity);
  const int mat = material(s, 0.7, 0.8, 0.8);
  testing::addWall(s, "wall", mat, h.wall);
  testing::addParticles(s, {testing::particle(h.centre, Vec3::Zero(), R, mat)});
  addStage(s, 0.3);
  s.output.seriesEvery = 0.01;
  s.output.wallStress = {};
  s.output.wallStress.bins = 1;
  s.output.wallStress.zMin = -0.03;
  s.output.wallStress.zMax = 0.03;
  s.output.wallStress.window = 0.05;
  s.output.wallStress.profileWalls = {0};
  s.output.wallStress.mapRows = s.output.wallStress.mapColumns = 4;
  const Maps out = runAndRead(s, name);
  ASSERT_EQ(out.cells(), 16u);
  const std::size_t last = out.seriesRows() - 1;
  const auto& p = out["/series/wall_map_pressure"];
  const auto& tau = out["/series/wall_map_shear"];
  for (std::size_t r = 0; r < 4; ++r)
    for (std::size_t c = 0; c < 4; ++c) {
      const std::size_t at = last * 16 + out.cell(0, r, c);
      EXPECT_NEAR(out["/wall_stress/map_area"][out.cell(0, r, c)], cellArea, 1e-15);
      if (r == h.row && c == h.column) {
        EXPECT_NEAR(p[at] / (m * h.pressure / cellArea), 1.0, 1e-3) << "row " << r << " column " << c;
        EXPECT_NEAR(tau[2 * at] * cellArea / m, h.across, 1e-3 * g);
        EXPECT_NEAR(tau[2 * at + 1] * cellArea / m, h.up, 1e-3 * g);
      } else {
        EXPECT_EQ(p[at], 0.0) << "row " << r << " column " << c;
      }
    }
}

// On the floor (normal +z) the map runs along x (columns) and y (rows) from the first vertex; gravity
// tilted along +x: the sphere drags the floor along +x. The centre at x = 0.013, y = -0.006: column 3,
// row 1 of the 10 mm cells from (-0.02, -0.02).
TEST(WallMap, SphereOnAFloorLandsInItsCellWithItsShear) {
  const double R = 0.002, gx = 3.0;
  const double overlap = sphereMass(R) * g / 1000.0;
  expectHeldSphere({.gravity = Vec3(gx, 0, -g),
                    .centre = Vec3(0.013, -0.006, R - overlap),
                    .wall = {{-0.02, -0.02, 0}, {0.02, -0.02, 0}, {0.02, 0.02, 0}, {-0.02, 0.02, 0}},
                    .row = 1,
                    .column = 3,
                    .pressure = g,
                    .across = gx,
                    .up = 0.0},
                   "floor");
}

// On a vertical wall facing +x the map runs along +y (columns, horizontal) and +z (rows, up the wall);
// gravity pushes the sphere into the wall (-x) and down: it drags the wall down, a negative up-shear.
// The centre at y = -0.015, z = 0.004: column 0, row 2 of the cells from (y, z) = (-0.02, -0.02).
TEST(WallMap, SphereAgainstAWallLandsInItsCellWithItsShear) {
  const double R = 0.002, gn = 9.81, down = 3.0;
  const double overlap = sphereMass(R) * gn / 1000.0;
  expectHeldSphere({.gravity = Vec3(-gn, 0, -down),
                    .centre = Vec3(R - overlap, -0.015, 0.004),
                    .wall = {{0, -0.02, -0.02}, {0, 0.02, -0.02}, {0, 0.02, 0.02}, {0, -0.02, 0.02}},
                    .row = 2,
                    .column = 0,
                    .pressure = gn,
                    .across = 0.0,
                    .up = -down},
                   "side");
}

// Nine spheres apart from each other slide down a floor under gravity tilted by 30 degrees with
// friction 0.1 (a sphere slides, never rolls, while tan 30 > 7/2 mu): every contact at the Coulomb
// limit, so each loaded cell's mobilised friction ratio is 1 (to rounding, 1e-9), and frictionless
// cells have none (NaN).
TEST(WallMap, SpheresSlidingAtTheCoulombLimitMobiliseAllTheirFriction) {
  const double R = 0.002, theta = std::numbers::pi / 6;
  auto s = testing::emptyScene(1e-5, Vec3(-0.5, -0.05, -0.01), Vec3(0.05, 0.05, 0.05),
                               Vec3(-g * std::sin(theta), 0, -g * std::cos(theta)));
  const int mat = material(s, 0.7, 0.1);
  testing::addWall(s, "slope", mat, {{-0.45, -0.03, 0}, {0.03, -0.03, 0}, {0.03, 0.03, 0}, {-0.45, 0.03, 0}});
  std::vector<scene::ParticleInit> ps;
  const double overlap = sphereMass(R) * g * std::cos(theta) / 1000.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      ps.push_back(testing::particle(Vec3(0.006 * i, 0.006 * (j - 1), R - overlap), Vec3::Zero(), R, mat));
  testing::addParticles(s, ps);
  addStage(s, 0.1);
  s.output.seriesEvery = 0.01;
  s.output.wallStress.bins = 1;
  s.output.wallStress.zMin = -0.01;
  s.output.wallStress.zMax = 0.01;
  s.output.wallStress.window = 0.01;
  s.output.wallStress.profileWalls = {0};
  s.output.wallStress.mapRows = 2;
  s.output.wallStress.mapColumns = 16;
  const Maps out = runAndRead(s, "slide");
  ASSERT_EQ(out.cells(), 32u);
  const auto& ratio = out["/series/wall_map_friction_ratio"];
  const auto& p = out["/series/wall_map_pressure"];
  int loaded = 0;
  for (std::size_t k = 2; k < out.seriesRows(); ++k)  // from 0.02 s: the springs have reached the cap
    for (std::size_t i = 0; i < 32; ++i) {
      if (p[k * 32 + i] > 0.0) {
        EXPECT_NEAR(ratio[k * 32 + i], 1.0, 1e-9) << "row " << k << " cell " << i;
        ++loaded;
      } else {
        EXPECT_TRUE(std::isnan(ratio[k * 32 + i])) << "row " << k << " cell " << i;
      }
    }
  EXPECT_GE(loaded, 9) << "loaded cells";
}

}  // namespace
}  // namespace silodem
