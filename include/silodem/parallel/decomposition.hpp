#pragma once
// Spatial domains: the global link-cell grid grouped into blocks of cells, the blocks assigned to ranks
// by METIS (Karypis & Kumar 1998) on the graph of face-, edge- and corner-adjacent blocks weighted by
// their work. A rank owns the particles whose centres lie in its blocks.
#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "silodem/geometry/cell_grid.hpp"
#include "silodem/parallel/context.hpp"

namespace silodem::parallel {

class Decomposition {
 public:
  // Blocks of blockEdge³ cells; starts with every block weighted alike.
  Decomposition(const Context& context, const geometry::CellGrid& grid, int blockEdge);

  const Context& context() const { return *context_; }
  int rank() const { return rank_; }
  int ranks() const { return ranks_; }
  std::size_t blockCount() const { return rankOfBlock_.size(); }
  // Looked up in small per-axis tables, not in tables per cell: a grid may have many more cells than
  // particles.
  std::uint32_t blockOf(const std::array<int, 3>& cell) const {
    return blockAlong_[0][cell[0]] + blockAlong_[1][cell[1]] + blockAlong_[2][cell[2]];
  }
  std::uint32_t blockOf(const Vec3& p) const { return blockOf(grid_.cellCoordinates(p)); }
  int rankOf(const Vec3& p) const { return rankOfBlock_[blockOf(p)]; }
  int rankOfCell(std::uint32_t cell) const { return rankOfBlock_[blockOf(grid_.coordinatesOfCell(cell))]; }
  // The other ranks owning a cell next to this cell (within one cell): where its particles are ghosts.
  // Only blocks next to another rank's have cells with any; theirs are listed cell by cell.
  std::span<const int> haloRanksOf(const std::array<int, 3>& cell) const {
    const std::uint32_t first = haloCellsOfBlock_[blockOf(cell)];
    if (first == noHalo) return {};
    const std::uint32_t k = first + inBlockAlong_[0][cell[0]] + inBlockAlong_[1][cell[1]] + inBlockAlong_[2][cell[2]];
    return {haloRanks_.data() + haloStart_[k], haloRanks_.data() + haloStart_[k + 1]};
  }
  std::span<const int> haloRanksOf(const Vec3& p) const { return haloRanksOf(grid_.cellCoordinates(p)); }
  std::span<const int> haloRanksOfCell(std::uint32_t cell) const { return haloRanksOf(grid_.coordinatesOfCell(cell)); }
  // Ranks that exchange ghosts with this one (symmetric).
  const std::vector<int>& neighbours() const { return neighbours_; }
  const std::vector<int>& rankOfBlock() const { return rankOfBlock_; }
  // Block `block`'s cells: coordinates from first (inclusive) to last (exclusive) on each axis.
  std::array<std::array<int, 3>, 2> cellsOfBlock(std::size_t block) const {
    const std::array<int, 3> b{static_cast<int>(block % blockDims_[0]),
                               static_cast<int>(block / blockDims_[0] % blockDims_[1]),
                               static_cast<int>(block / blockDims_[0] / blockDims_[1])};
    std::array<std::array<int, 3>, 2> range;
    for (int k = 0; k < 3; ++k) {
      range[0][k] = b[k] * blockEdge_;
      range[1][k] = std::min((b[k] + 1) * blockEdge_, grid_.dims()[k]);
    }
    return range;
  }

  // Repartitions by the work in each block (summed over ranks by the caller; the same on every rank).
  void partition(std::span<const std::int64_t> blockWork) { assign(balancedMap(blockWork)); }
  // The block-to-rank map that balances that work (METIS), without taking it: the same on every rank.
  std::vector<int> balancedMap(std::span<const std::int64_t> blockWork) const;
  // Takes a block-to-rank map (the same on every rank).
  void assign(const std::vector<int>& rankOfBlock);

 private:
  void deriveCellTables();

  const Context* context_;
  geometry::CellGrid grid_;
  int rank_, ranks_, blockEdge_;
  std::array<int, 3> blockDims_{};
  static constexpr std::uint32_t noHalo = ~std::uint32_t{0};
  std::array<std::vector<std::uint32_t>, 3> blockAlong_;    // per axis, a cell coordinate's part of its block index
  std::array<std::vector<std::uint32_t>, 3> inBlockAlong_;  // and of its index within the block
  std::vector<int> rankOfBlock_;
  std::vector<std::uint32_t> haloCellsOfBlock_;  // per block, its first cell in haloStart_, or noHalo
  std::vector<std::uint32_t> haloStart_;         // per cell of those blocks, its first in haloRanks_; one more
  std::vector<int> haloRanks_;
  std::vector<int> neighbours_;
};

}  // namespace silodem::parallel
