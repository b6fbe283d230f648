// Snapshots with [output] contacts = true: two spheres stacked on a floor, at rest. Statics gives the
// normal forces exactly: m g between the spheres, 2 m g on the floor. After 0.3 s of a strongly damped
// linear law (period 1.8 ms) the bed is static to far better than the stated 1e-6 relative tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "silodem/run/simulation.hpp"
#include "support/read_output.hpp"
#include "support/run_to_file.hpp"
#include "support/scenes.hpp"

namespace silodem {
namespace {

namespace fs = std::filesystem;

// The two spheres on the floor, settled for `seconds`, with contacts in the snapshots.
scene::Scene stackedSpheres(double seconds) {
  const double R = 0.002, g = 9.81;
  auto s = testing::emptyScene(1e-5, Vec3(-0.02, -0.02, -0.01), Vec3(0.02, 0.02, 0.03), Vec3(0, 0, -g));
  const int m = testing::addMaterial(s, "m", 2500, 1e7, 0.3);
  const double mass = 2500 * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  auto& c = testing::addContact(s, m, m, scene::NormalLaw::Linear, 2.0 * std::sqrt(1000.0 * mass));
  c.normalStiffness = 1000.0;
  testing::addWall(s, "floor", m, {{-0.02, -0.02, 0}, {0.02, -0.02, 0}, {0.02, 0.02, 0}, {-0.02, 0.02, 0}});
  testing::addParticles(s, {testing::particle(Vec3(0.001, 0.002, R), Vec3::Zero(), R, m),
                            testing::particle(Vec3(0.001, 0.002, 3 * R), Vec3::Zero(), R, m)});
  scene::Stage run;
  run.action = scene::RunAction{seconds, 0.0};
  s.stages.push_back(run);
  s.output.contacts = true;
  return s;
}

TEST(SnapshotContacts, StackedSpheresCarryTheirWeight) {
  const double R = 0.002, g = 9.81;
  const double mass = 2500 * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  const std::string path = testing::runToFile(stackedSpheres(0.3), "silodem_snapshot_contacts");
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const std::string last = "/snapshots/000001/";
  const auto id = testing::readDoubles(file, last + "id").values;
  const auto count = testing::readDoubles(file, last + "contact_count").values;
  const auto pairId = testing::readDoubles(file, last + "contacts/pair_id");
  const auto pairForce = testing::readDoubles(file, last + "contacts/pair_normal_force").values;
  const auto pairPosition = testing::readDoubles(file, last + "contacts/pair_position");
  const auto wallParticle = testing::readDoubles(file, last + "contacts/wall_particle_id").values;
  const auto wallForce = testing::readDoubles(file, last + "contacts/wall_normal_force").values;
  const auto wallPoint = testing::readDoubles(file, last + "contacts/wall_point").values;
  const auto wall = testing::readDoubles(file, last + "contacts/wall").values;
  H5Fclose(file);
  fs::remove_all(fs::path(path).parent_path());

  ASSERT_EQ(pairForce.size(), 1u);
  EXPECT_EQ(pairId.dims, (std::vector<hsize_t>{1, 2}));
  EXPECT_EQ(pairId.values, (std::vector<double>{0, 1}));  // lower id first
  EXPECT_EQ(pairPosition.dims, (std::vector<hsize_t>{1, 2, 3}));
  // The lower centre, sunk by the floor's overlap 2 m g / kn (linear law, kn = 1000 N/m); the upper one by
  // that and m g / kn more.
  EXPECT_NEAR(pairPosition.values[2], R - 2 * mass * g / 1000.0, 1e-6 * R);
  EXPECT_NEAR(pairPosition.values[5], 3 * R - 3 * mass * g / 1000.0, 1e-6 * R);
  EXPECT_NEAR(pairForce[0], mass * g, 1e-6 * mass * g);
  ASSERT_EQ(wallForce.size(), 1u);
  EXPECT_EQ(wallParticle[0], 0.0);
  EXPECT_EQ(wall[0], 0.0);
  EXPECT_NEAR(wallForce[0], 2 * mass * g, 2e-6 * mass * g);
  EXPECT_NEAR(wallPoint[0], 0.001, 1e-12);  // below the centre, on the floor
  EXPECT_NEAR(wallPoint[1], 0.002, 1e-12);
  EXPECT_EQ(wallPoint[2], 0.0);
  ASSERT_EQ(id.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) EXPECT_EQ(count[k], id[k] == 0 ? 2.0 : 1.0) << "particle " << id[k];
}

// contacts_every: the first, the last and the snapshots at its multiples store contacts, no others.
TEST(SnapshotContacts, ContactsEveryKeepsThemInItsSnapshotsOnly) {
  auto s = stackedSpheres(0.35);
  s.output.snapshotEvery = 0.05;
  s.output.contactsEvery = 0.1;
  const std::string path = testing::runToFile(std::move(s), "silodem_contacts_every");
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  std::vector<int> withContacts;
  for (int k = 0; k < 8; ++k) {
    char group[32];
    std::snprintf(group, sizeof group, "/snapshots/%06d", k);
    ASSERT_GT(H5Lexists(file, group, H5P_DEFAULT), 0) << group;
    const std::string contacts = std::string(group) + "/contacts", count = std::string(group) + "/contact_count";
    const bool has = H5Lexists(file, contacts.c_str(), H5P_DEFAULT) > 0;
    EXPECT_EQ(has, H5Lexists(file, count.c_str(), H5P_DEFAULT) > 0) << group;
    if (has) withContacts.push_back(k);
  }
  EXPECT_EQ(H5Lexists(file, "/snapshots/000008", H5P_DEFAULT), 0);
  H5Fclose(file);
  fs::remove_all(fs::path(path).parent_path());
  // Snapshots at 0, 0.05, ..., 0.35 s: contacts at 0, 0.1, 0.2, 0.3 and the last, 0.35.
  EXPECT_EQ(withContacts, (std::vector<int>{0, 2, 4, 6, 7}));
}

}  // namespace
}  // namespace silodem
