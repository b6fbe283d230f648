#pragma once
// An XDMF 3 description of a run's snapshots, so ParaView and VisIt open the HDF5 output as a time
// series of particles (points with velocity, angular_velocity, radius, id and material).
#include <cstdint>
#include <string>
#include <vector>

namespace silodem::io {

struct XdmfSnapshot {
  std::string group;        // the snapshot's group in the HDF5 file, e.g. "/snapshots/000003"
  double time = 0.0;        // s
  std::uint64_t count = 0;  // particles (rows of its datasets)
};

// Writes xdmfPath: a temporal collection with one uniform Polyvertex grid per snapshot (one vertex cell
// per particle, its connectivity the snapshot's `vertex` dataset) whose datasets
// are referenced as h5FileName:group/name (h5FileName relative to the XDMF file's folder, usually the
// bare name of the HDF5 file beside it). Snapshots with count 0 get no grid: readers reject zero-size
// DataItems, so such an instant is simply absent from the time series (with none left, the collection
// is empty). Written to xdmfPath + ".tmp" and renamed over xdmfPath, so a crash never leaves a partial
// file. Not collective: call it on one rank. Throws std::runtime_error naming the path on failure.
void writeXdmf(const std::string& xdmfPath, const std::string& h5FileName, const std::vector<XdmfSnapshot>& snapshots);

}  // namespace silodem::io
