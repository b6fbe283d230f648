#include "silodem/io/output.hpp"

#include "hdf5_handle.hpp"
#include "silodem/io/xdmf.hpp"

#include <hdf5.h>
#include "silodem/parallel/mpi_communicator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace silodem::io {
namespace {

// Rows of Vec3 go to HDF5 straight from the caller's memory as (N, 3) float64.
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

// Snapshot datasets are written once, whole, so they need neither chunking nor extension; they are
// chunked anyway (whole rows, at most 65536 of them: 1.5 MiB for an (N, 3) float64 dataset) so that a
// reader taking a few particles touches few chunks and h5repack can compress a finished run without
// changing the layout. Collective I/O writes all of a rank's chunks in one MPI-IO call, so chunking
// costs the writer little.
constexpr hsize_t snapshotChunkRows = 65536;
// Series datasets grow by appended rows; one full buffer fills one chunk.
constexpr hsize_t seriesChunkRows = OutputFile::seriesBufferRows;
// Keeps a wall_force chunk near 1 MiB (HDF5's default chunk cache) when there are many walls.
constexpr hsize_t seriesChunkDoubles = 131072;

std::size_t longest(const std::vector<std::string>& names) {
  std::size_t length = 0;
  for (const auto& name : names) length = std::max(length, name.size());
  return length;
}

// Names packed into one block of fixed-width, null-padded cells.
std::vector<char> packStrings(const std::vector<std::string>& names, std::size_t width) {
  std::vector<char> cells(names.size() * width, '\0');
  for (std::size_t i = 0; i < names.size(); ++i) std::copy(names[i].begin(), names[i].end(), cells.begin() + i * width);
  return cells;
}

// What rank 0 said went wrong, on every rank, so all throw together instead of some waiting forever.
std::string broadcastError(std::string error, int rank, MPI_Comm comm) {
  int length = rank == 0 ? static_cast<int>(error.size()) : 0;
  MPI_Bcast(&length, 1, MPI_INT, 0, comm);
  error.resize(static_cast<std::size_t>(length));
  if (length > 0) MPI_Bcast(error.data(), length, MPI_CHAR, 0, comm);
  return error;
}

}  // namespace

struct OutputFile::Impl {
  MPI_Comm comm;
  std::string path;
  std::string xdmfPath;  // beside the file: same name, .xdmf
  std::vector<XdmfSnapshot> xdmfSnapshots;
  XdmfWalls xdmfWalls;
  int rank = 0;
  std::size_t wallCount = 0;
  std::vector<std::size_t> wallCorners;  // each wall's vertex count (3 or 4)
  int snapshotCount = 0;
  hsize_t seriesRows = 0;  // rows already in the series datasets
  std::vector<SeriesRow> pending;

  // Declared before what lives inside it, so the file closes last.
  Handle file;
  Handle collective;  // dataset transfer: collective MPI-IO
  Handle snapshots;
  // A series dataset: `shape` values per row, filled from a row by `values`.
  struct SeriesColumn {
    std::string name;
    bool integer = false;
    std::vector<hsize_t> shape;  // per row
    std::function<void(const SeriesRow&, double*)> doubles;
    std::function<void(const SeriesRow&, std::int64_t*)> integers;
    Handle dataset;
    hsize_t perRow() const {
      hsize_t n = 1;
      for (hsize_t d : shape) n *= d;
      return n;
    }
  };
  std::vector<SeriesColumn> columns;
  std::size_t stressBins = 0;
  std::size_t mapCells = 0;  // walls x map rows x map columns
  std::size_t sensorCount = 0, sensorBins = 0;

  [[noreturn]] void fail(const std::string& what) const { throwHdf5Failure("output file '" + path + "'", what); }
  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) fail(what);
    return id;
  }

  Impl(MPI_Comm communicator, const std::string& filePath, const FileHeader& header)
      : comm(communicator), path(filePath) {
    MPI_Comm_rank(comm, &rank);
    xdmfPath = std::filesystem::path(path).replace_extension(".xdmf").string();
    // Failures come back as return values and become exceptions; no stack dumps on stderr.
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);

    if (header.wallVertices.size() != header.wallNames.size())
      throw std::runtime_error("output file '" + path + "': " + std::to_string(header.wallNames.size()) +
                               " wall names but " + std::to_string(header.wallVertices.size()) + " vertex lists");
    for (std::size_t w = 0; w < header.wallVertices.size(); ++w)
      if (header.wallVertices[w].size() != 3 && header.wallVertices[w].size() != 4)
        throw std::runtime_error("output file '" + path + "': wall '" + header.wallNames[w] + "' has " +
                                 std::to_string(header.wallVertices[w].size()) + " vertices, not 3 or 4");
    describeWalls(header);

    createParentFolders();

    const Handle access = collectiveFileAccess(comm);
    check(access.get(), "creating the file access list");
    file =
        Handle(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()), "creating the file"), H5Fclose);

    collective = collectiveTransfer();
    check(collective.get(), "creating the collective transfer list");

    writeHeader(header);
    snapshots =
        Handle(check(H5Gcreate2(file.get(), "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating /snapshots"),
               H5Gclose);
    defineSeries(header);
    createSeries();
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing the header");
  }

  Impl(MPI_Comm communicator, const std::string& filePath, const FileHeader& header, OutputFile::Resume resume)
      : comm(communicator), path(filePath) {
    MPI_Comm_rank(comm, &rank);
    xdmfPath = std::filesystem::path(path).replace_extension(".xdmf").string();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    describeWalls(header);
    int exists = std::filesystem::exists(path) ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &exists, 1, MPI_INT, MPI_MIN, comm);
    if (!exists)
      throw std::runtime_error("output file '" + path +
                               "': missing; a restart continues the run's output file, so "
                               "keep it next to the checkpoint");
    const Handle access = collectiveFileAccess(comm);
    check(access.get(), "creating the file access list");
    file =
        Handle(check(H5Fopen(path.c_str(), H5F_ACC_RDWR, access.get()), "opening the file to continue it"), H5Fclose);
    collective = collectiveTransfer();
    check(collective.get(), "creating the collective transfer list");
    snapshots = Handle(check(H5Gopen2(file.get(), "snapshots", H5P_DEFAULT), "opening /snapshots"), H5Gclose);
    defineSeries(header);
    for (auto& c : columns) {
      const std::string name = "/series/" + c.name;
      c.dataset = Handle(check(H5Dopen2(file.get(), name.c_str(), H5P_DEFAULT), "opening " + name), H5Dclose);
      Handle space(check(H5Dget_space(c.dataset.get()), name), H5Sclose);
      std::array<hsize_t, largestRowRank> dims{};
      const int rankCount = H5Sget_simple_extent_ndims(space.get());
      if (rankCount != static_cast<int>(c.shape.size()) + 1 || rankCount > largestRowRank)
        fail(name + " has another shape than this scene writes");
      check(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr), name);
      if (dims[0] < resume.seriesRows)
        throw std::runtime_error("output file '" + path + "': " + name + " has " + std::to_string(dims[0]) +
                                 " rows, fewer than the checkpoint's " + std::to_string(resume.seriesRows));
      std::vector<hsize_t> cut{resume.seriesRows};
      cut.insert(cut.end(), c.shape.begin(), c.shape.end());
      check(H5Dset_extent(c.dataset.get(), cut.data()), "cutting " + name + " back to the checkpoint");
    }
    seriesRows = resume.seriesRows;
    // Snapshots written after the checkpoint go; the ones before describe the run as it was.
    for (int k = resume.snapshotCount;; ++k) {
      char name[16];
      std::snprintf(name, sizeof name, "%06d", k);
      if (H5Lexists(snapshots.get(), name, H5P_DEFAULT) <= 0) break;
      check(H5Ldelete(snapshots.get(), name, H5P_DEFAULT), std::string("deleting /snapshots/") + name);
    }
    for (int k = 0; k < resume.snapshotCount; ++k) {
      char name[16];
      std::snprintf(name, sizeof name, "%06d", k);
      Handle group(check(H5Gopen2(snapshots.get(), name, H5P_DEFAULT), std::string("opening /snapshots/") + name),
                   H5Gclose);
      XdmfSnapshot entry;
      entry.group = std::string("/snapshots/") + name;
      Handle attribute(check(H5Aopen(group.get(), "time", H5P_DEFAULT), "reading " + entry.group + " time"), H5Aclose);
      check(H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &entry.time), "reading " + entry.group + " time");
      Handle ids(check(H5Dopen2(group.get(), "id", H5P_DEFAULT), "opening " + entry.group + "/id"), H5Dclose);
      Handle space(check(H5Dget_space(ids.get()), entry.group), H5Sclose);
      hsize_t count = 0;
      check(H5Sget_simple_extent_dims(space.get(), &count, nullptr), entry.group);
      entry.count = count;
      entry.contacts = H5Lexists(group.get(), "contacts", H5P_DEFAULT) > 0;
      if (entry.contacts) {
        Handle nodes(check(H5Dopen2(group.get(), "contacts/line_nodes", H5P_DEFAULT),
                           "opening " + entry.group + "/contacts/line_nodes"),
                     H5Dclose);
        Handle nodeSpace(check(H5Dget_space(nodes.get()), entry.group), H5Sclose);
        hsize_t dims[2] = {0, 0};
        check(H5Sget_simple_extent_dims(nodeSpace.get(), dims, nullptr), entry.group);
        entry.contactLines = dims[0];
      }
      entry.movingWalls = H5Lexists(group.get(), "wall_points", H5P_DEFAULT) > 0;
      entry.wallLoads = H5Lexists(group.get(), "wall_mean_pressure", H5P_DEFAULT) > 0;
      xdmfSnapshots.push_back(entry);
    }
    snapshotCount = resume.snapshotCount;
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing the file");
    writeXdmfFile();
  }

  void writeXdmfFile() {
    std::string error;
    if (rank == 0) try {
        writeXdmf(xdmfPath, std::filesystem::path(path).filename().string(), xdmfWalls, xdmfSnapshots);
      } catch (const std::exception& e) {
        error = e.what();
      }
    error = broadcastError(error, rank, comm);
    if (!error.empty()) throw std::runtime_error(error);
  }

  void describeWalls(const FileHeader& header) {
    wallCount = header.wallNames.size();
    wallCorners.clear();
    xdmfWalls = {wallCount, 0, 0};
    for (const auto& vertices : header.wallVertices) {
      wallCorners.push_back(vertices.size());
      xdmfWalls.points += vertices.size();
      xdmfWalls.cellEntries += 1 + vertices.size();
    }
  }

  // (W, 4, 3) vertices, a triangle's 4th row unused, as the (V, 3) points of the walls' cells.
  std::vector<double> wallPoints(const double* vertices) const {
    std::vector<double> points;
    for (std::size_t w = 0; w < wallCount; ++w)
      points.insert(points.end(), vertices + w * 12, vertices + w * 12 + 3 * wallCorners[w]);
    return points;
  }

  void createParentFolders() {
    std::string error;
    if (rank == 0) {
      const std::filesystem::path parent = std::filesystem::path(path).parent_path();
      std::error_code code;
      if (!parent.empty()) std::filesystem::create_directories(parent, code);
      if (code) error = "cannot create folder '" + parent.string() + "': " + code.message();
    }
    error = broadcastError(error, rank, comm);
    if (!error.empty()) throw std::runtime_error("output file '" + path + "': " + error);
  }

  // A dataset of `dims` (max dims `maxDims`, chunked as `chunk`) that the writer fills completely, so
  // HDF5 need not write fill values first.
  Handle createDataset(hid_t parent, const char* name, hid_t type, const std::vector<hsize_t>& dims,
                       const std::vector<hsize_t>& maxDims, const std::vector<hsize_t>& chunk) {
    const std::string what = std::string("creating dataset ") + name;
    const int rankCount = static_cast<int>(dims.size());
    Handle space(check(H5Screate_simple(rankCount, dims.data(), maxDims.data()), what), H5Sclose);
    Handle create(check(H5Pcreate(H5P_DATASET_CREATE), what), H5Pclose);
    check(H5Pset_chunk(create.get(), rankCount, chunk.data()), what);
    check(H5Pset_fill_time(create.get(), H5D_FILL_TIME_NEVER), what);
    return Handle(check(H5Dcreate2(parent, name, type, space.get(), H5P_DEFAULT, create.get(), H5P_DEFAULT), what),
                  H5Dclose);
  }

  // Collective; see writeRowSlab.
  void writeRows(hid_t dataset, hid_t memoryType, const void* data, hsize_t offset, hsize_t rows,
                 const std::string& what) {
    if (!writeRowSlab(dataset, memoryType, data, offset, rows, collective.get())) fail(what);
  }

  void writeAttribute(hid_t object, const char* name, hid_t fileType, hid_t memoryType, const void* value) {
    const std::string what = std::string("writing attribute ") + name;
    Handle space(check(H5Screate(H5S_SCALAR), what), H5Sclose);
    Handle attribute(check(H5Acreate2(object, name, fileType, space.get(), H5P_DEFAULT, H5P_DEFAULT), what), H5Aclose);
    check(H5Awrite(attribute.get(), memoryType, value), what);
  }

  // Header datasets hold the same values on every rank; rank 0 writes them, the others select none.
  void writeNames(hid_t parent, const char* name, const std::vector<std::string>& names) {
    const std::string what = std::string("writing ") + name;
    const std::size_t width = std::max<std::size_t>(longest(names), 1);
    Handle type = makeStringType(width);
    if (type.get() < 0) fail(what);
    const hsize_t count = names.size();
    Handle dataset = createDataset(parent, name, type.get(), {count}, {count}, {std::max<hsize_t>(count, 1)});
    const std::vector<char> cells = packStrings(names, width);
    writeRows(dataset.get(), type.get(), cells.data(), 0, rank == 0 ? count : 0, what);
  }

  void writeHeader(const FileHeader& header) {
    Handle formatType = makeStringType(7);
    if (formatType.get() < 0) fail("writing attribute format");
    writeAttribute(file.get(), "format", formatType.get(), formatType.get(), "silodem");
    const int version = 1;
    writeAttribute(file.get(), "format_version", H5T_STD_I32LE, H5T_NATIVE_INT, &version);

    Handle materials(
        check(H5Gcreate2(file.get(), "materials", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating /materials"),
        H5Gclose);
    writeNames(materials.get(), "name", header.materialNames);

    Handle walls(check(H5Gcreate2(file.get(), "walls", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating /walls"),
                 H5Gclose);
    writeNames(walls.get(), "name", header.wallNames);
    const hsize_t w = wallCount;
    std::vector<double> vertices(wallCount * 4 * 3, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t i = 0; i < wallCount; ++i)
      for (std::size_t v = 0; v < header.wallVertices[i].size(); ++v)
        for (std::size_t c = 0; c < 3; ++c) vertices[(i * 4 + v) * 3 + c] = header.wallVertices[i][v][c];
    Handle dataset =
        createDataset(walls.get(), "vertices", H5T_IEEE_F64LE, {w, 4, 3}, {w, 4, 3}, {std::max<hsize_t>(w, 1), 4, 3});
    writeRows(dataset.get(), H5T_NATIVE_DOUBLE, vertices.data(), 0, rank == 0 ? w : 0, "writing /walls/vertices");
    // The walls as XDMF cells (ParaView draws them): their points, per wall the XDMF cell type (4 a
    // triangle, 5 a quadrilateral) and its points' indices, and each wall's index as cell data.
    const std::vector<double> points = wallPoints(vertices.data());
    writeVector(walls.get(), "points", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, points.data(), {xdmfWalls.points, 3});
    std::vector<std::int64_t> cells;
    std::vector<std::int32_t> index;
    std::int64_t next = 0;
    for (std::size_t i = 0; i < wallCount; ++i) {
      cells.push_back(wallCorners[i] == 3 ? 4 : 5);
      for (std::size_t v = 0; v < wallCorners[i]; ++v) cells.push_back(next++);
      index.push_back(static_cast<std::int32_t>(i));
    }
    writeVector(walls.get(), "cells", H5T_STD_I64LE, H5T_NATIVE_INT64, cells.data(), {cells.size()});
    writeVector(walls.get(), "index", H5T_STD_I32LE, H5T_NATIVE_INT32, index.data(), {w});
    if (header.wallMaterial.size() == wallCount)
      writeVector(walls.get(), "material", H5T_STD_I32LE, H5T_NATIVE_INT32, header.wallMaterial.data(), {w});
    if (!header.servoNames.empty()) writeNames(walls.get(), "servo_name", header.servoNames);
    if (header.materialDensity.size() == header.materialNames.size())
      writeVector(materials.get(), "density", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, header.materialDensity.data(),
                  {header.materialDensity.size()});

    Handle contacts(
        check(H5Gcreate2(file.get(), "contacts", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating /contacts"),
        H5Gclose);
    const hsize_t c = header.contactBetween.size();
    writeVector(contacts.get(), "between", H5T_STD_I32LE, H5T_NATIVE_INT32, header.contactBetween.data(), {c, 2});
    writeVector(contacts.get(), "friction", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, header.contactFriction.data(), {c});

    if (!header.sensorNames.empty()) {
      Handle sensors(
          check(H5Gcreate2(file.get(), "sensors", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating /sensors"), H5Gclose);
      const hsize_t s = header.sensorNames.size(), bins = header.sensorProfileBins;
      writeNames(sensors.get(), "name", header.sensorNames);
      std::vector<double> vertices, across;
      for (const Vec3& v : header.sensorVertices) vertices.insert(vertices.end(), {v.x(), v.y(), v.z()});
      for (const Vec3& v : header.sensorAcross) across.insert(across.end(), {v.x(), v.y(), v.z()});
      writeVector(sensors.get(), "vertices", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, vertices.data(), {s, 4, 3});
      writeVector(sensors.get(), "profile_axis", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, across.data(), {s, 3});
      writeVector(sensors.get(), "profile_edges", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, header.sensorProfileEdges.data(),
                  {s, bins + 1});
    }

    if (!header.stressBinEdges.empty()) {
      Handle stress(
          check(H5Gcreate2(file.get(), "wall_stress", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating /wall_stress"),
          H5Gclose);
      const hsize_t edges = header.stressBinEdges.size();
      writeVector(stress.get(), "bin_edges", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, header.stressBinEdges.data(), {edges});
      writeVector(stress.get(), "wall_area", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, header.stressWallArea.data(),
                  {w, edges - 1});
      writeVector(stress.get(), "profile_walls", H5T_STD_I32LE, H5T_NATIVE_INT32, header.stressProfileWalls.data(),
                  {header.stressProfileWalls.size()});
      writeAttribute(stress.get(), "window", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &header.stressWindow);
      if (header.mapRows > 0) {
        const hsize_t rows = header.mapRows, columns = header.mapColumns;
        writeAttribute(stress.get(), "map_rows", H5T_STD_I32LE, H5T_NATIVE_INT32, &header.mapRows);
        writeAttribute(stress.get(), "map_columns", H5T_STD_I32LE, H5T_NATIVE_INT32, &header.mapColumns);
        writeVector(stress.get(), "map_area", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, header.mapArea.data(),
                    {w, rows, columns});
        const auto flat = [](const std::vector<Vec3>& vectors) {
          std::vector<double> out;
          for (const Vec3& v : vectors) out.insert(out.end(), {v.x(), v.y(), v.z()});
          return out;
        };
        const auto origin = flat(header.mapOrigin), across = flat(header.mapAcross), up = flat(header.mapUp);
        writeVector(stress.get(), "map_origin", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, origin.data(), {w, 3});
        writeVector(stress.get(), "map_across_axis", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, across.data(), {w, 3});
        writeVector(stress.get(), "map_up_axis", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, up.data(), {w, 3});
        writeVector(stress.get(), "map_across_range", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, header.mapAcrossRange.data(),
                    {w, 2});
        writeVector(stress.get(), "map_up_range", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, header.mapUpRange.data(), {w, 2});
      }
    }
  }

  // A fixed-size header dataset of `dims`, written by rank 0.
  void writeVector(hid_t parent, const char* name, hid_t fileType, hid_t memoryType, const void* data,
                   const std::vector<hsize_t>& dims) {
    std::vector<hsize_t> chunk;
    for (hsize_t d : dims) chunk.push_back(std::max<hsize_t>(d, 1));
    Handle dataset = createDataset(parent, name, fileType, dims, dims, chunk);
    static const double nothing = 0.0;
    writeRows(dataset.get(), memoryType, data ? data : &nothing, 0, rank == 0 ? dims[0] : 0,
              std::string("writing ") + name);
  }

  void defineSeries(const FileHeader& header) {
    const hsize_t w = wallCount;
    auto integerColumn = [&](const char* name, std::int64_t SeriesRow::*field) {
      SeriesColumn c;
      c.name = name;
      c.integer = true;
      c.integers = [field](const SeriesRow& row, std::int64_t* out) { *out = row.*field; };
      columns.push_back(std::move(c));
    };
    auto doubleColumn = [&](const char* name, std::vector<hsize_t> shape,
                            std::function<void(const SeriesRow&, double*)> values) {
      SeriesColumn c;
      c.name = name;
      c.shape = std::move(shape);
      c.doubles = std::move(values);
      columns.push_back(std::move(c));
    };
    auto scalar = [](double SeriesRow::*field) {
      return [field](const SeriesRow& row, double* out) { *out = row.*field; };
    };
    auto vectors = [](std::vector<Vec3> SeriesRow::*field) {
      return [field](const SeriesRow& row, double* out) {
        for (const Vec3& v : row.*field)
          for (int c = 0; c < 3; ++c) *out++ = v[c];
      };
    };
    auto list = [](std::vector<double> SeriesRow::*field) {
      return [field](const SeriesRow& row, double* out) { std::copy((row.*field).begin(), (row.*field).end(), out); };
    };
    doubleColumn("time", {}, scalar(&SeriesRow::time));
    integerColumn("step", &SeriesRow::step);
    integerColumn("particle_count", &SeriesRow::particleCount);
    integerColumn("contact_count", &SeriesRow::contactCount);
    integerColumn("removed_count", &SeriesRow::removedCount);
    doubleColumn("kinetic_energy", {}, scalar(&SeriesRow::kineticEnergy));
    doubleColumn("wall_force", {w, 3}, vectors(&SeriesRow::wallForce));
    doubleColumn("removed_mass", {}, scalar(&SeriesRow::removedMass));
    doubleColumn("wall_normal_force", {w}, list(&SeriesRow::wallNormalForce));
    doubleColumn("wall_friction_force", {w, 3}, vectors(&SeriesRow::wallFrictionForce));
    if (header.movingWalls) doubleColumn("wall_displacement", {w, 3}, vectors(&SeriesRow::wallDisplacement));
    if (!header.servoNames.empty()) {
      const hsize_t s = header.servoNames.size();
      doubleColumn("servo_target", {s}, list(&SeriesRow::servoTarget));
      doubleColumn("servo_force", {s}, list(&SeriesRow::servoForce));
    }
    if (!header.stressBinEdges.empty()) {
      const hsize_t b = header.stressBinEdges.size() - 1;
      stressBins = b;
      doubleColumn("wall_pressure", {w, b}, list(&SeriesRow::wallPressure));
      doubleColumn("wall_shear", {w, b}, list(&SeriesRow::wallShear));
      doubleColumn("silo_wall_pressure", {b}, list(&SeriesRow::siloPressure));
      doubleColumn("silo_wall_shear", {b}, list(&SeriesRow::siloShear));
      doubleColumn("wall_mean_pressure", {w}, list(&SeriesRow::wallMeanPressure));
      doubleColumn("wall_mean_shear", {w}, list(&SeriesRow::wallMeanShear));
    }
    if (!header.sensorNames.empty()) {
      const hsize_t s = header.sensorNames.size(), bins = header.sensorProfileBins;
      sensorCount = s;
      sensorBins = bins;
      doubleColumn("sensor_mass", {s}, list(&SeriesRow::sensorMass));
      doubleColumn("sensor_total_mass", {s}, list(&SeriesRow::sensorTotalMass));
      SeriesColumn crossings;
      crossings.name = "sensor_crossings";
      crossings.shape = {s, 2};
      crossings.integer = true;
      crossings.integers = [](const SeriesRow& row, std::int64_t* out) {
        std::copy(row.sensorCrossings.begin(), row.sensorCrossings.end(), out);
      };
      columns.push_back(std::move(crossings));
      doubleColumn("sensor_velocity", {s, 3}, list(&SeriesRow::sensorVelocity));
      doubleColumn("sensor_profile_mass", {s, bins}, list(&SeriesRow::sensorProfileMass));
      doubleColumn("sensor_profile_speed", {s, bins}, list(&SeriesRow::sensorProfileSpeed));
    }
    if (header.mapRows > 0) {
      const hsize_t rows = header.mapRows, columns = header.mapColumns;
      mapCells = w * rows * columns;
      doubleColumn("wall_map_pressure", {w, rows, columns}, list(&SeriesRow::mapPressure));
      doubleColumn("wall_map_pressure_max", {w, rows, columns}, list(&SeriesRow::mapPressureMax));
      doubleColumn("wall_map_pressure_std", {w, rows, columns}, list(&SeriesRow::mapPressureStd));
      doubleColumn("wall_map_shear", {w, rows, columns, 2}, list(&SeriesRow::mapShear));
      doubleColumn("wall_map_friction_ratio", {w, rows, columns}, list(&SeriesRow::mapFrictionRatio));
    }
  }

  void createSeries() {
    Handle series(check(H5Gcreate2(file.get(), "series", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating /series"),
                  H5Gclose);
    for (auto& c : columns) {
      std::vector<hsize_t> dims{0}, maxDims{H5S_UNLIMITED}, chunk;
      const hsize_t perRow = std::max<hsize_t>(c.perRow(), 1);
      chunk.push_back(std::clamp<hsize_t>(seriesChunkDoubles / perRow, 1, seriesChunkRows));
      for (hsize_t d : c.shape) {
        dims.push_back(d);
        maxDims.push_back(d);
        chunk.push_back(std::max<hsize_t>(d, 1));
      }
      c.dataset =
          createDataset(series.get(), c.name.c_str(), c.integer ? H5T_STD_I64LE : H5T_IEEE_F64LE, dims, maxDims, chunk);
    }
  }

  void writeSnapshot(const SnapshotRows& rows) {
    const std::size_t n = rows.columns.empty() ? 0 : rows.columns.front().rows;
    const bool consistent = !rows.columns.empty() && std::all_of(rows.columns.begin(), rows.columns.end(),
                                                                 [&](const ParticleColumn& c) { return c.rows == n; });
    // One reduction gives the global row count and whether any rank passed bad spans, so that either all
    // ranks write or all throw.
    std::array<std::int64_t, 2> local{static_cast<std::int64_t>(n), consistent ? 0 : 1}, global{};
    MPI_Allreduce(local.data(), global.data(), 2, MPI_INT64_T, MPI_SUM, comm);
    if (global[1] != 0)
      throw std::runtime_error("output file '" + path + "': snapshot at step " + std::to_string(rows.step) +
                               " has spans of different lengths on " + std::to_string(global[1]) + " rank(s)");
    std::uint64_t mine = n, offset = 0;
    MPI_Exscan(&mine, &offset, 1, MPI_UINT64_T, MPI_SUM, comm);
    if (rank == 0) offset = 0;  // MPI_Exscan leaves rank 0's result undefined
    const hsize_t total = static_cast<hsize_t>(global[0]);

    char name[16];
    std::snprintf(name, sizeof name, "%06d", snapshotCount);
    const std::string where = std::string("/snapshots/") + name;
    Handle group(check(H5Gcreate2(snapshots.get(), name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating " + where),
                 H5Gclose);
    writeAttribute(group.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &rows.time);
    writeAttribute(group.get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &rows.step);

    XdmfSnapshot entry{where, rows.time, static_cast<std::uint64_t>(total)};
    const hsize_t chunk = std::clamp<hsize_t>(total, 1, snapshotChunkRows);
    auto write = [&](const char* dataset, hid_t fileType, hid_t memoryType, bool vector, const void* data) {
      Handle handle = vector ? createDataset(group.get(), dataset, fileType, {total, 3}, {total, 3}, {chunk, 3})
                             : createDataset(group.get(), dataset, fileType, {total}, {total}, {chunk});
      writeRows(handle.get(), memoryType, data, offset, n, "writing " + where + "/" + dataset);
    };
    for (const ParticleColumn& c : rows.columns) {
      const bool vector = c.components == 3;
      switch (c.type) {
        case ParticleColumn::Type::UInt64: {
          const std::vector<std::uint64_t> zeros(c.data ? 0 : n * c.components, 0);
          write(c.name.c_str(), H5T_STD_U64LE, H5T_NATIVE_UINT64, vector, c.data ? c.data : zeros.data());
          break;
        }
        case ParticleColumn::Type::Float64: {
          const std::vector<double> zeros(c.data ? 0 : n * c.components, 0.0);
          write(c.name.c_str(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, vector, c.data ? c.data : zeros.data());
          break;
        }
        case ParticleColumn::Type::Int32: {
          const std::vector<std::int32_t> zeros(c.data ? 0 : n * c.components, 0);
          write(c.name.c_str(), H5T_STD_I32LE, H5T_NATIVE_INT32, vector, c.data ? c.data : zeros.data());
          break;
        }
      }
    }
    const std::vector<std::int32_t> owner(n, rows.rank);
    write("rank", H5T_STD_I32LE, H5T_NATIVE_INT32, false, owner.data());
    // Each row's own index: the XDMF's vertex cells (ParaView draws points only as cells).
    std::vector<std::int64_t> vertex(n);
    for (std::size_t k = 0; k < n; ++k) vertex[k] = static_cast<std::int64_t>(offset + k);
    write("vertex", H5T_STD_I64LE, H5T_NATIVE_INT64, false, vertex.data());
    if (rows.contacts) {
      if (rows.contactCount.size() != n)
        throw std::runtime_error("output file '" + path + "': snapshot at step " + std::to_string(rows.step) +
                                 " has a contact count span of the wrong length");
      write("contact_count", H5T_STD_I32LE, H5T_NATIVE_INT32, false, rows.contactCount.data());
      entry.contacts = true;
      entry.contactLines = writeContacts(group.get(), *rows.contacts, where);
    }
    if (rows.domains) writeDomains(group.get(), *rows.domains, where);
    writeGathered(group.get(), "wall_active", H5T_STD_I32LE, H5T_NATIVE_INT32, {}, rows.wallActive.data(),
                  rank == 0 ? rows.wallActive.size() : 0, where);
    if (!rows.wallVertices.empty()) {
      if (rows.wallVertices.size() != 12 * wallCount)
        throw std::runtime_error("output file '" + path + "': snapshot at step " + std::to_string(rows.step) +
                                 " has wall vertices of the wrong length");
      writeGathered(group.get(), "wall_vertices", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {4, 3}, rows.wallVertices.data(),
                    rank == 0 ? wallCount : 0, where);
      const std::vector<double> points = wallPoints(rows.wallVertices.data());
      writeGathered(group.get(), "wall_points", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3}, points.data(),
                    rank == 0 ? xdmfWalls.points : 0, where);
      entry.movingWalls = true;
    }
    if (!rows.wallMeanPressure.empty()) {
      if (rows.wallMeanPressure.size() != wallCount || rows.wallMeanShear.size() != wallCount)
        throw std::runtime_error("output file '" + path + "': snapshot at step " + std::to_string(rows.step) +
                                 " has wall loads of the wrong length");
      for (const auto& [name, values] : {std::pair{"wall_mean_pressure", rows.wallMeanPressure},
                                         std::pair{"wall_mean_shear", rows.wallMeanShear}})
        writeGathered(group.get(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, values.data(),
                      rank == 0 ? wallCount : 0, where);
      entry.wallLoads = true;
    }
    group.reset();
    ++snapshotCount;
    xdmfSnapshots.push_back(entry);

    // The series up to this snapshot goes to disk with it.
    writePendingSeries();
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing " + where);
    writeXdmfFile();
  }

  // Rows from every rank, each rank's after the lower ranks': `rowShape` is a row's extent (empty: a
  // scalar per row). Collective.
  void writeGathered(hid_t parent, const char* name, hid_t fileType, hid_t memoryType, std::vector<hsize_t> rowShape,
                     const void* data, std::uint64_t rows, const std::string& where) {
    std::uint64_t total = 0, offset = 0;
    MPI_Allreduce(&rows, &total, 1, MPI_UINT64_T, MPI_SUM, comm);
    MPI_Exscan(&rows, &offset, 1, MPI_UINT64_T, MPI_SUM, comm);
    if (rank == 0) offset = 0;
    std::vector<hsize_t> dims{total}, chunk{std::clamp<hsize_t>(total, 1, snapshotChunkRows)};
    dims.insert(dims.end(), rowShape.begin(), rowShape.end());
    chunk.insert(chunk.end(), rowShape.begin(), rowShape.end());
    Handle handle = createDataset(parent, name, fileType, dims, dims, chunk);
    writeRows(handle.get(), memoryType, data, offset, rows, "writing " + where + "/" + name);
  }

  // Returns the contact lines: pair and wall contacts over all ranks.
  std::uint64_t writeContacts(hid_t snapshot, const SnapshotContacts& c, const std::string& snapshotPath) {
    const std::string where = snapshotPath + "/contacts";
    Handle group(check(H5Gcreate2(snapshot, "contacts", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating " + where),
                 H5Gclose);
    const hid_t g = group.get();
    const std::uint64_t pairs = c.pairId.size(), walls = c.wallParticleId.size();
    writeGathered(g, "pair_id", H5T_STD_U64LE, H5T_NATIVE_UINT64, {2}, c.pairId.data(), pairs, where);
    writeGathered(g, "pair_position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {2, 3}, c.pairPosition.data(), pairs, where);
    writeGathered(g, "pair_radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {2}, c.pairRadius.data(), pairs, where);
    writeGathered(g, "pair_normal_force", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, c.pairNormalForce.data(), pairs,
                  where);
    writeGathered(g, "wall_particle_id", H5T_STD_U64LE, H5T_NATIVE_UINT64, {}, c.wallParticleId.data(), walls, where);
    writeGathered(g, "wall", H5T_STD_I32LE, H5T_NATIVE_INT32, {}, c.wall.data(), walls, where);
    writeGathered(g, "wall_centre", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3}, c.wallCentre.data(), walls, where);
    writeGathered(g, "wall_radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, c.wallRadius.data(), walls, where);
    writeGathered(g, "wall_point", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3}, c.wallPoint.data(), walls, where);
    writeGathered(g, "wall_normal_force", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, c.wallNormalForce.data(), walls,
                  where);
    return writeContactLines(g, c, where);
  }

  // The contacts as XDMF lines (ParaView draws them): line k is pair row k for k < P, wall row k - P
  // after, so each rank writes its pairs' lines where its pair rows are and its wall lines P further.
  std::uint64_t writeContactLines(hid_t g, const SnapshotContacts& c, const std::string& where) {
    std::array<std::uint64_t, 2> mine{c.pairId.size(), c.wallParticleId.size()}, total{}, offset{};
    MPI_Allreduce(mine.data(), total.data(), 2, MPI_UINT64_T, MPI_SUM, comm);
    MPI_Exscan(mine.data(), offset.data(), 2, MPI_UINT64_T, MPI_SUM, comm);
    if (rank == 0) offset = {0, 0};
    const std::uint64_t lines = total[0] + total[1];
    const hsize_t chunk = std::clamp<hsize_t>(lines, 1, snapshotChunkRows);
    // One dataset of `rowsPerLine` rows of `width` values per line: this rank's pair lines, then its wall lines.
    auto write = [&](const char* name, hid_t fileType, hid_t memoryType, hsize_t rowsPerLine, hsize_t width,
                     const void* pairRows, const void* wallRows) {
      const std::string what = "writing " + where + "/" + name;
      std::vector<hsize_t> dims{lines * rowsPerLine}, chunks{chunk * rowsPerLine};
      if (width > 1) {
        dims.push_back(width);
        chunks.push_back(width);
      }
      Handle dataset = createDataset(g, name, fileType, dims, dims, chunks);
      writeRows(dataset.get(), memoryType, pairRows, offset[0] * rowsPerLine, mine[0] * rowsPerLine, what);
      writeRows(dataset.get(), memoryType, wallRows, (total[0] + offset[1]) * rowsPerLine, mine[1] * rowsPerLine, what);
    };
    const std::size_t P = mine[0], Q = mine[1];
    std::vector<double> wallEnds;  // the wall lines' ends: centre, contact point
    for (std::size_t k = 0; k < Q; ++k)
      for (const Vec3& end : {c.wallCentre[k], c.wallPoint[k]})
        wallEnds.insert(wallEnds.end(), {end.x(), end.y(), end.z()});
    write("line_points", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 2, 3, c.pairPosition.data(), wallEnds.data());
    std::vector<std::int64_t> pairNodes, wallNodes;
    for (std::size_t k = 0; k < P; ++k)
      for (std::uint64_t end : {0, 1}) pairNodes.push_back(static_cast<std::int64_t>(2 * (offset[0] + k) + end));
    for (std::size_t k = 0; k < Q; ++k)
      for (std::uint64_t end : {0, 1})
        wallNodes.push_back(static_cast<std::int64_t>(2 * (total[0] + offset[1] + k) + end));
    write("line_nodes", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, 2, pairNodes.data(), wallNodes.data());
    write("line_normal_force", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, 1, c.pairNormalForce.data(),
          c.wallNormalForce.data());
    const std::vector<std::int32_t> pairKind(P, 0), wallKind(Q, 1), noWall(P, -1);
    write("line_kind", H5T_STD_I32LE, H5T_NATIVE_INT32, 1, 1, pairKind.data(), wallKind.data());
    std::vector<std::int64_t> pairIds, wallIds;  // a wall line's second id is -1: no particle
    for (const auto& ids : c.pairId)
      pairIds.insert(pairIds.end(), {static_cast<std::int64_t>(ids[0]), static_cast<std::int64_t>(ids[1])});
    for (ParticleId id : c.wallParticleId) wallIds.insert(wallIds.end(), {static_cast<std::int64_t>(id), -1});
    write("line_particle_id", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, 2, pairIds.data(), wallIds.data());
    write("line_wall", H5T_STD_I32LE, H5T_NATIVE_INT32, 1, 1, noWall.data(), c.wall.data());
    return lines;
  }

  void writeDomains(hid_t snapshot, const SnapshotDomains& d, const std::string& snapshotPath) {
    const std::string where = snapshotPath + "/domains";
    Handle group(check(H5Gcreate2(snapshot, "domains", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating " + where),
                 H5Gclose);
    const hid_t g = group.get();
    writeVectorAttribute(g, "cell_origin", d.cellOrigin.data());
    writeVectorAttribute(g, "cell_edge", d.cellEdge.data());
    {
      const hsize_t three = 3;
      Handle space(check(H5Screate_simple(1, &three, nullptr), "writing cell_dims"), H5Sclose);
      Handle attribute(
          check(H5Acreate2(g, "cell_dims", H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), "writing cell_dims"),
          H5Aclose);
      check(H5Awrite(attribute.get(), H5T_NATIVE_INT32, d.cellDims.data()), "writing cell_dims");
    }
    const std::uint64_t blocks = d.rank.size();
    writeGathered(g, "min", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3}, d.min.data(), blocks, where);
    writeGathered(g, "max", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3}, d.max.data(), blocks, where);
    writeGathered(g, "rank", H5T_STD_I32LE, H5T_NATIVE_INT32, {}, d.rank.data(), blocks, where);
  }

  void writeVectorAttribute(hid_t object, const char* name, const double* xyz) {
    const std::string what = std::string("writing attribute ") + name;
    const hsize_t three = 3;
    Handle space(check(H5Screate_simple(1, &three, nullptr), what), H5Sclose);
    Handle attribute(check(H5Acreate2(object, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), what),
                     H5Aclose);
    check(H5Awrite(attribute.get(), H5T_NATIVE_DOUBLE, xyz), what);
  }

  void appendSeries(const SeriesRow& row) {
    auto wrong = [&](const char* what, std::size_t got, std::size_t want) {
      throw std::runtime_error("output file '" + path + "': series row at step " + std::to_string(row.step) + " has " +
                               std::to_string(got) + " " + what + ", not " + std::to_string(want));
    };
    if (row.wallForce.size() != wallCount) wrong("wall forces", row.wallForce.size(), wallCount);
    if (row.wallNormalForce.size() != wallCount) wrong("wall normal forces", row.wallNormalForce.size(), wallCount);
    if (row.wallFrictionForce.size() != wallCount)
      wrong("wall friction forces", row.wallFrictionForce.size(), wallCount);
    if (stressBins > 0) {
      if (row.wallPressure.size() != wallCount * stressBins)
        wrong("wall pressures", row.wallPressure.size(), wallCount * stressBins);
      if (row.wallShear.size() != wallCount * stressBins)
        wrong("wall shears", row.wallShear.size(), wallCount * stressBins);
      if (row.siloPressure.size() != stressBins) wrong("silo pressures", row.siloPressure.size(), stressBins);
      if (row.siloShear.size() != stressBins) wrong("silo shears", row.siloShear.size(), stressBins);
      if (row.wallMeanPressure.size() != wallCount || row.wallMeanShear.size() != wallCount)
        wrong("wall mean loads", row.wallMeanPressure.size(), wallCount);
    }
    if (sensorCount > 0) {
      for (const auto& [list, width] : {std::pair{&row.sensorMass, 1}, std::pair{&row.sensorTotalMass, 1},
                                        std::pair{&row.sensorVelocity, 3}})
        if (list->size() != sensorCount * width) wrong("sensor values", list->size(), sensorCount * width);
      if (row.sensorCrossings.size() != 2 * sensorCount) wrong("sensor crossings", row.sensorCrossings.size(), 2 * sensorCount);
      for (const auto* list : {&row.sensorProfileMass, &row.sensorProfileSpeed})
        if (list->size() != sensorCount * sensorBins) wrong("sensor profile bins", list->size(), sensorCount * sensorBins);
    }
    if (mapCells > 0) {
      for (const auto* list : {&row.mapPressure, &row.mapPressureMax, &row.mapPressureStd, &row.mapFrictionRatio})
        if (list->size() != mapCells) wrong("map cells", list->size(), mapCells);
      if (row.mapShear.size() != 2 * mapCells) wrong("map shears", row.mapShear.size(), 2 * mapCells);
    }
    pending.push_back(row);
    if (pending.size() >= seriesBufferRows) flush();
  }

  // Extends every series dataset by the pending rows; rank 0 writes them (the values are the same on
  // every rank), the others select none.
  void writePendingSeries() {
    if (pending.empty()) return;  // the same on every rank, so every rank skips
    const hsize_t k = pending.size();
    const hsize_t rows = seriesRows + k;
    const hsize_t mine = rank == 0 ? k : 0;
    std::vector<double> doubles;
    std::vector<std::int64_t> integers;
    for (auto& c : columns) {
      std::vector<hsize_t> dims{rows};
      dims.insert(dims.end(), c.shape.begin(), c.shape.end());
      const std::string what = "writing /series/" + c.name;
      check(H5Dset_extent(c.dataset.get(), dims.data()), "extending /series/" + c.name);
      const hsize_t perRow = c.perRow();
      if (c.integer) {
        integers.assign(k * perRow, 0);
        for (hsize_t i = 0; i < k; ++i) c.integers(pending[i], integers.data() + i * perRow);
        writeRows(c.dataset.get(), H5T_NATIVE_INT64, integers.data(), seriesRows, mine, what);
      } else {
        doubles.assign(k * perRow, 0.0);
        for (hsize_t i = 0; i < k; ++i) c.doubles(pending[i], doubles.data() + i * perRow);
        writeRows(c.dataset.get(), H5T_NATIVE_DOUBLE, doubles.data(), seriesRows, mine, what);
      }
    }
    seriesRows = rows;
    pending.clear();
  }

  void flush() {
    writePendingSeries();
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing the file");
  }

  // Closes everything inside the file, then the file; throws if HDF5 refuses.
  void close() {
    for (auto& c : columns)
      if (c.dataset.reset() < 0) fail("closing /series/" + c.name);
    for (Handle* handle : {&snapshots, &collective})
      if (handle->reset() < 0) fail("closing an object in the file");
    if (file.reset() < 0) fail("closing the file");
  }
};

OutputFile::OutputFile(const parallel::Context& context, const std::string& path, const FileHeader& header)
    : impl_(std::make_unique<Impl>(parallel::communicator(context), path, header)) {}

OutputFile::OutputFile(const parallel::Context& context, const std::string& path, const FileHeader& header,
                       Resume resume)
    : impl_(std::make_unique<Impl>(parallel::communicator(context), path, header, resume)) {}

OutputFile::~OutputFile() {
  // A destructor cannot throw: report on stderr and close what can be closed.
  try {
    impl_->flush();
  } catch (const std::exception& error) {
    std::fprintf(stderr, "silodem: %s\n", error.what());
  }
  try {
    impl_->close();
  } catch (const std::exception& error) {
    std::fprintf(stderr, "silodem: %s\n", error.what());
  }
}

void OutputFile::writeSnapshot(const SnapshotRows& rows) { impl_->writeSnapshot(rows); }
void OutputFile::appendSeries(const SeriesRow& row) { impl_->appendSeries(row); }
void OutputFile::flush() { impl_->flush(); }
const std::string& OutputFile::path() const { return impl_->path; }
int OutputFile::snapshotCount() const { return impl_->snapshotCount; }
std::uint64_t OutputFile::seriesRows() const { return impl_->seriesRows + impl_->pending.size(); }
const std::string& OutputFile::xdmfPath() const { return impl_->xdmfPath; }

}  // namespace silodem::io
