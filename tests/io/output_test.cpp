// OutputFile against the layout in INTERFACES.md. Every rank writes; rank 0 alone reads the file back
// with the serial HDF5 C API once the writer is gone (or, for the crash tests, while it is still open).
// Each test works on any rank count, so the same executable runs on 1, 2 and 3 ranks.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "support/snapshot_rows.hpp"
#include "silodem/io/output.hpp"

namespace silodem::io {
namespace {

namespace fs = std::filesystem;

// ---- reading back ------------------------------------------------------------------------------------

// One HDF5 id, closed on scope exit.
class Id {
 public:
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

std::vector<hsize_t> dimsOf(hid_t file, const std::string& name) {
  Id dataset(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.valid()) return {};
  Id space(H5Dget_space(dataset.get()), H5Sclose);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.get())));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

bool hasType(hid_t file, const std::string& name, hid_t expected) {
  Id dataset(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  Id type(H5Dget_type(dataset.get()), H5Tclose);
  return H5Tequal(type.get(), expected) > 0;
}

template <class T>
std::vector<T> readAll(hid_t file, const std::string& name, hid_t memoryType) {
  Id dataset(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  EXPECT_TRUE(dataset.valid()) << name;
  if (!dataset.valid()) return {};
  Id space(H5Dget_space(dataset.get()), H5Sclose);
  std::vector<T> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
  if (!values.empty()) {
    EXPECT_GE(H5Dread(dataset.get(), memoryType, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0) << name;
  }
  return values;
}

std::vector<double> readDoubles(hid_t file, const std::string& name) {
  return readAll<double>(file, name, H5T_NATIVE_DOUBLE);
}
std::vector<std::int64_t> readInt64(hid_t file, const std::string& name) {
  return readAll<std::int64_t>(file, name, H5T_NATIVE_INT64);
}

// Fixed-length null-padded strings, as the writer promises (parallel HDF5 cannot write variable-length).
std::vector<std::string> readStrings(hid_t file, const std::string& name) {
  Id dataset(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  EXPECT_TRUE(dataset.valid()) << name;
  if (!dataset.valid()) return {};
  Id type(H5Dget_type(dataset.get()), H5Tclose);
  EXPECT_EQ(H5Tget_class(type.get()), H5T_STRING) << name;
  EXPECT_EQ(H5Tis_variable_str(type.get()), 0) << name;
  EXPECT_EQ(H5Tget_strpad(type.get()), H5T_STR_NULLPAD) << name;
  Id space(H5Dget_space(dataset.get()), H5Sclose);
  const std::size_t count = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
  const std::size_t width = H5Tget_size(type.get());
  std::vector<char> cells(count * width);
  if (count > 0) {
    EXPECT_GE(H5Dread(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, cells.data()), 0) << name;
  }
  std::vector<std::string> names;
  for (std::size_t i = 0; i < count; ++i) {
    std::string cell(cells.data() + i * width, width);
    names.push_back(cell.substr(0, cell.find('\0')));
  }
  return names;
}

template <class T>
T readAttribute(hid_t object, const char* name, hid_t memoryType) {
  T value{};
  Id attribute(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  EXPECT_TRUE(attribute.valid()) << name;
  if (attribute.valid()) {
    EXPECT_GE(H5Aread(attribute.get(), memoryType, &value), 0) << name;
  }
  return value;
}

std::string readStringAttribute(hid_t object, const char* name) {
  Id attribute(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  if (!attribute.valid()) return "<missing>";
  Id type(H5Aget_type(attribute.get()), H5Tclose);
  EXPECT_EQ(H5Tis_variable_str(type.get()), 0);
  std::string text(H5Tget_size(type.get()), '\0');
  H5Aread(attribute.get(), type.get(), text.data());
  return text.substr(0, text.find('\0'));
}

// A reader's view of the file: HDF5's default (serial) driver, read-only.
Id openReadOnly(const fs::path& path) { return Id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose); }

// ---- test data ---------------------------------------------------------------------------------------

int worldRank() {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}
int worldSize() {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

// Values derived from the id, so rank 0 can check rows written by any rank.
Vec3 positionOf(ParticleId id) {
  return {0.001 * static_cast<double>(id), -0.5 * static_cast<double>(id), 1.0 / (1.0 + id)};
}
Vec3 velocityOf(ParticleId id) { return {std::sqrt(static_cast<double>(id)), 2.0, -3.25 * static_cast<double>(id)}; }
Vec3 spinOf(ParticleId id) { return {1.0e3 + id, 0.125, -static_cast<double>(id)}; }
double radiusOf(ParticleId id) { return 1.0e-3 * (1.0 + static_cast<double>(id % 7)); }
std::int32_t materialOf(ParticleId id) { return static_cast<std::int32_t>(id % 2); }

// One rank's rows (storage in RowStorage).
struct Rows : testing::RowStorage {
  Rows(ParticleId first, std::size_t count, bool spinning) {
    for (std::size_t i = 0; i < count; ++i) {
      const ParticleId p = first + 3 * i;  // gaps, so ids are not row numbers
      id.push_back(p);
      position.push_back(positionOf(p));
      velocity.push_back(velocityOf(p));
      if (spinning) angularVelocity.push_back(spinOf(p));
      radius.push_back(radiusOf(p));
      material.push_back(materialOf(p));
    }
  }
};

SeriesRow seriesRow(int i, std::size_t walls) {
  SeriesRow row;
  row.time = 1.0e-5 * i;
  row.step = 10 * i;
  row.particleCount = 1000 + i;
  row.contactCount = 3 * i;
  row.kineticEnergy = 0.5 / (1.0 + i);
  for (std::size_t w = 0; w < walls; ++w) {
    row.wallForce.push_back(Vec3(i + 0.25 * w, -1.0 * w, 1.0e-3 * i * w));
    row.wallNormalForce.push_back(2.0 * i + w);
    row.wallFrictionForce.push_back(Vec3(w, 0.5 * i, -1.0));
  }
  row.removedMass = 0.125 * i;
  row.removedCount = i / 2;
  return row;
}

FileHeader twoWalls() {
  FileHeader header;
  header.materialNames = {"glass", "steel"};
  header.wallNames = {"floor", "ramp"};
  header.wallVertices = {{Vec3(-0.1, -0.1, 0.0), Vec3(0.1, -0.1, 0.0), Vec3(0.1, 0.1, 0.0), Vec3(-0.1, 0.1, 0.0)},
                         {Vec3(0.0, 0.0, 0.0), Vec3(0.05, 0.0, 0.02), Vec3(0.0, 0.05, 0.02)}};
  return header;
}

// Checks /series against rows seriesRow(0 .. count-1).
void expectSeries(hid_t file, int count, std::size_t walls) {
  const auto time = readDoubles(file, "/series/time");
  const auto step = readInt64(file, "/series/step");
  const auto particles = readInt64(file, "/series/particle_count");
  const auto contacts = readInt64(file, "/series/contact_count");
  const auto removed = readInt64(file, "/series/removed_count");
  const auto energy = readDoubles(file, "/series/kinetic_energy");
  const auto force = readDoubles(file, "/series/wall_force");
  const auto removedMass = readDoubles(file, "/series/removed_mass");
  const auto normal = readDoubles(file, "/series/wall_normal_force");
  const auto friction = readDoubles(file, "/series/wall_friction_force");
  ASSERT_EQ(time.size(), static_cast<std::size_t>(count));
  ASSERT_EQ(normal.size(), count * walls);
  ASSERT_EQ(friction.size(), count * walls * 3);
  EXPECT_EQ(dimsOf(file, "/series/wall_force"), (std::vector<hsize_t>{hsize_t(count), walls, 3}));
  ASSERT_EQ(force.size(), count * walls * 3);
  for (int i = 0; i < count; ++i) {
    const SeriesRow row = seriesRow(i, walls);
    EXPECT_EQ(time[i], row.time) << i;
    EXPECT_EQ(step[i], row.step) << i;
    EXPECT_EQ(particles[i], row.particleCount) << i;
    EXPECT_EQ(contacts[i], row.contactCount) << i;
    EXPECT_EQ(removed[i], row.removedCount) << i;
    EXPECT_EQ(energy[i], row.kineticEnergy) << i;
    EXPECT_EQ(removedMass[i], row.removedMass) << i;
    for (std::size_t w = 0; w < walls; ++w) {
      EXPECT_EQ(normal[i * walls + w], row.wallNormalForce[w]) << i << " " << w;
      for (int c = 0; c < 3; ++c) EXPECT_EQ(friction[(i * walls + w) * 3 + c], row.wallFrictionForce[w][c]) << i;
    }
    for (std::size_t w = 0; w < walls; ++w)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(force[(i * walls + w) * 3 + c], row.wallForce[w][c]) << i << " " << w;
  }
}

// Checks one snapshot holds exactly `expected`'s particles (in any row order) with their derived values.
void expectSnapshot(hid_t file, const std::string& group, double time, std::int64_t step,
                    const std::vector<ParticleId>& expected, bool spinning) {
  Id snapshot(H5Gopen2(file, group.c_str(), H5P_DEFAULT), H5Gclose);
  ASSERT_TRUE(snapshot.valid()) << group;
  EXPECT_EQ(readAttribute<double>(snapshot.get(), "time", H5T_NATIVE_DOUBLE), time);
  EXPECT_EQ(readAttribute<std::int64_t>(snapshot.get(), "step", H5T_NATIVE_INT64), step);
  const hsize_t n = expected.size();
  EXPECT_TRUE(hasType(file, group + "/id", H5T_STD_U64LE));
  EXPECT_TRUE(hasType(file, group + "/position", H5T_IEEE_F64LE));
  EXPECT_TRUE(hasType(file, group + "/velocity", H5T_IEEE_F64LE));
  EXPECT_TRUE(hasType(file, group + "/angular_velocity", H5T_IEEE_F64LE));
  EXPECT_TRUE(hasType(file, group + "/radius", H5T_IEEE_F64LE));
  EXPECT_TRUE(hasType(file, group + "/material", H5T_STD_I32LE));
  EXPECT_EQ(dimsOf(file, group + "/id"), std::vector<hsize_t>{n});
  for (const char* name : {"/position", "/velocity", "/angular_velocity"})
    EXPECT_EQ(dimsOf(file, group + name), (std::vector<hsize_t>{n, 3})) << name;
  EXPECT_EQ(dimsOf(file, group + "/radius"), std::vector<hsize_t>{n});
  EXPECT_EQ(dimsOf(file, group + "/material"), std::vector<hsize_t>{n});

  const auto id = readAll<std::uint64_t>(file, group + "/id", H5T_NATIVE_UINT64);
  const auto position = readDoubles(file, group + "/position");
  const auto velocity = readDoubles(file, group + "/velocity");
  const auto spin = readDoubles(file, group + "/angular_velocity");
  const auto radius = readDoubles(file, group + "/radius");
  const auto material = readAll<std::int32_t>(file, group + "/material", H5T_NATIVE_INT32);
  ASSERT_EQ(id.size(), n);
  std::map<ParticleId, std::size_t> rowOf;
  for (std::size_t row = 0; row < n; ++row)
    EXPECT_TRUE(rowOf.emplace(id[row], row).second) << "duplicate id " << id[row];
  for (ParticleId p : expected) {
    const auto found = rowOf.find(p);
    ASSERT_NE(found, rowOf.end()) << "missing id " << p;
    const std::size_t row = found->second;
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(position[row * 3 + c], positionOf(p)[c]) << p;
      EXPECT_EQ(velocity[row * 3 + c], velocityOf(p)[c]) << p;
      EXPECT_EQ(spin[row * 3 + c], spinning ? spinOf(p)[c] : 0.0) << p;
    }
    EXPECT_EQ(radius[row], radiusOf(p)) << p;
    EXPECT_EQ(material[row], materialOf(p)) << p;
  }
}

// ---- fixture -----------------------------------------------------------------------------------------

// A fresh folder per test, named by rank 0 and shared with every rank, removed afterwards.
class OutputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rank_ = worldRank();
    size_ = worldSize();
    std::string name;
    if (rank_ == 0) {
      const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
      name = (fs::temp_directory_path() / ("silodem-io-" + std::to_string(getpid()) + "-" + test->name())).string();
    }
    int length = static_cast<int>(name.size());
    MPI_Bcast(&length, 1, MPI_INT, 0, MPI_COMM_WORLD);
    name.resize(static_cast<std::size_t>(length));
    MPI_Bcast(name.data(), length, MPI_CHAR, 0, MPI_COMM_WORLD);
    dir_ = name;
    if (rank_ == 0) {
      fs::remove_all(dir_);
      fs::create_directories(dir_);
    }
    MPI_Barrier(MPI_COMM_WORLD);
  }
  void TearDown() override {
    MPI_Barrier(MPI_COMM_WORLD);
    if (rank_ == 0) fs::remove_all(dir_);
  }
  bool root() const { return rank_ == 0; }

  int rank_ = 0;
  int size_ = 1;
  fs::path dir_;
};

// ---- tests -------------------------------------------------------------------------------------------

TEST_F(OutputFileTest, WritesHeaderAndTwoSnapshots) {
  const fs::path path = dir_ / "run.h5";
  // Snapshot 0 spins; snapshot 1 passes no angular velocity, which is written as zeros.
  auto first = [](int rank) { return static_cast<std::size_t>(rank + 2); };
  auto second = [](int rank) { return static_cast<std::size_t>(3 * rank + 1); };
  {
    OutputFile output(parallel::Context(), path.string(), twoWalls());
    EXPECT_EQ(output.path(), path.string());
    const Rows rows0(100000 * rank_, first(rank_), true);
    output.writeSnapshot(rows0.at(0.0, 0));
    const Rows rows1(100000 * rank_ + 50000, second(rank_), false);
    output.writeSnapshot(rows1.at(2.5e-3, 2500));
    EXPECT_EQ(output.snapshotCount(), 2);
  }
  // The writer closed everything it opened.
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
  if (!root()) return;

  Id file = openReadOnly(path);
  ASSERT_TRUE(file.valid());
  EXPECT_EQ(readStringAttribute(file.get(), "format"), "silodem");
  EXPECT_EQ(readAttribute<int>(file.get(), "format_version", H5T_NATIVE_INT), 1);
  EXPECT_EQ(readStrings(file.get(), "/materials/name"), (std::vector<std::string>{"glass", "steel"}));
  EXPECT_EQ(readStrings(file.get(), "/walls/name"), (std::vector<std::string>{"floor", "ramp"}));
  EXPECT_EQ(dimsOf(file.get(), "/walls/vertices"), (std::vector<hsize_t>{2, 4, 3}));
  EXPECT_TRUE(hasType(file.get(), "/walls/vertices", H5T_IEEE_F64LE));
  const auto vertices = readDoubles(file.get(), "/walls/vertices");
  const FileHeader header = twoWalls();
  ASSERT_EQ(vertices.size(), 24u);
  for (std::size_t w = 0; w < 2; ++w)
    for (std::size_t v = 0; v < 4; ++v)
      for (std::size_t c = 0; c < 3; ++c) {
        const double value = vertices[(w * 4 + v) * 3 + c];
        if (v < header.wallVertices[w].size())
          EXPECT_EQ(value, header.wallVertices[w][v][c]);
        else
          EXPECT_TRUE(std::isnan(value)) << "a triangle's 4th vertex is NaN";
      }

  Id snapshots(H5Gopen2(file.get(), "/snapshots", H5P_DEFAULT), H5Gclose);
  H5G_info_t info{};
  ASSERT_GE(H5Gget_info(snapshots.get(), &info), 0);
  EXPECT_EQ(info.nlinks, 2u);
  std::vector<ParticleId> ids0, ids1;
  for (int r = 0; r < size_; ++r) {
    const Rows rows0(100000 * r, first(r), true), rows1(100000 * r + 50000, second(r), false);
    ids0.insert(ids0.end(), rows0.id.begin(), rows0.id.end());
    ids1.insert(ids1.end(), rows1.id.begin(), rows1.id.end());
  }
  expectSnapshot(file.get(), "/snapshots/000000", 0.0, 0, ids0, true);
  expectSnapshot(file.get(), "/snapshots/000001", 2.5e-3, 2500, ids1, false);
  expectSeries(file.get(), 0, 2);
}

TEST_F(OutputFileTest, EmptyHeaderAndEmptySnapshot) {
  const fs::path path = dir_ / "empty.h5";
  {
    OutputFile output(parallel::Context(), path.string(), FileHeader{});
    const Rows none(0, 0, true);
    output.writeSnapshot(none.at(1.0, 7));
    output.appendSeries(seriesRow(0, 0));
    output.appendSeries(seriesRow(1, 0));
  }
  if (!root()) return;
  Id file = openReadOnly(path);
  ASSERT_TRUE(file.valid());
  EXPECT_EQ(dimsOf(file.get(), "/materials/name"), std::vector<hsize_t>{0});
  EXPECT_TRUE(readStrings(file.get(), "/materials/name").empty());
  EXPECT_EQ(dimsOf(file.get(), "/walls/name"), std::vector<hsize_t>{0});
  EXPECT_EQ(dimsOf(file.get(), "/walls/vertices"), (std::vector<hsize_t>{0, 4, 3}));
  expectSnapshot(file.get(), "/snapshots/000000", 1.0, 7, {}, true);
  expectSeries(file.get(), 2, 0);
}

TEST_F(OutputFileTest, SeriesRowsWithWallForces) {
  const fs::path path = dir_ / "series.h5";
  {
    OutputFile output(parallel::Context(), path.string(), twoWalls());
    for (int i = 0; i < 3; ++i) output.appendSeries(seriesRow(i, 2));
    output.flush();
    output.flush();  // nothing pending: no rows added
    for (int i = 3; i < 5; ++i) output.appendSeries(seriesRow(i, 2));
  }  // the destructor writes the last two
  if (!root()) return;
  Id file = openReadOnly(path);
  ASSERT_TRUE(file.valid());
  for (const char* name : {"/series/time", "/series/kinetic_energy", "/series/wall_force"})
    EXPECT_TRUE(hasType(file.get(), name, H5T_IEEE_F64LE)) << name;
  for (const char* name : {"/series/step", "/series/particle_count", "/series/contact_count", "/series/removed_count"})
    EXPECT_TRUE(hasType(file.get(), name, H5T_STD_I64LE)) << name;
  expectSeries(file.get(), 5, 2);
}

TEST_F(OutputFileTest, SeriesWritesItselfWhenTheBufferIsFull) {
  const fs::path path = dir_ / "full.h5";
  const fs::path image = dir_ / "image.h5";
  const int rows = static_cast<int>(OutputFile::seriesBufferRows) + 5;
  {
    OutputFile output(parallel::Context(), path.string(), twoWalls());
    for (int i = 0; i < rows; ++i) output.appendSeries(seriesRow(i, 2));
    MPI_Barrier(MPI_COMM_WORLD);
    // What a crash now would leave: the first full buffer, not the 5 rows after it.
    if (root()) fs::copy_file(path, image);
    MPI_Barrier(MPI_COMM_WORLD);
  }
  if (!root()) return;
  {
    Id file = openReadOnly(image);
    ASSERT_TRUE(file.valid());
    expectSeries(file.get(), static_cast<int>(OutputFile::seriesBufferRows), 2);
  }
  Id file = openReadOnly(path);
  ASSERT_TRUE(file.valid());
  expectSeries(file.get(), rows, 2);
}

// writeSnapshot and flush leave the file complete on disk: a copy taken then (the file a killed process
// leaves behind) opens and holds everything so far, and so does the live file opened read-only beside
// the writer.
TEST_F(OutputFileTest, FlushedDataSurviveACrash) {
  const fs::path path = dir_ / "live.h5";
  const fs::path image = dir_ / "crashed.h5";
  std::vector<ParticleId> ids;
  for (int r = 0; r < size_; ++r) {
    const Rows rows(1000 * r, static_cast<std::size_t>(r + 1), true);
    ids.insert(ids.end(), rows.id.begin(), rows.id.end());
  }
  auto expectSoFar = [&](const fs::path& file) {
    Id reader = openReadOnly(file);
    ASSERT_TRUE(reader.valid()) << file;
    EXPECT_EQ(readStringAttribute(reader.get(), "format"), "silodem");
    EXPECT_EQ(readStrings(reader.get(), "/walls/name"), (std::vector<std::string>{"floor", "ramp"}));
    expectSnapshot(reader.get(), "/snapshots/000000", 0.5, 50, ids, true);
    expectSeries(reader.get(), 2, 2);
  };
  {
    OutputFile output(parallel::Context(), path.string(), twoWalls());
    const Rows rows(1000 * rank_, static_cast<std::size_t>(rank_ + 1), true);
    output.appendSeries(seriesRow(0, 2));
    output.writeSnapshot(rows.at(0.5, 50));  // writes the pending series row too
    output.appendSeries(seriesRow(1, 2));
    output.flush();
    MPI_Barrier(MPI_COMM_WORLD);
    if (root()) {
      fs::copy_file(path, image);
      expectSoFar(image);
      expectSoFar(path);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    output.writeSnapshot(rows.at(0.75, 75));
  }
  if (!root()) return;
  Id file = openReadOnly(path);
  ASSERT_TRUE(file.valid());
  expectSnapshot(file.get(), "/snapshots/000001", 0.75, 75, ids, true);
}

TEST_F(OutputFileTest, CreatesParentFolders) {
  const fs::path path = dir_ / "a" / "b" / "c" / "run.h5";
  { OutputFile output(parallel::Context(), path.string(), twoWalls()); }
  if (root()) {
    EXPECT_TRUE(fs::is_regular_file(path));
  }
}

TEST_F(OutputFileTest, TruncatesAnExistingFile) {
  const fs::path path = dir_ / "again.h5";
  {
    OutputFile output(parallel::Context(), path.string(), twoWalls());
    output.appendSeries(seriesRow(0, 2));
  }
  { OutputFile output(parallel::Context(), path.string(), twoWalls()); }
  if (!root()) return;
  Id file = openReadOnly(path);
  ASSERT_TRUE(file.valid());
  expectSeries(file.get(), 0, 2);
}

TEST_F(OutputFileTest, ReportsAFolderItCannotCreate) {
  const fs::path blocker = dir_ / "blocker";
  if (root()) std::ofstream(blocker) << "a file where a folder should go";
  MPI_Barrier(MPI_COMM_WORLD);
  const fs::path path = blocker / "sub" / "run.h5";
  try {
    OutputFile output(parallel::Context(), path.string(), twoWalls());
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find("Not a directory"), std::string::npos) << message;
  }
}

TEST_F(OutputFileTest, ReportsAFileHdf5CannotCreate) {
  const fs::path path = dir_ / "a-folder";
  if (root()) fs::create_directories(path);
  MPI_Barrier(MPI_COMM_WORLD);
  try {
    OutputFile output(parallel::Context(), path.string(), twoWalls());
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find("creating the file"), std::string::npos) << message;
  }
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
}

TEST_F(OutputFileTest, RejectsBadInputOnEveryRank) {
  FileHeader bad = twoWalls();
  bad.wallVertices[1].pop_back();
  bad.wallVertices[1].pop_back();
  EXPECT_THROW(OutputFile(parallel::Context(), (dir_ / "bad.h5").string(), bad), std::runtime_error);

  const fs::path path = dir_ / "rejects.h5";
  {
    OutputFile output(parallel::Context(), path.string(), twoWalls());
    // One rank's spans disagree; every rank throws, and the file stays usable.
    Rows rows(10 * rank_, 2, true);
    if (rank_ == size_ - 1) rows.radius.pop_back();
    EXPECT_THROW(output.writeSnapshot(rows.at(0.0, 0)), std::runtime_error);
    EXPECT_EQ(output.snapshotCount(), 0);
    EXPECT_THROW(output.appendSeries(seriesRow(0, 1)), std::runtime_error);
    output.appendSeries(seriesRow(0, 2));
  }
  if (!root()) return;
  Id file = openReadOnly(path);
  ASSERT_TRUE(file.valid());
  expectSeries(file.get(), 1, 2);
}

// Ranks write different row counts, one of them none (rank 1 in the first snapshot, rank 0 in the
// second; in the third all write), across more than one chunk; every id must come back exactly once
// with its values.
TEST_F(OutputFileTest, RanksWriteDifferentRowCounts) {
  const fs::path path = dir_ / "ranks.h5";
  auto big = [](int rank) -> std::size_t { return rank == 1 ? 0 : 70001 + 1234 * static_cast<std::size_t>(rank); };
  auto small = [](int rank) -> std::size_t { return rank == 0 ? 0 : 5 + 2 * static_cast<std::size_t>(rank); };
  auto every = [](int rank) -> std::size_t { return 100 * static_cast<std::size_t>(rank + 1) + rank; };
  {
    OutputFile output(parallel::Context(), path.string(), twoWalls());
    const Rows rows0(10000000ull * rank_ + 1, big(rank_), true);
    output.writeSnapshot(rows0.at(0.0, 0));
    const Rows rows1(10000000ull * rank_ + 2, small(rank_), rank_ % 2 == 0);  // some ranks without spin
    // A span-less rank passes empty angular velocity; the writer must still agree across ranks.
    output.writeSnapshot(rows1.at(1.0, 1000));
    const Rows rows2(10000000ull * rank_ + 3, every(rank_), true);
    output.writeSnapshot(rows2.at(2.0, 2000));
    output.appendSeries(seriesRow(0, 2));
  }
  if (!root()) return;
  Id file = openReadOnly(path);
  ASSERT_TRUE(file.valid());
  std::vector<ParticleId> ids0, ids2;
  for (int r = 0; r < size_; ++r) {
    const Rows rows0(10000000ull * r + 1, big(r), true), rows2(10000000ull * r + 3, every(r), true);
    ids0.insert(ids0.end(), rows0.id.begin(), rows0.id.end());
    ids2.insert(ids2.end(), rows2.id.begin(), rows2.id.end());
  }
  expectSnapshot(file.get(), "/snapshots/000000", 0.0, 0, ids0, true);
  expectSnapshot(file.get(), "/snapshots/000002", 2.0, 2000, ids2, true);
  // Snapshot 1 mixes ranks with and without spin, so check ids and positions only.
  std::size_t total1 = 0;
  for (int r = 0; r < size_; ++r) total1 += small(r);
  const auto id = readAll<std::uint64_t>(file.get(), "/snapshots/000001/id", H5T_NATIVE_UINT64);
  const auto position = readDoubles(file.get(), "/snapshots/000001/position");
  ASSERT_EQ(id.size(), total1);
  std::map<ParticleId, int> seen;
  for (std::size_t row = 0; row < id.size(); ++row) {
    ++seen[id[row]];
    for (int c = 0; c < 3; ++c) EXPECT_EQ(position[row * 3 + c], positionOf(id[row])[c]);
  }
  for (int r = 0; r < size_; ++r) {
    const Rows rows1(10000000ull * r + 2, small(r), false);
    for (ParticleId p : rows1.id) EXPECT_EQ(seen[p], 1) << p;
  }
  expectSeries(file.get(), 1, 2);  // one row, not one per rank
}

}  // namespace
}  // namespace silodem::io
