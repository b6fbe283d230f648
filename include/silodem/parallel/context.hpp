#pragma once
// The one door to MPI for the rest of silodem: a communicator, its rank and size and the few reductions
// a run needs. parallel/ and io/ reach the communicator itself through mpi_communicator.hpp.
#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>
#include <span>
#include <string>

#include "silodem/core/exact_sum.hpp"

namespace silodem::parallel {

// Initialises MPI for the life of the program (MPI_Init / MPI_Finalize).
class Environment {
 public:
  Environment(int* argc, char*** argv);
  ~Environment();
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;
};

class Context {
 public:
  Context();  // MPI_COMM_WORLD
  // A communicator given by its Fortran handle (MPI_Comm_c2f), so that this header needs no mpi.h.
  explicit Context(int communicatorHandle);
  int communicatorHandle() const { return communicator_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool isRoot() const { return rank_ == 0; }

  std::int64_t sum(std::int64_t value) const;
  double max(double value) const;
  void maxInPlace(std::span<double> values) const;
  // Element-wise minimum over ranks, into root's values (others keep theirs): depth compositing.
  void minToRoot(std::span<std::uint64_t> values) const;
  // Exact sums across ranks: the result does not depend on the rank count or order.
  void sumExact(std::span<ExactSum> sums) const { sumLimbs(sums); }
  void sumExact(std::span<ForceSum> sums) const { sumLimbs(sums); }
  void sumInPlace(std::span<std::int64_t> values) const;
  bool broadcastFromRoot(bool value) const;
  // When some rank has a message, every rank gets the one of the lowest such rank.
  std::optional<std::string> firstMessage(const std::optional<std::string>& mine) const;

 private:
  // The limbs of normalised sums add without carry trouble across ranks; normalised again after.
  template <class Sum>
  void sumLimbs(std::span<Sum> sums) const {
    for (auto& s : sums) s.normalise();
    if (size_ == 1 || sums.empty()) return;
    std::vector<std::int64_t> limbs(sums.size() * Sum::limbs);
    for (std::size_t k = 0; k < sums.size(); ++k)
      std::copy(sums[k].raw().begin(), sums[k].raw().end(), limbs.begin() + k * Sum::limbs);
    sumInPlace(limbs);
    for (std::size_t k = 0; k < sums.size(); ++k) {
      std::copy(limbs.begin() + k * Sum::limbs, limbs.begin() + (k + 1) * Sum::limbs, sums[k].raw().begin());
      sums[k].normalise();
    }
  }

  int communicator_ = 0;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace silodem::parallel
