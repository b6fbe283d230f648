#pragma once
// STL files for tests: binary STL bytes from triangles, and small files in the test's temporary folder.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "silodem/geometry/stl.hpp"

namespace silodem::testing {

// One ASCII facet: the unit right triangle in the xy plane, normal +z.
inline const std::string kFacet = R"(  facet normal 0 0 1
    outer loop
      vertex 0 0 0
      vertex 1 0 0
      vertex 0 1 0
    endloop
  endfacet
)";

inline std::string stlDataFile(const std::string& name) {
  return std::string(SILODEM_SOURCE_DIR) + "/tests/data/" + name;
}

// A binary STL of `triangles` (as float32) whose count field says `declared` (default: their number).
inline std::string binaryStl(const std::vector<geometry::StlTriangle>& triangles, std::int64_t declared = -1,
                             const std::string& header = "binary STL written by a silodem test") {
  std::string bytes(header.substr(0, 80));
  bytes.resize(80, '\0');
  auto put32 = [&](std::uint32_t v) {
    for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<char>((v >> (8 * k)) & 0xffu));
  };
  auto putFloat = [&](double x) { put32(std::bit_cast<std::uint32_t>(static_cast<float>(x))); };
  put32(static_cast<std::uint32_t>(declared < 0 ? static_cast<std::int64_t>(triangles.size()) : declared));
  for (const auto& t : triangles) {
    for (int a = 0; a < 3; ++a) putFloat(t.normal[a]);
    for (const auto& v : t.vertices)
      for (int a = 0; a < 3; ++a) putFloat(v[a]);
    bytes.append(2, '\0');  // attribute byte count
  }
  return bytes;
}

// Writes `bytes` to NAME in the test's temporary folder and returns the path.
inline std::string writeTempFile(const std::string& name, const std::string& bytes) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  return path;
}

}  // namespace silodem::testing
