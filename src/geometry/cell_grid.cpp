#include "silodem/geometry/cell_grid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "silodem/core/refill.hpp"

namespace silodem::geometry {

CellGrid::CellGrid(const Vec3& domainMin, const Vec3& domainMax, double minimumEdge) {
  const Vec3 size = domainMax - domainMin;
  for (int k = 0; k < 3; ++k) {
    const int inner = std::max(1, static_cast<int>(std::floor(size[k] / minimumEdge)));
    edge_[k] = size[k] / inner;
    dims_[k] = inner + 2;  // one margin layer on each side
    origin_[k] = domainMin[k] - edge_[k];
    inverseEdge_[k] = 1.0 / edge_[k];
  }
  bandShift_ = bandShift;
  if (std::int64_t{dims_[0]} * dims_[1] <= bandedFromLayerCells)  // one band of all the rows
    while ((1 << bandShift_) < dims_[1]) ++bandShift_;
  if (cellCount() > (std::size_t{1} << 31))
    throw std::runtime_error("link-cell grid would have " + std::to_string(cellCount()) +
                             " cells: the domain is too large for the particle size");
}

void CellGrid::sortByBits() {
  occupiedBits_.resize((cellCount() + 63) / 64, 0);  // all zero between calls
  for (const std::uint32_t cell : occupiedCell_) occupiedBits_[cell / 64] |= std::uint64_t{1} << (cell % 64);
  std::size_t k = 0;
  for (std::size_t w = 0; w < occupiedBits_.size(); ++w) {
    for (std::uint64_t bits = occupiedBits_[w]; bits != 0; bits &= bits - 1)
      occupiedCell_[k++] = static_cast<std::uint32_t>(64 * w + static_cast<std::size_t>(std::countr_zero(bits)));
    occupiedBits_[w] = 0;
  }
}

void CellGrid::releaseParticles() {
  for (const std::uint32_t cell : occupiedCell_) slotOfCell_[cell] = empty;
  release(order_);
  release(occupiedCell_);
  release(occupiedBegin_);
  occupiedBegin_.assign(1, 0);  // no cells: range() reads the begin of slot 0
}

void CellGrid::bin(std::span<const Vec3> positions) {
  const std::size_t n = positions.size();
  if (slotOfCell_.size() != cellCount()) slotOfCell_.assign(cellCount(), empty);
  for (const std::uint32_t cell : occupiedCell_) slotOfCell_[cell] = empty;
  occupiedCell_.clear();
  occupiedCell_.reserve(n);  // at most one a particle, without doubling
  // The non-empty cells, each once; meanwhile order_ holds each particle's cell.
  order_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t cell = cellOf(positions[i]);
    order_[i] = cell;
    if (slotOfCell_[cell] == empty) {
      slotOfCell_[cell] = 0;  // seen; its slot is set once the cells are in order
      occupiedCell_.push_back(cell);
    }
  }
  // Particles sorted at the last rebuild mostly come in cell order already. Otherwise a bit a cell,
  // read in order, sorts the cells in O(cells / 64) when that is less than sorting them would take.
  if (!std::is_sorted(occupiedCell_.begin(), occupiedCell_.end())) {
    const std::size_t words = (cellCount() + 63) / 64;
    if (words < 8 * occupiedCell_.size())
      sortByBits();
    else
      std::sort(occupiedCell_.begin(), occupiedCell_.end());
  }
  const std::size_t cells = occupiedCell_.size();
  for (std::size_t k = 0; k < cells; ++k) slotOfCell_[occupiedCell_[k]] = static_cast<std::uint32_t>(k);
  occupiedBegin_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++occupiedBegin_[slotOfCell_[order_[i]] + 1];
  for (std::size_t k = 0; k < cells; ++k) occupiedBegin_[k + 1] += occupiedBegin_[k];
  // Each cell's begin serves as its cursor, so a cell lists its particles by increasing index; the
  // cursors end at the next cell's begin and are shifted back.
  for (std::size_t i = 0; i < n; ++i)
    order_[occupiedBegin_[slotOfCell_[cellOf(positions[i])]]++] = static_cast<std::uint32_t>(i);
  for (std::size_t k = cells; k > 0; --k) occupiedBegin_[k] = occupiedBegin_[k - 1];
  if (cells > 0) occupiedBegin_[0] = 0;
}

}  // namespace silodem::geometry
