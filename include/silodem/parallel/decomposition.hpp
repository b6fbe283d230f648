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
  std::uint32_t blockOfCell(std::uint32_t cell) const { return blockOfCell_[cell]; }
  int rankOfCell(std::uint32_t cell) const { return rankOfBlock_[blockOfCell_[cell]]; }
  int rankOf(const Vec3& p) const { return rankOfCell(grid_.cellOf(p)); }
  // The other ranks owning a cell next to `cell` (within one cell): where its particles are ghosts.
  std::span<const int> haloRanksOfCell(std::uint32_t cell) const {
    return {haloRanks_.data() + haloStart_[cell], haloRanks_.data() + haloStart_[cell + 1]};
  }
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
  std::vector<std::uint32_t> blockOfCell_;
  std::vector<int> rankOfBlock_;
  std::vector<std::uint32_t> haloStart_;
  std::vector<int> haloRanks_;
  std::vector<int> neighbours_;
};

}  // namespace silodem::parallel
