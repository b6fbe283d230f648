#pragma once
// Internal to the io module: HDF5 ids that close themselves, and HDF5's own reason for a failure.
#include <hdf5.h>
#include "silodem/parallel/mpi_communicator.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace silodem::io {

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

// HDF5's memory type for a C++ value type.
template <class T>
hid_t nativeType() {
  if constexpr (std::is_same_v<T, double>)
    return H5T_NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return H5T_NATIVE_INT64;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return H5T_NATIVE_UINT64;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return H5T_NATIVE_INT32;
  else if constexpr (std::is_same_v<T, char>)
    return H5T_NATIVE_CHAR;
  else
    static_assert(sizeof(T) == 0, "no HDF5 memory type for this type");
}

// The innermost message of HDF5's error stack: the most specific reason (e.g. the MPI-IO error).
inline std::string hdf5Reason() {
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
inline Handle makeStringType(std::size_t length) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  if (type.get() < 0 || H5Tset_size(type.get(), std::max<std::size_t>(length, 1)) < 0 ||
      H5Tset_strpad(type.get(), H5T_STR_NULLPAD) < 0 || H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0)
    return Handle();
  return type;
}

// Throws "SUBJECT: WHAT failed: HDF5's reason".
[[noreturn]] inline void throwHdf5Failure(const std::string& subject, const std::string& what) {
  const std::string reason = hdf5Reason();
  throw std::runtime_error(subject + ": " + what + " failed" + (reason.empty() ? "" : ": " + reason));
}

// A file access list for parallel HDF5 on all ranks (invalid when HDF5 refuses any setting).
inline Handle collectiveFileAccess(MPI_Comm comm) {
  Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  const bool ok = access.get() >= 0 && H5Pset_fapl_mpio(access.get(), comm, MPI_INFO_NULL) >= 0 &&
                  // Metadata is read and written collectively too, not by whichever rank the cache picks.
                  H5Pset_all_coll_metadata_ops(access.get(), true) >= 0 &&
                  H5Pset_coll_metadata_write(access.get(), true) >= 0 &&
                  // Closing the file fails if anything inside is still open: a leaked id cannot go unnoticed.
                  H5Pset_fclose_degree(access.get(), H5F_CLOSE_SEMI) >= 0;
  return ok ? std::move(access) : Handle();
}

// A dataset transfer list for collective MPI-IO (invalid when HDF5 refuses).
inline Handle collectiveTransfer() {
  Handle transfer(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  const bool ok = transfer.get() >= 0 && H5Pset_dxpl_mpio(transfer.get(), H5FD_MPIO_COLLECTIVE) >= 0;
  return ok ? std::move(transfer) : Handle();
}

// The most dimensions a dataset written by rows has: (row, wall, map row, map column, component).
constexpr int largestRowRank = 5;

// Writes `rows` rows from `data` at row `offset` of `dataset` (of rank 1 to 5; each row the dataset's
// whole extent in its other dimensions), with the transfer list `transfer`. Collective: a rank with
// nothing to write selects none and still takes part. Returns false when HDF5 refuses a step.
inline bool writeRowSlab(hid_t dataset, hid_t memoryType, const void* data, hsize_t offset, hsize_t rows,
                         hid_t transfer) {
  Handle fileSpace(H5Dget_space(dataset), H5Sclose);
  const int rankCount = fileSpace.get() < 0 ? -1 : H5Sget_simple_extent_ndims(fileSpace.get());
  if (rankCount < 1 || rankCount > largestRowRank) return false;
  std::array<hsize_t, largestRowRank> dims{}, start{}, count{};
  if (H5Sget_simple_extent_dims(fileSpace.get(), dims.data(), nullptr) < 0) return false;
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
    memorySpace = Handle(H5Screate_simple(1, &one, nullptr), H5Sclose);
    if (memorySpace.get() < 0 || H5Sselect_none(memorySpace.get()) < 0 || H5Sselect_none(fileSpace.get()) < 0)
      return false;
    data = &nothing;
  } else {
    memorySpace = Handle(H5Screate_simple(rankCount, count.data(), nullptr), H5Sclose);
    if (memorySpace.get() < 0 ||
        H5Sselect_hyperslab(fileSpace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0)
      return false;
  }
  return H5Dwrite(dataset, memoryType, memorySpace.get(), fileSpace.get(), transfer, data) >= 0;
}

}  // namespace silodem::io
