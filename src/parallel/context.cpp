#include "silodem/parallel/context.hpp"

#include <mpi.h>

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

void Context::sumInPlace(std::span<double> values) const {
  if (size_ == 1 || values.empty()) return;
  // Gather every rank's values and add them in rank order: MPI_Allreduce may reorder the sum.
  const int n = static_cast<int>(values.size());
  std::vector<double> all(static_cast<std::size_t>(n) * size_);
  MPI_Allgather(values.data(), n, MPI_DOUBLE, all.data(), n, MPI_DOUBLE, MPI_COMM_WORLD);
  for (int i = 0; i < n; ++i) {
    double total = 0.0;
    for (int r = 0; r < size_; ++r) total += all[static_cast<std::size_t>(r) * n + i];
    values[i] = total;
  }
}

void Context::barrier() const { MPI_Barrier(MPI_COMM_WORLD); }

}  // namespace silodem::parallel
