#include "silodem/io/output.hpp"

#include <hdf5.h>
#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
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

// Owns one HDF5 id and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)), close_(other.close_) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      close_ = other.close_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }

  hid_t get() const { return id_; }
  // Returns the close call's status so the file's own close can be checked.
  herr_t reset() {
    herr_t status = 0;
    if (id_ >= 0) status = close_(id_);
    id_ = H5I_INVALID_HID;
    return status;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// The innermost message of HDF5's error stack: the most specific reason (e.g. the MPI-IO error).
std::string hdf5Reason() {
  std::string reason;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* error, void* data) -> herr_t {
        auto* text = static_cast<std::string*>(data);
        if (n == 0 && error->desc != nullptr) *text = error->desc;
        if (n == 0 && text->empty() && error->func_name != nullptr) *text = std::string(error->func_name) + "() failed";
        return 0;
      },
      &reason);
  H5Eclear2(H5E_DEFAULT);
  return reason;
}

// A fixed-length, null-padded UTF-8 string type: parallel HDF5 cannot write variable-length data
// collectively, and h5py reads these as bytes (.asstr() for str).
Handle makeStringType(std::size_t length) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  if (type.get() < 0 || H5Tset_size(type.get(), std::max<std::size_t>(length, 1)) < 0 ||
      H5Tset_strpad(type.get(), H5T_STR_NULLPAD) < 0 || H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0)
    return Handle();
  return type;
}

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
std::string broadcastError(std::string error, int rank) {
  int length = rank == 0 ? static_cast<int>(error.size()) : 0;
  MPI_Bcast(&length, 1, MPI_INT, 0, MPI_COMM_WORLD);
  error.resize(static_cast<std::size_t>(length));
  if (length > 0) MPI_Bcast(error.data(), length, MPI_CHAR, 0, MPI_COMM_WORLD);
  return error;
}

}  // namespace

struct OutputFile::Impl {
  std::string path;
  int rank = 0;
  std::size_t wallCount = 0;
  int snapshotCount = 0;
  hsize_t seriesRows = 0;  // rows already in the series datasets
  std::vector<SeriesRow> pending;

  // Declared before what lives inside it, so the file closes last.
  Handle file;
  Handle collective;  // dataset transfer: collective MPI-IO
  Handle snapshots;
  Handle seriesTime, seriesStep, seriesParticleCount, seriesContactCount, seriesRemovedCount, seriesKineticEnergy,
      seriesWallForce;

  [[noreturn]] void fail(const std::string& what) const {
    const std::string reason = hdf5Reason();
    throw std::runtime_error("output file '" + path + "': " + what + " failed" + (reason.empty() ? "" : ": " + reason));
  }
  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) fail(what);
    return id;
  }

  Impl(const std::string& filePath, const FileHeader& header) : path(filePath) {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    // Failures come back as return values and become exceptions; no stack dumps on stderr.
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);

    if (header.wallVertices.size() != header.wallNames.size())
      throw std::runtime_error("output file '" + path + "': " + std::to_string(header.wallNames.size()) +
                               " wall names but " + std::to_string(header.wallVertices.size()) + " vertex lists");
    for (std::size_t w = 0; w < header.wallVertices.size(); ++w)
      if (header.wallVertices[w].size() != 3 && header.wallVertices[w].size() != 4)
        throw std::runtime_error("output file '" + path + "': wall '" + header.wallNames[w] + "' has " +
                                 std::to_string(header.wallVertices[w].size()) + " vertices, not 3 or 4");
    wallCount = header.wallNames.size();

    createParentFolders();

    Handle access(check(H5Pcreate(H5P_FILE_ACCESS), "creating the file access list"), H5Pclose);
    check(H5Pset_fapl_mpio(access.get(), MPI_COMM_WORLD, MPI_INFO_NULL), "selecting MPI-IO");
    // Metadata is written collectively too, instead of by whichever rank the cache picks.
    check(H5Pset_all_coll_metadata_ops(access.get(), true), "selecting collective metadata reads");
    check(H5Pset_coll_metadata_write(access.get(), true), "selecting collective metadata writes");
    // Closing the file fails if anything inside is still open, so a leaked id cannot go unnoticed.
    check(H5Pset_fclose_degree(access.get(), H5F_CLOSE_SEMI), "setting the close degree");
    file = Handle(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()), "creating the file"),
                  H5Fclose);

    collective = Handle(check(H5Pcreate(H5P_DATASET_XFER), "creating the transfer list"), H5Pclose);
    check(H5Pset_dxpl_mpio(collective.get(), H5FD_MPIO_COLLECTIVE), "selecting collective transfers");

    writeHeader(header);
    snapshots = Handle(check(H5Gcreate2(file.get(), "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                             "creating /snapshots"),
                       H5Gclose);
    createSeries();
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing the header");
  }

  void createParentFolders() {
    std::string error;
    if (rank == 0) {
      const std::filesystem::path parent = std::filesystem::path(path).parent_path();
      std::error_code code;
      if (!parent.empty()) std::filesystem::create_directories(parent, code);
      if (code) error = "cannot create folder '" + parent.string() + "': " + code.message();
    }
    error = broadcastError(error, rank);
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

  // Writes `rows` rows starting at row `offset` from `data`; the rest of each row is the dataset's full
  // extent. Collective: a rank with nothing to write selects none and still takes part.
  void writeRows(hid_t dataset, hid_t memoryType, const void* data, hsize_t offset, hsize_t rows,
                 const std::string& what) {
    Handle fileSpace(check(H5Dget_space(dataset), what), H5Sclose);
    const int rankCount = H5Sget_simple_extent_ndims(fileSpace.get());
    if (rankCount < 1 || rankCount > 3) fail(what);
    std::array<hsize_t, 3> dims{}, start{}, count{};
    check(H5Sget_simple_extent_dims(fileSpace.get(), dims.data(), nullptr), what);
    start[0] = offset;
    count[0] = rows;
    hsize_t elements = rows;
    for (int d = 1; d < rankCount; ++d) {
      count[d] = dims[d];
      elements *= dims[d];
    }
    Handle memorySpace;
    static const double nothing = 0.0;  // HDF5 wants a buffer even for an empty selection
    if (elements == 0) {
      const hsize_t one = 1;
      memorySpace = Handle(check(H5Screate_simple(1, &one, nullptr), what), H5Sclose);
      check(H5Sselect_none(memorySpace.get()), what);
      check(H5Sselect_none(fileSpace.get()), what);
      data = &nothing;
    } else {
      memorySpace = Handle(check(H5Screate_simple(rankCount, count.data(), nullptr), what), H5Sclose);
      check(H5Sselect_hyperslab(fileSpace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), what);
    }
    check(H5Dwrite(dataset, memoryType, memorySpace.get(), fileSpace.get(), collective.get(), data), what);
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

    Handle materials(check(H5Gcreate2(file.get(), "materials", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                           "creating /materials"),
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
  }

  void createSeries() {
    Handle series(check(H5Gcreate2(file.get(), "series", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating /series"),
                  H5Gclose);
    auto column = [&](const char* name, hid_t type) {
      return createDataset(series.get(), name, type, {0}, {H5S_UNLIMITED}, {seriesChunkRows});
    };
    seriesTime = column("time", H5T_IEEE_F64LE);
    seriesStep = column("step", H5T_STD_I64LE);
    seriesParticleCount = column("particle_count", H5T_STD_I64LE);
    seriesContactCount = column("contact_count", H5T_STD_I64LE);
    seriesRemovedCount = column("removed_count", H5T_STD_I64LE);
    seriesKineticEnergy = column("kinetic_energy", H5T_IEEE_F64LE);
    const hsize_t w = wallCount;
    const hsize_t wallChunk = std::max<hsize_t>(w, 1);
    const hsize_t rowChunk = std::clamp<hsize_t>(seriesChunkDoubles / (3 * wallChunk), 1, seriesChunkRows);
    seriesWallForce =
        createDataset(series.get(), "wall_force", H5T_IEEE_F64LE, {0, w, 3}, {H5S_UNLIMITED, w, 3}, {rowChunk, wallChunk, 3});
  }

  void writeSnapshot(const SnapshotRows& rows) {
    const std::size_t n = rows.id.size();
    const bool consistent = rows.position.size() == n && rows.velocity.size() == n && rows.radius.size() == n &&
                            rows.material.size() == n && (rows.angularVelocity.empty() || rows.angularVelocity.size() == n);
    // One reduction gives the global row count and whether any rank passed bad spans, so that either all
    // ranks write or all throw.
    std::array<std::int64_t, 2> local{static_cast<std::int64_t>(n), consistent ? 0 : 1}, global{};
    MPI_Allreduce(local.data(), global.data(), 2, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
    if (global[1] != 0)
      throw std::runtime_error("output file '" + path + "': snapshot at step " + std::to_string(rows.step) +
                               " has spans of different lengths on " + std::to_string(global[1]) + " rank(s)");
    std::uint64_t mine = n, offset = 0;
    MPI_Exscan(&mine, &offset, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
    if (rank == 0) offset = 0;  // MPI_Exscan leaves rank 0's result undefined
    const hsize_t total = static_cast<hsize_t>(global[0]);

    char name[16];
    std::snprintf(name, sizeof name, "%06d", snapshotCount);
    const std::string where = std::string("/snapshots/") + name;
    Handle group(check(H5Gcreate2(snapshots.get(), name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "creating " + where),
                 H5Gclose);
    writeAttribute(group.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &rows.time);
    writeAttribute(group.get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &rows.step);

    const hsize_t chunk = std::clamp<hsize_t>(total, 1, snapshotChunkRows);
    auto write = [&](const char* dataset, hid_t fileType, hid_t memoryType, bool vector, const void* data) {
      Handle handle = vector ? createDataset(group.get(), dataset, fileType, {total, 3}, {total, 3}, {chunk, 3})
                             : createDataset(group.get(), dataset, fileType, {total}, {total}, {chunk});
      writeRows(handle.get(), memoryType, data, offset, n, "writing " + where + "/" + dataset);
    };
    write("id", H5T_STD_U64LE, H5T_NATIVE_UINT64, false, rows.id.data());
    write("position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, true, rows.position.data());
    write("velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, true, rows.velocity.data());
    if (rows.angularVelocity.empty()) {
      const std::vector<double> zeros(n * 3, 0.0);
      write("angular_velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, true, zeros.data());
    } else {
      write("angular_velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, true, rows.angularVelocity.data());
    }
    write("radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, false, rows.radius.data());
    write("material", H5T_STD_I32LE, H5T_NATIVE_INT32, false, rows.material.data());
    group.reset();
    ++snapshotCount;

    // The series up to this snapshot goes to disk with it.
    writePendingSeries();
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing " + where);
  }

  void appendSeries(const SeriesRow& row) {
    if (row.wallForce.size() != wallCount)
      throw std::runtime_error("output file '" + path + "': series row at step " + std::to_string(row.step) + " has " +
                               std::to_string(row.wallForce.size()) + " wall forces for " + std::to_string(wallCount) +
                               " walls");
    pending.push_back(row);
    if (pending.size() >= seriesBufferRows) flush();
  }

  // Extends every series dataset by the pending rows; rank 0 writes them (the values are the same on
  // every rank), the others select none.
  void writePendingSeries() {
    if (pending.empty()) return;  // the same on every rank, so every rank skips
    const hsize_t k = pending.size();
    const hsize_t rows = seriesRows + k;
    const hsize_t w = wallCount;
    const hsize_t mine = rank == 0 ? k : 0;
    for (hid_t dataset : {seriesTime.get(), seriesStep.get(), seriesParticleCount.get(), seriesContactCount.get(),
                          seriesRemovedCount.get(), seriesKineticEnergy.get()})
      check(H5Dset_extent(dataset, &rows), "extending /series");
    const std::array<hsize_t, 3> wallDims{rows, w, 3};
    check(H5Dset_extent(seriesWallForce.get(), wallDims.data()), "extending /series/wall_force");

    std::vector<double> doubles(k);
    std::vector<std::int64_t> integers(k);
    auto writeDoubles = [&](hid_t dataset, double SeriesRow::*field, const char* what) {
      for (hsize_t i = 0; i < k; ++i) doubles[i] = pending[i].*field;
      writeRows(dataset, H5T_NATIVE_DOUBLE, doubles.data(), seriesRows, mine, what);
    };
    auto writeIntegers = [&](hid_t dataset, std::int64_t SeriesRow::*field, const char* what) {
      for (hsize_t i = 0; i < k; ++i) integers[i] = pending[i].*field;
      writeRows(dataset, H5T_NATIVE_INT64, integers.data(), seriesRows, mine, what);
    };
    writeDoubles(seriesTime.get(), &SeriesRow::time, "writing /series/time");
    writeIntegers(seriesStep.get(), &SeriesRow::step, "writing /series/step");
    writeIntegers(seriesParticleCount.get(), &SeriesRow::particleCount, "writing /series/particle_count");
    writeIntegers(seriesContactCount.get(), &SeriesRow::contactCount, "writing /series/contact_count");
    writeIntegers(seriesRemovedCount.get(), &SeriesRow::removedCount, "writing /series/removed_count");
    writeDoubles(seriesKineticEnergy.get(), &SeriesRow::kineticEnergy, "writing /series/kinetic_energy");
    std::vector<double> forces(k * w * 3);
    for (hsize_t i = 0; i < k; ++i)
      for (hsize_t j = 0; j < w; ++j)
        for (hsize_t c = 0; c < 3; ++c) forces[(i * w + j) * 3 + c] = pending[i].wallForce[j][c];
    writeRows(seriesWallForce.get(), H5T_NATIVE_DOUBLE, forces.data(), seriesRows, mine, "writing /series/wall_force");

    seriesRows = rows;
    pending.clear();
  }

  void flush() {
    writePendingSeries();
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing the file");
  }

  // Closes everything inside the file, then the file; throws if HDF5 refuses.
  void close() {
    for (Handle* handle : {&seriesTime, &seriesStep, &seriesParticleCount, &seriesContactCount, &seriesRemovedCount,
                           &seriesKineticEnergy, &seriesWallForce, &snapshots, &collective})
      if (handle->reset() < 0) fail("closing an object in the file");
    if (file.reset() < 0) fail("closing the file");
  }
};

OutputFile::OutputFile(const std::string& path, const FileHeader& header)
    : impl_(std::make_unique<Impl>(path, header)) {}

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

}  // namespace silodem::io
