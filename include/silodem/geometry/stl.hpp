#pragma once
// STL files, ASCII or binary, read as a list of triangles.
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "silodem/core/vec3.hpp"

namespace silodem::geometry {

struct StlTriangle {
  std::array<Vec3, 3> vertices;
  Vec3 normal = Vec3::Zero();  // as the file gives it; often zero or not unit length
  std::size_t line = 0;        // ASCII: the line of its 'facet'; 0 in a binary file
  std::size_t offset = 0;      // binary: the byte offset of its record; 0 in an ASCII file
};

// A missing, unreadable or malformed STL file. The message names the file and the place in it.
class StlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Binary when the size is exactly 84 + 50 × the declared triangle count; else ASCII when it starts with
// "solid" and holds no NUL byte (binary headers may start with "solid" too); else a broken binary file.
// Non-finite coordinates are errors; nothing else about the triangles is checked.
std::vector<StlTriangle> readStl(const std::string& path);
// The same from a file's bytes; `name` names the file in messages.
std::vector<StlTriangle> parseStl(std::string_view bytes, const std::string& name);

// "facet 17 (line 110)" or "facet 17 (byte offset 884)"; facets count from 1, as a reader counts them.
std::string stlFacetLabel(std::size_t index, const StlTriangle& triangle);

}  // namespace silodem::geometry
