#pragma once
// For parallel/ and io/ only, the modules that talk to MPI: the communicator a Context stands for.
#include <mpi.h>

#include "silodem/parallel/context.hpp"

namespace silodem::parallel {

inline MPI_Comm communicator(const Context& context) { return MPI_Comm_f2c(context.communicatorHandle()); }

}  // namespace silodem::parallel
