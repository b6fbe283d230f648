#include "silodem/io/checkpoint.hpp"

#include "silodem/parallel/mpi_communicator.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "hdf5_handle.hpp"

namespace silodem::io {

namespace {

constexpr const char* kFormat = "silodem-checkpoint";
// 2: the run's parts under named datasets (sources as columns, not ten integers by position).
// 3: the rebuild schedule's figures ("decided_ahead") lead with the shared move and hold twelve (now the
//    shared move alone: a restart reads the first three).
constexpr std::int64_t kFormatVersion = 3;

template <class T>
hid_t fileType();
template <>
hid_t fileType<double>() {
  return H5T_IEEE_F64LE;
}
template <>
hid_t fileType<std::int64_t>() {
  return H5T_STD_I64LE;
}
template <>
hid_t fileType<std::uint64_t>() {
  return H5T_STD_U64LE;
}
template <>
hid_t fileType<std::int32_t>() {
  return H5T_STD_I32LE;
}
template <>
hid_t fileType<char>() {
  return H5T_STD_I8LE;
}

}  // namespace

struct CheckpointWriter::Impl {
  MPI_Comm comm;
  std::string path, temporary;
  int rank = 0;
  Handle file, collective;
  bool committed = false;

  [[noreturn]] void fail(const std::string& what) const { throwHdf5Failure("checkpoint '" + temporary + "'", what); }
  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) fail(what);
    return id;
  }

  Impl(MPI_Comm communicator, const std::string& finalPath)
      : comm(communicator), path(finalPath), temporary(finalPath + ".tmp") {
    MPI_Comm_rank(comm, &rank);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    int ok = 1;
    if (rank == 0) {
      const auto parent = std::filesystem::path(path).parent_path();
      std::error_code code;
      if (!parent.empty()) std::filesystem::create_directories(parent, code);
      ok = code ? 0 : 1;
    }
    MPI_Bcast(&ok, 1, MPI_INT, 0, comm);
    if (!ok) throw std::runtime_error("checkpoint '" + path + "': cannot create its folder");
    const Handle access = collectiveFileAccess(comm);
    check(access.get(), "creating the file access list");
    file = Handle(check(H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()), "creating the file"),
                  H5Fclose);
    collective = collectiveTransfer();
    check(collective.get(), "creating the collective transfer list");
    writeString("format", kFormat);
    writeInteger("format_version", kFormatVersion);
  }

  void writeInteger(const std::string& name, std::int64_t value) {
    Handle space(check(H5Screate(H5S_SCALAR), name), H5Sclose);
    Handle attribute(check(H5Acreate2(file.get(), name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                           "writing attribute " + name),
                     H5Aclose);
    check(H5Awrite(attribute.get(), H5T_NATIVE_INT64, &value), "writing attribute " + name);
  }

  void writeString(const std::string& name, const std::string& value) {
    Handle type = makeStringType(value.size());
    Handle space(check(H5Screate(H5S_SCALAR), name), H5Sclose);
    Handle attribute(check(H5Acreate2(file.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                           "writing attribute " + name),
                     H5Aclose);
    check(H5Awrite(attribute.get(), type.get(), value.c_str()), "writing attribute " + name);
  }

  // `mine` rows of `columns` at row `offset` of a (total, columns) dataset.
  template <class T>
  void write(const std::string& name, const T* data, hsize_t offset, hsize_t mine, hsize_t total, int columns) {
    const std::string what = "writing " + name;
    const hsize_t width = static_cast<hsize_t>(columns);
    const std::array<hsize_t, 2> dims{total, width};
    Handle fileSpace(check(H5Screate_simple(2, dims.data(), nullptr), what), H5Sclose);
    Handle dataset(check(H5Dcreate2(file.get(), name.c_str(), fileType<T>(), fileSpace.get(), H5P_DEFAULT, H5P_DEFAULT,
                                    H5P_DEFAULT),
                         what),
                   H5Dclose);
    if (total == 0 || width == 0) return;  // the same on every rank: nothing to transfer
    if (!writeRowSlab(dataset.get(), nativeType<T>(), data, offset, mine, collective.get())) fail(what);
  }

  template <class T>
  void rows(const std::string& name, std::span<const T> values, int columns) {
    const std::uint64_t mine = columns > 0 ? values.size() / static_cast<std::size_t>(columns) : 0;
    std::uint64_t offset = 0, total = 0;
    MPI_Exscan(&mine, &offset, 1, MPI_UINT64_T, MPI_SUM, comm);
    if (rank == 0) offset = 0;
    MPI_Allreduce(&mine, &total, 1, MPI_UINT64_T, MPI_SUM, comm);
    write(name, values.data(), offset, mine, total, columns);
  }

  template <class T>
  void global(const std::string& name, std::span<const T> values) {
    write(name, values.data(), 0, rank == 0 ? values.size() : 0, values.size(), 1);
  }
};

CheckpointWriter::CheckpointWriter(const parallel::Context& context, const std::string& path)
    : impl_(std::make_unique<Impl>(parallel::communicator(context), path)) {}

CheckpointWriter::~CheckpointWriter() {
  if (impl_->committed) return;
  impl_->collective.reset();
  impl_->file.reset();
  if (impl_->rank == 0) std::remove(impl_->temporary.c_str());
}

void CheckpointWriter::attribute(const std::string& name, std::int64_t value) { impl_->writeInteger(name, value); }
void CheckpointWriter::attribute(const std::string& name, const std::string& value) { impl_->writeString(name, value); }
void CheckpointWriter::global(const std::string& name, std::span<const double> values) { impl_->global(name, values); }
void CheckpointWriter::text(const std::string& name, const std::string& value) {
  impl_->global(name, std::span<const char>(value.data(), value.size()));
}
void CheckpointWriter::global(const std::string& name, std::span<const std::int64_t> values) {
  impl_->global(name, values);
}
void CheckpointWriter::rows(const std::string& name, std::span<const double> mine, int columns) {
  impl_->rows(name, mine, columns);
}
void CheckpointWriter::rows(const std::string& name, std::span<const std::int64_t> mine, int columns) {
  impl_->rows(name, mine, columns);
}
void CheckpointWriter::rows(const std::string& name, std::span<const std::uint64_t> mine, int columns) {
  impl_->rows(name, mine, columns);
}
void CheckpointWriter::rows(const std::string& name, std::span<const std::int32_t> mine, int columns) {
  impl_->rows(name, mine, columns);
}

void CheckpointWriter::commit() {
  impl_->collective.reset();
  if (impl_->file.reset() < 0) impl_->fail("closing the file");
  // Every rank has closed its part before rank 0 puts the file in place.
  MPI_Barrier(impl_->comm);
  int ok = 1;
  std::string reason;
  if (impl_->rank == 0) {
    std::error_code code;
    std::filesystem::rename(impl_->temporary, impl_->path, code);
    if (code) {
      ok = 0;
      reason = code.message();
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, impl_->comm);
  if (!ok) throw std::runtime_error("checkpoint '" + impl_->path + "': renaming the finished file failed: " + reason);
  impl_->committed = true;
}

struct CheckpointReader::Impl {
  MPI_Comm comm;
  std::string path;
  Handle file;

  [[noreturn]] void fail(const std::string& what) const {
    const std::string reason = hdf5Reason();
    throw std::runtime_error("checkpoint '" + path + "': " + what + (reason.empty() ? "" : " (" + reason + ")") +
                             "; the file is damaged, truncated or not a silodem checkpoint");
  }

  Impl(MPI_Comm communicator, const std::string& filePath) : comm(communicator), path(filePath) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    int exists = std::filesystem::exists(path) ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &exists, 1, MPI_INT, MPI_MIN, comm);
    if (!exists) throw std::runtime_error("checkpoint '" + path + "': no such file");
    const Handle access = collectiveFileAccess(comm);
    const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, access.get());
    if (id < 0) fail("cannot be opened as HDF5");
    file = Handle(id, H5Fclose);
    if (H5Aexists(file.get(), "format") <= 0 || readString("format") != kFormat)
      throw std::runtime_error("checkpoint '" + path + "': not a silodem checkpoint (no format = \"" +
                               std::string(kFormat) + "\" attribute); pass a file written by silodem's checkpointing");
    const std::int64_t version = readInteger("format_version");
    if (version != kFormatVersion)
      throw std::runtime_error("checkpoint '" + path + "': layout version " + std::to_string(version) +
                               " (format_version), but this silodem reads version " + std::to_string(kFormatVersion) +
                               (version < kFormatVersion
                                    ? ", the layout of checkpoints it writes: the file comes from "
                                      "an earlier silodem; continue the run with that silodem, or "
                                      "run the scene again from its start"
                                    : ": the file comes from a newer silodem; continue the run with "
                                      "that silodem"));
  }

  std::int64_t readInteger(const std::string& name) const {
    std::int64_t value = 0;
    const hid_t id = H5Aopen(file.get(), name.c_str(), H5P_DEFAULT);
    if (id < 0) fail("attribute " + name + " is missing");
    Handle attribute(id, H5Aclose);
    if (H5Aread(attribute.get(), H5T_NATIVE_INT64, &value) < 0) fail("reading attribute " + name);
    return value;
  }

  std::string readString(const std::string& name) const {
    const hid_t id = H5Aopen(file.get(), name.c_str(), H5P_DEFAULT);
    if (id < 0) fail("attribute " + name + " is missing");
    Handle attribute(id, H5Aclose);
    Handle type(H5Aget_type(attribute.get()), H5Tclose);
    const std::size_t size = H5Tget_size(type.get());
    std::string value(size, '\0');
    if (H5Aread(attribute.get(), type.get(), value.data()) < 0) fail("reading attribute " + name);
    value.resize(value.find('\0') == std::string::npos ? size : value.find('\0'));
    return value;
  }

  Handle open(const std::string& name) const {
    const hid_t id = H5Dopen2(file.get(), name.c_str(), H5P_DEFAULT);
    if (id < 0) fail("dataset " + name + " is missing");
    return Handle(id, H5Dclose);
  }

  std::array<hsize_t, 2> dims(const Handle& dataset, const std::string& name) const {
    Handle space(H5Dget_space(dataset.get()), H5Sclose);
    std::array<hsize_t, 2> d{0, 1};
    if (H5Sget_simple_extent_ndims(space.get()) != 2 || H5Sget_simple_extent_dims(space.get(), d.data(), nullptr) < 0)
      fail("dataset " + name + " has the wrong shape");
    return d;
  }

  template <class T>
  std::vector<T> read(const std::string& name, std::uint64_t first, std::uint64_t count) const {
    Handle dataset = open(name);
    const auto d = dims(dataset, name);
    if (first > d[0]) fail("dataset " + name + " has fewer rows than expected");
    count = std::min<std::uint64_t>(count, d[0] - first);
    std::vector<T> values(count * d[1]);
    if (values.empty()) return values;
    Handle fileSpace(H5Dget_space(dataset.get()), H5Sclose);
    const std::array<hsize_t, 2> start{first, 0}, size{count, d[1]};
    H5Sselect_hyperslab(fileSpace.get(), H5S_SELECT_SET, start.data(), nullptr, size.data(), nullptr);
    Handle memorySpace(H5Screate_simple(2, size.data(), nullptr), H5Sclose);
    if (H5Dread(dataset.get(), nativeType<T>(), memorySpace.get(), fileSpace.get(), H5P_DEFAULT, values.data()) < 0)
      fail("reading " + name);
    return values;
  }
};

CheckpointReader::CheckpointReader(const parallel::Context& context, const std::string& path)
    : impl_(std::make_unique<Impl>(parallel::communicator(context), path)) {}
CheckpointReader::~CheckpointReader() = default;

std::int64_t CheckpointReader::integerAttribute(const std::string& name) const { return impl_->readInteger(name); }
std::string CheckpointReader::stringAttribute(const std::string& name) const { return impl_->readString(name); }
std::uint64_t CheckpointReader::rowCount(const std::string& name) const {
  return impl_->dims(impl_->open(name), name)[0];
}
std::vector<double> CheckpointReader::doubles(const std::string& name, std::uint64_t first, std::uint64_t count) const {
  return impl_->read<double>(name, first, count);
}
std::vector<std::int64_t> CheckpointReader::integers(const std::string& name, std::uint64_t first,
                                                     std::uint64_t count) const {
  return impl_->read<std::int64_t>(name, first, count);
}
std::vector<std::uint64_t> CheckpointReader::unsignedIntegers(const std::string& name, std::uint64_t first,
                                                              std::uint64_t count) const {
  return impl_->read<std::uint64_t>(name, first, count);
}
std::string CheckpointReader::text(const std::string& name) const {
  const std::vector<char> bytes = impl_->read<char>(name, 0, ~0ull);
  return std::string(bytes.begin(), bytes.end());
}
std::vector<std::int32_t> CheckpointReader::smallIntegers(const std::string& name, std::uint64_t first,
                                                          std::uint64_t count) const {
  return impl_->read<std::int32_t>(name, first, count);
}

}  // namespace silodem::io
