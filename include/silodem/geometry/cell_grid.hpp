#pragma once
// Link cells: a uniform grid with cell edge >= the neighbour cut-off, so that every pair closer than
// the cut-off sits in the same or adjacent cells (Allen & Tildesley, Computer Simulation of Liquids,
// 5.3). A margin layer of cells around the domain holds particles that have just left it.
#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

#include "silodem/core/vec3.hpp"

namespace silodem::geometry {

class CellGrid {
 public:
  CellGrid() = default;
  CellGrid(const Vec3& domainMin, const Vec3& domainMax, double minimumEdge);

  const std::array<int, 3>& dims() const { return dims_; }
  const Vec3& edge() const { return edge_; }
  const Vec3& origin() const { return origin_; }
  std::size_t cellCount() const { return static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2]; }
  double smallestEdge() const { return edge_.minCoeff(); }

  // Points outside the grid are clamped into its border cells: clamping keeps neighbours adjacent.
  std::array<int, 3> cellCoordinates(const Vec3& p) const {
    std::array<int, 3> c;
    for (int k = 0; k < 3; ++k) {
      const int i = static_cast<int>((p[k] - origin_[k]) * inverseEdge_[k]);
      c[k] = i < 0 ? 0 : (i >= dims_[k] ? dims_[k] - 1 : i);
    }
    return c;
  }
  // Cells are numbered along x, then in bands of rowsPerBand() rows along y: within a band by z, then by
  // its rows (the last band may have fewer). The sorted store follows this order, so where an x-y layer
  // of cells outgrows a core's cache (a silo's bed), a particle's partners one layer up or down lie a few
  // rows away in memory, not a layer; a smaller layer is one band (x, y, z: the partners across a band's
  // edge would be the farther ones). A run along x stays consecutive cells (range(first, last)).
  static constexpr int bandShift = 2;  // bands of four rows
  static constexpr int bandedFromLayerCells = 2048;
  int rowsPerBand() const { return 1 << bandShift_; }  // a power of two (shifts, not divisions, per particle)
  std::uint32_t cellIndex(const std::array<int, 3>& c) const {
    const int first = (c[1] >> bandShift_) << bandShift_;
    const int rows = std::min(1 << bandShift_, dims_[1] - first);
    return static_cast<std::uint32_t>((first * dims_[2] + c[2] * rows + (c[1] - first)) * dims_[0] + c[0]);
  }
  std::uint32_t cellOf(const Vec3& p) const { return cellIndex(cellCoordinates(p)); }
  std::array<int, 3> coordinatesOfCell(std::uint32_t cell) const {
    const int row = static_cast<int>(cell / dims_[0]);
    const int first = (row / (dims_[2] << bandShift_)) << bandShift_;
    const int inBand = row - first * dims_[2], rows = std::min(1 << bandShift_, dims_[1] - first);
    return {static_cast<int>(cell % dims_[0]), first + inBand % rows, inBand / rows};
  }

  // Sorts the positions by cell (by index within a cell): afterwards order() lists particle indices
  // cell by cell, occupied(k) is the k-th non-empty cell in increasing cell index, and range(c) cell c's
  // part of order(). A counting sort over the occupied cells only, without scratch: the work is O(N)
  // when the particles come in cell order; otherwise the occupied cells are sorted in the lesser of
  // O(N log N) and O(cells / 64), so sparse domains stay cheap.
  void bin(std::span<const Vec3> positions);
  const std::vector<std::uint32_t>& order() const { return order_; }
  // Once the particles binned have been put in order() (ParticleStore::permute), what bin() of them
  // would give, without binning: the cells as they are, order() the identity.
  void renumberInOrder() { std::iota(order_.begin(), order_.end(), 0u); }
  // Frees what binning keeps per particle once the lists are built (only building reads it), so that it
  // is not resident beside them; the grid is then as if it had binned none, ready for the next bin.
  void releaseParticles();
  struct Occupied {
    std::uint32_t cell, begin, end;
  };
  std::size_t occupiedCount() const { return occupiedCell_.size(); }
  Occupied occupied(std::size_t k) const { return {occupiedCell_[k], occupiedBegin_[k], occupiedBegin_[k + 1]}; }
  // What the grid keeps between rebuilds: per cell its slot and a bit (silodem check's memory estimate).
  // Per particle, binning's slot in order() and at most one occupied cell, released before the springs
  // come back (releaseParticles), so they are never resident with the whole lists.
  static constexpr double bytesPerCell = sizeof(std::uint32_t) + 1.0 / 8;
  struct Range {
    std::uint32_t begin = 0, end = 0;
  };
  Range range(std::uint32_t cell) const {
    const std::uint32_t k = slotOfCell_[cell];
    return k == empty ? Range{} : Range{occupiedBegin_[k], occupiedBegin_[k + 1]};
  }
  // Cells first..last of consecutive indices (part of a row): their particles are one part of order(),
  // from the first occupied one's begin to the last's end. Without branches (under a pouring stream
  // which of the cells are empty cannot be predicted): the least slot, empty being the largest, and the
  // greatest, empty taken as −1; none occupied gives an empty range.
  Range range(std::uint32_t first, std::uint32_t last) const {
    std::uint32_t least = empty;
    std::int32_t greatest = -1;
    for (std::uint32_t cell = first; cell <= last; ++cell) {
      const std::uint32_t k = slotOfCell_[cell];
      least = std::min(least, k);
      greatest = std::max(greatest, static_cast<std::int32_t>(k));
    }
    // none: [begin of slot 0, begin of slot 0), by a minimum (a test of least would mispredict)
    const auto beyond = static_cast<std::uint32_t>(greatest + 1);
    return {occupiedBegin_[std::min(least, beyond)], occupiedBegin_[beyond]};
  }

 private:
  std::array<int, 3> dims_{1, 1, 1};
  int bandShift_ = 0;
  Vec3 origin_ = Vec3::Zero();
  Vec3 edge_ = Vec3::Ones();
  Vec3 inverseEdge_ = Vec3::Ones();
  static constexpr std::uint32_t empty = ~std::uint32_t{0};
  std::vector<std::uint32_t> order_;
  std::vector<std::uint32_t> occupiedCell_;   // the non-empty cells, increasing
  std::vector<std::uint32_t> occupiedBegin_;  // where each one's part of order_ begins; one more at the end
  std::vector<std::uint32_t> slotOfCell_;     // index into occupiedCell_, or empty
  std::vector<std::uint64_t> occupiedBits_;   // a bit a cell, all zero but within sortByBits
  // Sorts occupiedCell_ by setting their bits and reading them back in order.
  void sortByBits();
};

}  // namespace silodem::geometry
