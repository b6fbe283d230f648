#include "silodem/geometry/cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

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
  if (cellCount() > (std::size_t{1} << 31))
    throw std::runtime_error("link-cell grid would have " + std::to_string(cellCount()) +
                             " cells: the domain is too large for the particle size");
}

void CellGrid::bin(std::span<const Vec3> positions) {
  const std::size_t n = positions.size();
  if (slotOfCell_.size() != cellCount()) slotOfCell_.assign(cellCount(), empty);
  for (const auto& o : occupied_) slotOfCell_[o.cell] = empty;
  // Scratch of 8 bytes a particle, freed on return: a rebuild's allocation costs less than keeping it.
  std::vector<std::uint64_t> keys(n);  // cell << 32 | particle
  for (std::size_t i = 0; i < n; ++i) keys[i] = (std::uint64_t{cellOf(positions[i])} << 32) | i;
  std::sort(keys.begin(), keys.end());
  order_.resize(n);
  occupied_.clear();
  for (std::size_t k = 0; k < n; ++k) {
    const auto cell = static_cast<std::uint32_t>(keys[k] >> 32);
    order_[k] = static_cast<std::uint32_t>(keys[k]);
    if (occupied_.empty() || occupied_.back().cell != cell) {
      slotOfCell_[cell] = static_cast<std::uint32_t>(occupied_.size());
      occupied_.push_back({cell, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k)});
    }
    ++occupied_.back().end;
  }
}

}  // namespace silodem::geometry
