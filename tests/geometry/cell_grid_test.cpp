// CellGrid::bin: each particle listed once, cell by cell in increasing cell index and by increasing
// index within a cell, every cell's range exactly its particles, the grid reused from one binning to
// the next (cells emptied, cells newly filled, particles out of cell order, points outside clamped), and
// every run of consecutive cells one part of the order; the cells' numbering.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <optional>
#include <random>
#include <vector>

#include "silodem/geometry/cell_grid.hpp"

namespace silodem::geometry {
namespace {

// What bin must give: for each non-empty cell, its particles in increasing index.
std::map<std::uint32_t, std::vector<std::uint32_t>> expectedCells(const CellGrid& grid,
                                                                  const std::vector<Vec3>& positions) {
  std::map<std::uint32_t, std::vector<std::uint32_t>> cells;
  for (std::uint32_t i = 0; i < positions.size(); ++i) cells[grid.cellOf(positions[i])].push_back(i);
  return cells;
}

// n points in and a little around the grids below (a few in the margin cells and beyond).
std::vector<Vec3> scatteredPositions(std::size_t n, unsigned seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> u(-0.05, 1.05);
  std::vector<Vec3> positions(n);
  for (auto& x : positions) x = Vec3(u(random), 0.5 * u(random), 0.3 * u(random));
  return positions;
}

void expectBinned(const CellGrid& grid, const std::vector<Vec3>& positions) {
  const auto cells = expectedCells(grid, positions);
  ASSERT_EQ(grid.order().size(), positions.size());
  ASSERT_EQ(grid.occupiedCount(), cells.size());
  std::size_t k = 0;
  std::uint32_t at = 0;
  for (const auto& [cell, members] : cells) {
    const auto occupied = grid.occupied(k++);
    EXPECT_EQ(occupied.cell, cell);
    EXPECT_EQ(occupied.begin, at);
    EXPECT_EQ(occupied.end, at + members.size());
    const auto range = grid.range(cell);
    EXPECT_EQ(range.begin, occupied.begin);
    EXPECT_EQ(range.end, occupied.end);
    for (std::uint32_t m : members) EXPECT_EQ(grid.order()[at++], m) << "cell " << cell;
  }
  for (std::uint32_t cell = 0; cell < grid.cellCount(); ++cell)
    if (!cells.count(cell)) EXPECT_EQ(grid.range(cell).end - grid.range(cell).begin, 0u) << "empty cell " << cell;
  // Runs of one to three consecutive cells (the pair search's rows): one part of order(), from the
  // first occupied cell's begin, holding their particles; none occupied, an empty part.
  for (std::uint32_t first = 0; first < grid.cellCount(); ++first)
    for (std::uint32_t last = first; last < std::min<std::size_t>(first + 3, grid.cellCount()); ++last) {
      std::size_t count = 0;
      std::optional<std::uint32_t> begin;
      for (std::uint32_t cell = first; cell <= last; ++cell)
        if (const auto it = cells.find(cell); it != cells.end()) {
          if (!begin) begin = grid.range(cell).begin;
          count += it->second.size();
        }
      const auto run = grid.range(first, last);
      ASSERT_EQ(run.end - run.begin, count) << "cells " << first << " to " << last;
      if (begin) ASSERT_EQ(run.begin, *begin) << "cells " << first << " to " << last;
    }
}

TEST(CellGrid, BinListsEachParticleOnceCellByCellAndIndexWithinACell) {
  CellGrid grid(Vec3(0, 0, 0), Vec3(1, 0.5, 0.3), 0.1);
  std::vector<Vec3> positions = scatteredPositions(2000, 7);
  grid.bin(positions);
  expectBinned(grid, positions);

  // Sorted by cell (the rebuild's spatial sort), then moved: some cells empty, others fill.
  std::vector<Vec3> sorted;
  for (std::uint32_t i : grid.order()) sorted.push_back(positions[i]);
  for (std::size_t i = 0; i < sorted.size(); i += 3) sorted[i] += Vec3(0.13, -0.02, 0.05);
  sorted.resize(1500);
  grid.bin(sorted);
  expectBinned(grid, sorted);

  // All in one cell, then none.
  grid.bin(std::vector<Vec3>(50, Vec3(0.55, 0.25, 0.15)));
  expectBinned(grid, std::vector<Vec3>(50, Vec3(0.55, 0.25, 0.15)));
  grid.bin({});
  expectBinned(grid, {});
}

// Released between rebuilds (CellGrid::releaseParticles): nothing kept per particle, every cell empty,
// and the next binning as on a grid that never binned.
TEST(CellGrid, ReleasedHoldsNoParticlesAndBinsAfresh) {
  CellGrid grid(Vec3(0, 0, 0), Vec3(1, 0.5, 0.3), 0.1);
  std::vector<Vec3> positions = scatteredPositions(2000, 3);
  grid.bin(positions);
  grid.releaseParticles();
  EXPECT_EQ(grid.order().capacity(), 0u);
  EXPECT_EQ(grid.occupiedCount(), 0u);
  expectBinned(grid, {});
  positions.resize(700);
  grid.bin(positions);
  expectBinned(grid, positions);
}

// Binned, the positions put in order(), then renumbered: as if they had been binned in that order.
TEST(CellGrid, RenumberedInOrderIsBinningTheSortedPositions) {
  CellGrid grid(Vec3(0, 0, 0), Vec3(1, 0.5, 0.3), 0.1);
  std::vector<Vec3> positions = scatteredPositions(2000, 5);
  grid.bin(positions);
  std::vector<Vec3> sorted;
  for (std::uint32_t i : grid.order()) sorted.push_back(positions[i]);
  ASSERT_FALSE(std::is_sorted(grid.order().begin(), grid.order().end()));
  grid.renumberInOrder();
  expectBinned(grid, sorted);
}

// Out of cell order the occupied cells are sorted by a bit a cell when the grid has fewer than 512 cells
// an occupied one (above), else by comparison: a sparse grid of a million cells holding a hundred.
TEST(CellGrid, BinsASparseGridOutOfOrder) {
  CellGrid grid(Vec3(0, 0, 0), Vec3(1, 1, 1), 0.01);
  ASSERT_GE(grid.cellCount(), 1'000'000u);
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> positions(100);
  for (auto& x : positions) x = Vec3(u(random), u(random), u(random));
  grid.bin(positions);
  expectBinned(grid, positions);
  positions.resize(3000);  // now the bits: the same grid reused
  for (auto& x : positions) x = Vec3(u(random), u(random), u(random));
  grid.bin(positions);
  expectBinned(grid, positions);
}

// The cell numbering (bands of rows along y, see cellIndex): every cell of the grid one index of
// [0, cellCount), coordinatesOfCell its inverse, the next cell along x the next index, and the cell one
// layer up a band's rows away: four rows where a layer has more than bandedFromLayerCells cells (with
// rows that do and do not fill the last band), all of them (x, y, z) where it has fewer.
TEST(CellGrid, NumbersEachCellOnceWithLayersABandApart) {
  struct Case {
    double depth, edge;
    int rowsAbove;  // between a cell and the one above it, 0: all the layer's
  };
  for (const Case c : {Case{0.555, 0.01, 4}, Case{0.625, 0.01, 4}, Case{0.655, 0.01, 4}, Case{0.55, 0.1, 0}}) {
    const CellGrid grid(Vec3(0, 0, 0), Vec3(1, c.depth, 0.05), c.edge);
    const auto& dims = grid.dims();
    ASSERT_EQ(dims[0] * dims[1] > CellGrid::bandedFromLayerCells, c.rowsAbove > 0) << c.depth << " " << c.edge;
    if (c.rowsAbove > 0) {
      EXPECT_EQ(grid.rowsPerBand(), c.rowsAbove);
    }
    std::vector<int> seen(grid.cellCount(), 0);
    for (int z = 0; z < dims[2]; ++z)
      for (int y = 0; y < dims[1]; ++y)
        for (int x = 0; x < dims[0]; ++x) {
          const std::uint32_t cell = grid.cellIndex({x, y, z});
          ASSERT_LT(cell, grid.cellCount()) << x << " " << y << " " << z;
          ++seen[cell];
          ASSERT_EQ(grid.coordinatesOfCell(cell), (std::array<int, 3>{x, y, z}));
          if (x + 1 < dims[0]) {
            ASSERT_EQ(grid.cellIndex({x + 1, y, z}), cell + 1);
          }
          if (z + 1 < dims[2]) {
            const std::uint32_t apart = grid.cellIndex({x, y, z + 1}) - cell;
            // the last band's rows, fewer when they do not fill it
            const int rows = c.rowsAbove > 0 ? std::min(c.rowsAbove, dims[1] - y / c.rowsAbove * c.rowsAbove) : dims[1];
            ASSERT_EQ(apart, static_cast<std::uint32_t>(rows * dims[0])) << x << " " << y << " " << z;
          }
        }
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<std::ptrdiff_t>(grid.cellCount())) << c.depth;
  }
}

}  // namespace
}  // namespace silodem::geometry
