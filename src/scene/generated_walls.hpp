#pragma once
// Internal to the scene module: the wall rules, and walls built from a few numbers ([silo]) or read
// from STL files ([[mesh]]).
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "silodem/scene/scene.hpp"
#include "toml_reader.hpp"

namespace silodem::scene::detail {

// Why these vertices make no valid wall (the [[wall]] rules: non-zero area, no coinciding neighbours,
// planar and convex), or empty when they make one. Vertices count from 1, as a reader counts them.
std::string wallGeometryProblem(const std::vector<Vec3>& vertices);

// The index of the material a table's key names; fails at the key when there is none.
using MaterialLookup = std::function<int(const TableReader& table, std::string_view key)>;

// [silo]: appends its walls to scene.walls and its groups "bin", "hopper" and "silo" to scene.wallGroups.
void addSilo(const TableReader& t, const MaterialLookup& materialOf, Scene& scene);
// One [[mesh]]: a wall per STL triangle, NAME_0, NAME_1, ..., and the wall group NAME.
void addMesh(const TableReader& t, const MaterialLookup& materialOf, Scene& scene);

}  // namespace silodem::scene::detail
