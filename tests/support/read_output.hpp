#pragma once
// Reading datasets and attributes of an output file back in tests (serial HDF5 calls, as doubles).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <limits>
#include <string>
#include <vector>

namespace silodem::testing {

struct Dataset {
  std::vector<double> values;
  std::vector<hsize_t> dims;
};

inline Dataset readDoubles(hid_t file, const std::string& name) {
  Dataset d;
  const hid_t set = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(set, 0) << name;
  if (set < 0) return d;
  const hid_t space = H5Dget_space(set);
  d.dims.resize(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, d.dims.data(), nullptr);
  d.values.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  if (!d.values.empty()) {
    EXPECT_GE(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, d.values.data()), 0) << name;
  }
  H5Sclose(space);
  H5Dclose(set);
  return d;
}

inline double readAttribute(hid_t file, const std::string& object, const char* name) {
  double value = std::numeric_limits<double>::quiet_NaN();
  const hid_t a = H5Aopen_by_name(file, object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << object << " " << name;
  if (a >= 0) {
    H5Aread(a, H5T_NATIVE_DOUBLE, &value);
    H5Aclose(a);
  }
  return value;
}

}  // namespace silodem::testing
