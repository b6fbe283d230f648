#pragma once
// Internal to the run module: each part of a run that holds state saves it into a checkpoint under
// named datasets and restores it from there; a checkpoint that does not fit the scene is refused.
#include <stdexcept>

namespace silodem::run {

// Thrown by a part's restore(): what in the checkpoint does not fit the scene (Simulation::restore says
// which file and what to do).
struct CheckpointMismatch : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace silodem::run
