#include "silodem/parallel/context.hpp"

#include "silodem/parallel/mpi_communicator.hpp"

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

Context::Context() : Context(MPI_Comm_c2f(MPI_COMM_WORLD)) {}

Context::Context(int communicatorHandle) : communicator_(communicatorHandle) {
  MPI_Comm_rank(communicator(*this), &rank_);
  MPI_Comm_size(communicator(*this), &size_);
}

std::int64_t Context::sum(std::int64_t value) const {
  std::int64_t total = 0;
  MPI_Allreduce(&value, &total, 1, MPI_INT64_T, MPI_SUM, communicator(*this));
  return total;
}

double Context::max(double value) const {
  double result = 0;
  MPI_Allreduce(&value, &result, 1, MPI_DOUBLE, MPI_MAX, communicator(*this));
  return result;
}

void Context::maxInPlace(std::span<double> values) const {
  if (size_ > 1 && !values.empty())
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_MAX,
                  communicator(*this));
}

void Context::minToRoot(std::span<std::uint64_t> values) const {
  if (size_ == 1 || values.empty()) return;
  // In slices: MPI counts are int, and slices keep the reduction's buffers small.
  constexpr std::size_t slice = std::size_t{1} << 20;
  for (std::size_t begin = 0; begin < values.size(); begin += slice) {
    const int count = static_cast<int>(std::min(slice, values.size() - begin));
    if (rank_ == 0)
      MPI_Reduce(MPI_IN_PLACE, values.data() + begin, count, MPI_UINT64_T, MPI_MIN, 0, communicator(*this));
    else
      MPI_Reduce(values.data() + begin, nullptr, count, MPI_UINT64_T, MPI_MIN, 0, communicator(*this));
  }
}

void Context::sumInPlace(std::span<std::int64_t> values) const {
  if (size_ > 1 && !values.empty())
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_INT64_T, MPI_SUM,
                  communicator(*this));
}

bool Context::broadcastFromRoot(bool value) const {
  int flag = value ? 1 : 0;
  if (size_ > 1) MPI_Bcast(&flag, 1, MPI_INT, 0, communicator(*this));
  return flag != 0;
}

std::optional<std::string> Context::firstMessage(const std::optional<std::string>& mine) const {
  if (size_ == 1) return mine;
  int first = mine ? rank_ : size_;
  MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, communicator(*this));
  if (first == size_) return std::nullopt;
  std::string message = rank_ == first ? *mine : std::string();
  int length = static_cast<int>(message.size());
  MPI_Bcast(&length, 1, MPI_INT, first, communicator(*this));
  message.resize(static_cast<std::size_t>(length));
  MPI_Bcast(message.data(), length, MPI_CHAR, first, communicator(*this));
  return message;
}

}  // namespace silodem::parallel
