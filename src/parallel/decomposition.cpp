#include "silodem/parallel/decomposition.hpp"

#include <metis.h>
#include "silodem/parallel/mpi_communicator.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace silodem::parallel {

Decomposition::Decomposition(const Context& context, const geometry::CellGrid& grid, int blockEdge)
    : context_(&context), grid_(grid), rank_(context.rank()), ranks_(context.size()), blockEdge_(blockEdge) {
  const auto& dims = grid_.dims();
  for (int k = 0; k < 3; ++k) blockDims_[k] = (dims[k] + blockEdge_ - 1) / blockEdge_;
  const std::uint32_t cellsAcrossBlock[3] = {1, static_cast<std::uint32_t>(blockEdge_),
                                              static_cast<std::uint32_t>(blockEdge_ * blockEdge_)};
  const std::uint32_t blocksAcross[3] = {1, static_cast<std::uint32_t>(blockDims_[0]),
                                         static_cast<std::uint32_t>(blockDims_[0] * blockDims_[1])};
  for (int k = 0; k < 3; ++k)
    for (int c = 0; c < dims[k]; ++c) {
      blockAlong_[k].push_back(static_cast<std::uint32_t>(c / blockEdge_) * blocksAcross[k]);
      inBlockAlong_[k].push_back(static_cast<std::uint32_t>(c % blockEdge_) * cellsAcrossBlock[k]);
    }
  const std::size_t blocks = static_cast<std::size_t>(blockDims_[0]) * blockDims_[1] * blockDims_[2];
  partition(std::vector<std::int64_t>(blocks, 1));
}

std::vector<int> Decomposition::balancedMap(std::span<const std::int64_t> blockWork) const {
  const std::size_t blocks = blockWork.size();
  std::vector<int> rankOfBlock(blocks, 0);
  if (ranks_ > 1 && static_cast<std::size_t>(ranks_) >= blocks) {
    for (std::size_t b = 0; b < blocks; ++b) rankOfBlock[b] = static_cast<int>(b);  // more ranks than blocks
  } else if (ranks_ > 1) {
    // Rank 0 partitions and broadcasts, so every rank holds the same map.
    if (rank_ == 0) {
      std::vector<idx_t> xadj{0}, adjncy, weight(blocks);
      for (std::size_t b = 0; b < blocks; ++b) {
        // Work plus one, so that empty space is spread too and METIS never sees a zero-weight graph.
        weight[b] = static_cast<idx_t>(std::min<std::int64_t>(blockWork[b] + 1, 1 << 30));
        const int bx = static_cast<int>(b % blockDims_[0]), by = static_cast<int>(b / blockDims_[0] % blockDims_[1]),
                  bz = static_cast<int>(b / blockDims_[0] / blockDims_[1]);
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int nx = bx + dx, ny = by + dy, nz = bz + dz;
              if ((dx == 0 && dy == 0 && dz == 0) || nx < 0 || ny < 0 || nz < 0 || nx >= blockDims_[0] ||
                  ny >= blockDims_[1] || nz >= blockDims_[2])
                continue;
              adjncy.push_back((nz * blockDims_[1] + ny) * blockDims_[0] + nx);
            }
        xadj.push_back(static_cast<idx_t>(adjncy.size()));
      }
      idx_t vertices = static_cast<idx_t>(blocks), constraints = 1, parts = ranks_, cut = 0;
      idx_t options[METIS_NOPTIONS];
      METIS_SetDefaultOptions(options);
      options[METIS_OPTION_SEED] = 1;
      std::vector<idx_t> part(blocks);
      // Recursive bisection cuts better for a few parts, k-way for many (METIS manual, 5.4).
      const int status =
          ranks_ <= 8 ? METIS_PartGraphRecursive(&vertices, &constraints, xadj.data(), adjncy.data(), weight.data(),
                                                 nullptr, nullptr, &parts, nullptr, nullptr, options, &cut, part.data())
                      : METIS_PartGraphKway(&vertices, &constraints, xadj.data(), adjncy.data(), weight.data(), nullptr,
                                            nullptr, &parts, nullptr, nullptr, options, &cut, part.data());
      if (status != METIS_OK)
        throw std::runtime_error("METIS failed to partition " + std::to_string(blocks) + " blocks");
      for (std::size_t b = 0; b < blocks; ++b) rankOfBlock[b] = static_cast<int>(part[b]);
    }
    MPI_Bcast(rankOfBlock.data(), static_cast<int>(blocks), MPI_INT, 0, communicator(*context_));
  }
  return rankOfBlock;
}

void Decomposition::assign(const std::vector<int>& rankOfBlock) {
  rankOfBlock_ = rankOfBlock;
  deriveCellTables();
}

void Decomposition::deriveCellTables() {
  const auto& dims = grid_.dims();
  haloCellsOfBlock_.assign(rankOfBlock_.size(), noHalo);
  haloStart_.assign(1, 0);
  haloRanks_.clear();
  std::vector<char> isNeighbour(ranks_, 0);
  auto rankOfCellAt = [&](int x, int y, int z) { return rankOfBlock_[blockOf(std::array<int, 3>{x, y, z})]; };
  // Only a block with a neighbour block of another rank has cells next to another rank (the blocks
  // along a cut): only its cells are searched and listed.
  for (int bz = 0; bz < blockDims_[2] && ranks_ > 1; ++bz)
    for (int by = 0; by < blockDims_[1]; ++by)
      for (int bx = 0; bx < blockDims_[0]; ++bx) {
        const std::size_t b = (static_cast<std::size_t>(bz) * blockDims_[1] + by) * blockDims_[0] + bx;
        bool mixed = false;
        for (int dz = -1; dz <= 1 && !mixed; ++dz)
          for (int dy = -1; dy <= 1 && !mixed; ++dy)
            for (int dx = -1; dx <= 1 && !mixed; ++dx) {
              const int nx = bx + dx, ny = by + dy, nz = bz + dz;
              if (nx < 0 || ny < 0 || nz < 0 || nx >= blockDims_[0] || ny >= blockDims_[1] || nz >= blockDims_[2])
                continue;
              mixed = rankOfBlock_[(static_cast<std::size_t>(nz) * blockDims_[1] + ny) * blockDims_[0] + nx] !=
                      rankOfBlock_[b];
            }
        if (!mixed) continue;
        haloCellsOfBlock_[b] = static_cast<std::uint32_t>(haloStart_.size() - 1);
        // Every cell of the block in its in-block order (haloRanksOf's index), those past the grid's
        // edge listed empty.
        for (int lz = 0; lz < blockEdge_; ++lz)
          for (int ly = 0; ly < blockEdge_; ++ly)
            for (int lx = 0; lx < blockEdge_; ++lx) {
              const int x = bx * blockEdge_ + lx, y = by * blockEdge_ + ly, z = bz * blockEdge_ + lz;
              const std::size_t first = haloRanks_.size();
              if (x < dims[0] && y < dims[1] && z < dims[2]) {
                const int owner = rankOfCellAt(x, y, z);
                for (int dz = -1; dz <= 1; ++dz)
                  for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                      const int nx = x + dx, ny = y + dy, nz = z + dz;
                      if (nx < 0 || ny < 0 || nz < 0 || nx >= dims[0] || ny >= dims[1] || nz >= dims[2]) continue;
                      const int r = rankOfCellAt(nx, ny, nz);
                      if (r == owner || std::find(haloRanks_.begin() + first, haloRanks_.end(), r) != haloRanks_.end())
                        continue;
                      haloRanks_.push_back(r);
                    }
                std::sort(haloRanks_.begin() + first, haloRanks_.end());
                if (owner == rank_)
                  for (std::size_t k = first; k < haloRanks_.size(); ++k) isNeighbour[haloRanks_[k]] = 1;
              }
              haloStart_.push_back(static_cast<std::uint32_t>(haloRanks_.size()));
            }
      }
  neighbours_.clear();
  for (int r = 0; r < ranks_; ++r)
    if (isNeighbour[r]) neighbours_.push_back(r);
}

}  // namespace silodem::parallel
