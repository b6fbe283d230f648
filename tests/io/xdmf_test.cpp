// writeXdmf against a real output file: every DataItem must name a dataset of that file with the
// declared dimensions and number type, and the document must parse as XML (Python's xml.etree, when
// Debian's /usr/bin/python3 is there). tests/io/paraview_test.py opens a run's XDMF in ParaView itself.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/snapshot_rows.hpp"
#include "silodem/io/output.hpp"
#include "silodem/io/xdmf.hpp"

namespace silodem::io {
namespace {

namespace fs = std::filesystem;

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Checks that each DataItem names a dataset of the file with its shape and number type; returns how many.
int checkDataItems(const std::string& xml, const fs::path& h5Path) {
  const hid_t file = H5Fopen(h5Path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(file, 0);
  if (file < 0) return 0;
  const std::regex item(
      "<DataItem Dimensions=\"([0-9 ]+)\" NumberType=\"(\\w+)\" Precision=\"([0-9]+)\" "
      "Format=\"HDF\">([^<:]+):([^<]+)</DataItem>");
  int items = 0;
  for (auto match = std::sregex_iterator(xml.begin(), xml.end(), item); match != std::sregex_iterator(); ++match) {
    ++items;
    const std::string dims = (*match)[1], numberType = (*match)[2], fileName = (*match)[4], path = (*match)[5];
    const std::size_t precision = std::stoul((*match)[3]);
    EXPECT_EQ(fileName, h5Path.filename().string());
    // Each link along the path must exist before the dataset can be opened.
    for (std::size_t slash = path.find('/', 1); slash != std::string::npos; slash = path.find('/', slash + 1))
      EXPECT_GT(H5Lexists(file, path.substr(0, slash).c_str(), H5P_DEFAULT), 0) << path;
    if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0) {
      ADD_FAILURE() << "no dataset " << path;
      continue;
    }
    const hid_t dataset = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    const hid_t space = H5Dget_space(dataset);
    std::vector<hsize_t> shape(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, shape.data(), nullptr);
    std::string actual;
    for (hsize_t n : shape) {
      if (!actual.empty()) actual += ' ';
      actual += std::to_string(n);
    }
    EXPECT_EQ(dims, actual) << path;
    const hid_t type = H5Dget_type(dataset);
    EXPECT_EQ(H5Tget_size(type), precision) << path;
    if (numberType == "Float") {
      EXPECT_EQ(H5Tget_class(type), H5T_FLOAT) << path;
    } else {
      EXPECT_EQ(H5Tget_class(type), H5T_INTEGER) << path;
      EXPECT_EQ(H5Tget_sign(type), numberType == "UInt" ? H5T_SGN_NONE : H5T_SGN_2) << path;
    }
    H5Tclose(type);
    H5Sclose(space);
    H5Dclose(dataset);
  }
  H5Fclose(file);
  return items;
}

// One rank's rows (storage in RowStorage).
struct Rows : testing::RowStorage {
  explicit Rows(std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) {
      id.push_back(10 + 2 * i);
      position.push_back(Vec3(0.01 * i, 0.0, 0.1));
      velocity.push_back(Vec3(0.0, 0.0, -1.0));
      angularVelocity.push_back(Vec3(0.0, 1.0, 0.0));
      radius.push_back(0.002);
      material.push_back(0);
    }
  }
};

class XdmfTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("silodem-xdmf-" + std::to_string(getpid()) + "-" + test->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A run's file with snapshots of 5, 0 and 3 particles; returns what the output layer would pass.
  std::vector<XdmfSnapshot> writeRun(const fs::path& h5Path) {
    const std::vector<std::size_t> counts = {5, 0, 3};
    const std::vector<double> times = {0.0, 0.05, 0.1};
    std::vector<XdmfSnapshot> snapshots;
    OutputFile output(parallel::Context(), h5Path.string(),
                      FileHeader{});  // no materials or walls: XDMF reads snapshots only
    for (std::size_t s = 0; s < counts.size(); ++s) {
      char group[32];
      std::snprintf(group, sizeof group, "/snapshots/%06d", output.snapshotCount());
      const Rows rows(counts[s]);
      output.writeSnapshot(rows.at(times[s], static_cast<std::int64_t>(1000 * s)));
      snapshots.push_back({group, times[s], counts[s]});
    }
    return snapshots;
  }

  fs::path dir_;
};

TEST_F(XdmfTest, EveryDataItemNamesADatasetOfTheFileWithItsShapeAndType) {
  const fs::path h5Path = dir_ / "run.h5";
  const auto snapshots = writeRun(h5Path);
  const fs::path xdmfPath = dir_ / "run.xdmf";
  writeXdmf(xdmfPath.string(), "run.h5", {}, snapshots);
  EXPECT_FALSE(fs::exists(xdmfPath.string() + ".tmp"));
  const std::string xml = readText(xdmfPath);

  EXPECT_NE(xml.find("<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">"), std::string::npos);
  EXPECT_NE(xml.find("GridType=\"Collection\" CollectionType=\"Temporal\""), std::string::npos);
  // The empty snapshot (and, without walls, its instant) has no grid.
  EXPECT_EQ(occurrences(xml, "GridType=\"Collection\" CollectionType=\"Spatial\""), 2u);
  EXPECT_EQ(occurrences(xml, "<Grid Name=\"particles\" GridType=\"Uniform\">"), 2u);
  EXPECT_EQ(occurrences(xml, "<Grid Name=\"walls\""), 0u);
  EXPECT_EQ(occurrences(xml, "<Grid Name=\"contacts\""), 0u);
  EXPECT_EQ(occurrences(xml, "<Time Value=\"0\"/>"), 1u);
  EXPECT_EQ(occurrences(xml, "<Time Value=\"0.1\"/>"), 1u);
  EXPECT_EQ(occurrences(xml, "000001"), 0u);
  // One vertex cell per particle, its connectivity the snapshot's vertex dataset (checked with the items).
  EXPECT_NE(xml.find("<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"5\" NodesPerElement=\"1\">"),
            std::string::npos);
  EXPECT_EQ(occurrences(xml, "/vertex</DataItem>"), 2u);
  EXPECT_EQ(occurrences(xml, "<Geometry GeometryType=\"XYZ\">"), 2u);
  for (const char* attribute : {"<Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">",
                                "<Attribute Name=\"angular_velocity\" AttributeType=\"Vector\" Center=\"Node\">",
                                "<Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">",
                                "<Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">",
                                "<Attribute Name=\"material\" AttributeType=\"Scalar\" Center=\"Node\">",
                                "<Attribute Name=\"rank\" AttributeType=\"Scalar\" Center=\"Node\">"})
    EXPECT_EQ(occurrences(xml, attribute), 2u) << attribute;

  EXPECT_EQ(checkDataItems(xml, h5Path), 2 * 8);  // per grid: the connectivity, the geometry, six attributes
}

// Walls (a quadrilateral and a triangle, moving, with loads) and contact lines: the file's header and
// snapshots hold them as the XDMF's grids say, line k being pair row k, then wall row k - P.
TEST_F(XdmfTest, WallsAndContactLinesAreGridsOfTheFile) {
  const fs::path h5Path = dir_ / "walls.h5";
  FileHeader header;
  header.materialNames = {"glass"};
  header.wallNames = {"floor", "slope"};
  header.wallVertices = {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)},
                         {Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 2)}};
  header.wallMaterial = {0, 0};
  header.movingWalls = true;
  const Rows rows(3);
  SnapshotContacts contacts;
  contacts.pairId = {{10, 12}, {12, 14}};
  contacts.pairPosition = {{Vec3(0, 0, 0.1), Vec3(0.01, 0, 0.1)}, {Vec3(0.01, 0, 0.1), Vec3(0.02, 0, 0.1)}};
  contacts.pairRadius = {{0.002, 0.002}, {0.002, 0.002}};
  contacts.pairNormalForce = {1.5, 2.5};
  contacts.wallParticleId = {14};
  contacts.wall = {1};
  contacts.wallCentre = {Vec3(0.02, 0, 0.1)};
  contacts.wallPoint = {Vec3(0.02, 0, 0.098)};
  contacts.wallRadius = {0.002};
  contacts.wallNormalForce = {4.0};
  const std::vector<std::int32_t> contactCount = {1, 2, 2}, active = {1, 0};
  std::vector<double> moved(24, std::nan(""));  // (W, 4, 3), the triangle's 4th row unused
  for (std::size_t w = 0; w < 2; ++w)
    for (std::size_t v = 0; v < header.wallVertices[w].size(); ++v)
      for (int c = 0; c < 3; ++c) moved[(w * 4 + v) * 3 + c] = header.wallVertices[w][v][c] + (c == 2 ? 0.5 : 0.0);
  const std::vector<double> pressure = {100.0, std::nan("")}, shear = {30.0, std::nan("")};
  std::string xdmfPath;
  {
    OutputFile output(parallel::Context(), h5Path.string(), header);
    xdmfPath = output.xdmfPath();
    for (int s = 0; s < 2; ++s) {
      SnapshotRows snapshot = rows.at(0.1 * s, 100 * s);
      snapshot.wallActive = active;
      snapshot.wallVertices = moved;
      snapshot.wallMeanPressure = pressure;
      snapshot.wallMeanShear = shear;
      if (s == 1) {
        snapshot.contacts = &contacts;
        snapshot.contactCount = contactCount;
      }
      output.writeSnapshot(snapshot);
    }
  }
  const std::string xml = readText(xdmfPath);
  EXPECT_EQ(occurrences(xml, "<Grid Name=\"walls\" GridType=\"Uniform\">"), 2u);
  EXPECT_EQ(occurrences(xml, "<Topology TopologyType=\"Mixed\" NumberOfElements=\"2\">"), 2u);
  EXPECT_EQ(occurrences(xml, "<Grid Name=\"contacts\" GridType=\"Uniform\">"), 1u);
  EXPECT_EQ(occurrences(xml, "<Topology TopologyType=\"Polyline\" NumberOfElements=\"3\" NodesPerElement=\"2\">"), 1u);
  EXPECT_EQ(occurrences(xml, "/snapshots/000000/wall_points</DataItem>"), 1u);  // the moved walls
  EXPECT_EQ(occurrences(xml, "<Attribute Name=\"pressure\" AttributeType=\"Scalar\" Center=\"Cell\">"), 2u);
  EXPECT_EQ(occurrences(xml, "<Attribute Name=\"contact_count\""), 1u);
  for (const char* name : {"normal_force", "kind", "particle_id", "wall"})
    EXPECT_EQ(occurrences(xml, std::string("<Attribute Name=\"") + name + "\""), name == std::string("wall") ? 3u : 1u)
        << name;
  // Per particle grid 9 items (with contact_count in the second), per wall grid 6, the line grid 6.
  EXPECT_EQ(checkDataItems(xml, h5Path), 8 + 9 + 2 * 6 + 6);

  const hid_t file = H5Fopen(h5Path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  auto doubles = [&](const char* path) {
    const hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
    const hid_t space = H5Dget_space(d);
    std::vector<double> out(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
    H5Sclose(space);
    H5Dclose(d);
    return out;
  };
  auto integers = [&](const char* path) {
    const hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
    const hid_t space = H5Dget_space(d);
    std::vector<std::int64_t> out(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
    H5Dread(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
    H5Sclose(space);
    H5Dclose(d);
    return out;
  };
  EXPECT_EQ(integers("/walls/cells"), (std::vector<std::int64_t>{5, 0, 1, 2, 3, 4, 4, 5, 6}));
  EXPECT_EQ(integers("/walls/index"), (std::vector<std::int64_t>{0, 1}));
  const std::vector<double> points = doubles("/walls/points"), now = doubles("/snapshots/000001/wall_points");
  ASSERT_EQ(points.size(), 7u * 3);
  ASSERT_EQ(now.size(), 7u * 3);
  EXPECT_EQ(points[6 * 3 + 2], 2.0);  // the triangle's last vertex
  EXPECT_EQ(now[6 * 3 + 2], 2.5);
  EXPECT_EQ(doubles("/snapshots/000001/wall_mean_pressure")[0], 100.0);
  EXPECT_TRUE(std::isnan(doubles("/snapshots/000001/wall_mean_shear")[1]));
  EXPECT_EQ(integers("/snapshots/000001/contacts/line_nodes"), (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(doubles("/snapshots/000001/contacts/line_points"),
            (std::vector<double>{0, 0, 0.1, 0.01, 0, 0.1, 0.01, 0, 0.1, 0.02, 0, 0.1, 0.02, 0, 0.1, 0.02, 0, 0.098}));
  EXPECT_EQ(doubles("/snapshots/000001/contacts/line_normal_force"), (std::vector<double>{1.5, 2.5, 4.0}));
  EXPECT_EQ(integers("/snapshots/000001/contacts/line_kind"), (std::vector<std::int64_t>{0, 0, 1}));
  EXPECT_EQ(integers("/snapshots/000001/contacts/line_particle_id"), (std::vector<std::int64_t>{10, 12, 12, 14, 14, -1}));
  EXPECT_EQ(integers("/snapshots/000001/contacts/line_wall"), (std::vector<std::int64_t>{-1, -1, 1}));
  H5Fclose(file);
}

TEST_F(XdmfTest, ParsesAsXmlWithPythonsElementTree) {
  const char* python = "/usr/bin/python3";
  if (!fs::exists(python)) GTEST_SKIP() << python << " is not installed";
  const fs::path h5Path = dir_ / "run.h5";
  const fs::path xdmfPath = dir_ / "run.xdmf";
  writeXdmf(xdmfPath.string(), "run.h5", {}, writeRun(h5Path));
  const fs::path script = dir_ / "check.py";
  std::ofstream(script) << R"(import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.tag == "Xdmf" and root.get("Version") == "3.0", root.attrib
collection = root.find("Domain/Grid")
assert collection.get("GridType") == "Collection" and collection.get("CollectionType") == "Temporal"
instants = collection.findall("Grid")
assert all(i.get("CollectionType") == "Spatial" for i in instants)
assert [float(i.find("Time").get("Value")) for i in instants] == [0.0, 0.1]
grids = [i.find("Grid") for i in instants]
assert [g.get("Name") for g in grids] == ["particles", "particles"]
for grid, count in zip(grids, (5, 3)):
    assert grid.get("GridType") == "Uniform"
    topology = grid.find("Topology")
    assert topology.get("TopologyType") == "Polyvertex" and int(topology.get("NumberOfElements")) == count
    items = [grid.find("Geometry/DataItem")] + [a.find("DataItem") for a in grid.findall("Attribute")]
    assert [a.get("Name") for a in grid.findall("Attribute")] == ["velocity", "angular_velocity", "radius", "id", "material", "rank"]
    for item in items:
        assert item.get("Format") == "HDF" and int(item.get("Dimensions").split()[0]) == count
        assert item.text.startswith("run.h5:/snapshots/"), item.text
print("ok")
)";
  const std::string command = std::string(python) + " " + script.string() + " " + xdmfPath.string();
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
}

TEST_F(XdmfTest, OnlyEmptySnapshotsGiveAnEmptyCollection) {
  const fs::path xdmfPath = dir_ / "empty.xdmf";
  writeXdmf(xdmfPath.string(), "run.h5", {}, {{"/snapshots/000000", 0.0, 0}});
  const std::string xml = readText(xdmfPath);
  EXPECT_EQ(occurrences(xml, "<DataItem"), 0u);
  EXPECT_NE(xml.find("CollectionType=\"Temporal\">\n    </Grid>"), std::string::npos) << xml;
}

TEST_F(XdmfTest, ReplacesAnOlderFileWhole) {
  const fs::path xdmfPath = dir_ / "run.xdmf";
  std::ofstream(xdmfPath) << std::string(100000, 'x');
  writeXdmf(xdmfPath.string(), "run.h5", {}, {{"/snapshots/000000", 0.0, 2}});
  const std::string xml = readText(xdmfPath);
  EXPECT_EQ(xml.find('x' + std::string(10, 'x')), std::string::npos);
  EXPECT_EQ(xml.substr(xml.size() - 8), "</Xdmf>\n");
  EXPECT_FALSE(fs::exists(xdmfPath.string() + ".tmp"));
}

TEST_F(XdmfTest, FailureNamesThePath) {
  const std::string xdmfPath = (dir_ / "no-such-folder" / "run.xdmf").string();
  try {
    writeXdmf(xdmfPath, "run.h5", {}, {{"/snapshots/000000", 0.0, 2}});
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(xdmfPath), std::string::npos) << error.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "no-such-folder"));
}

}  // namespace
}  // namespace silodem::io
