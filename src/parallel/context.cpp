#include "silodem/parallel/context.hpp"

#include <mpi.h>

#include <algorithm>
#include <vector>

namespace silodem::parallel {

Environment::Environment(int* argc, char*** argv) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) MPI_Init(argc, argv);
}

Environment::~Environment() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

Context::Context() {
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

std::int64_t Context::sum(std::int64_t value) const {
  std::int64_t total = 0;
  MPI_Allreduce(&value, &total, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  return total;
}

double Context::max(double value) const {
  double result = 0;
  MPI_Allreduce(&value, &result, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return result;
}

void Context::sumExact(std::span<ExactSum> sums) const {
  if (sums.empty()) return;
  for (auto& s : sums) s.normalise();
  if (size_ > 1) {
    std::vector<std::int64_t> limbs(sums.size() * ExactSum::limbs);
    for (std::size_t k = 0; k < sums.size(); ++k)
      std::copy(sums[k].raw().begin(), sums[k].raw().end(), limbs.begin() + k * ExactSum::limbs);
    MPI_Allreduce(MPI_IN_PLACE, limbs.data(), static_cast<int>(limbs.size()), MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
    for (std::size_t k = 0; k < sums.size(); ++k) {
      std::copy(limbs.begin() + k * ExactSum::limbs, limbs.begin() + (k + 1) * ExactSum::limbs, sums[k].raw().begin());
      sums[k].normalise();
    }
  }
}

void Context::barrier() const { MPI_Barrier(MPI_COMM_WORLD); }

}  // namespace silodem::parallel
