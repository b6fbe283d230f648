#pragma once
// An XDMF 3 description of a run's snapshots, so ParaView and VisIt open the HDF5 output as a time
// series of particles (vertex cells with their fields), walls (polygons) and contact force lines.
#include <cstdint>
#include <string>
#include <vector>

namespace silodem::io {

// The walls as the file's header holds them (/walls/points, /walls/cells, /walls/index).
struct XdmfWalls {
  std::uint64_t count = 0;        // walls: one cell each
  std::uint64_t points = 0;       // their vertices, all walls' together
  std::uint64_t cellEntries = 0;  // per wall its cell type and its vertices' indices
};

struct XdmfSnapshot {
  std::string group;        // the snapshot's group in the HDF5 file, e.g. "/snapshots/000003"
  double time = 0.0;        // s
  std::uint64_t count = 0;  // particles (rows of its datasets)
  bool contacts = false;    // it has contact_count and contacts/ ([output] contacts = true)
  std::uint64_t contactLines = 0;  // rows of contacts/line_* (pair and wall contacts)
  bool movingWalls = false;        // the walls' current vertices are its wall_points
  bool wallLoads = false;          // it has wall_mean_pressure and wall_mean_shear
};

// Writes xdmfPath: a temporal collection with one spatial collection per snapshot of up to three
// uniform grids: "particles" (a vertex cell per particle, its connectivity the snapshot's `vertex`
// dataset; every field as point data), "walls" (a triangle or quadrilateral per wall, with its index,
// active flag and loads as cell data) and "contacts" (a line per contact, with its normal force, kind
// and ids). Datasets are referenced as h5FileName:path (h5FileName relative to the XDMF file's folder,
// usually the bare name of the HDF5 file beside it). An empty grid is left out (readers reject
// zero-size DataItems), and a snapshot with none is absent from the time series. Written to
// xdmfPath + ".tmp" and renamed over xdmfPath, so a crash never leaves a partial file. Not collective:
// call it on one rank. Throws std::runtime_error naming the path on failure.
void writeXdmf(const std::string& xdmfPath, const std::string& h5FileName, const XdmfWalls& walls,
               const std::vector<XdmfSnapshot>& snapshots);

}  // namespace silodem::io
