#pragma once
// Runs a scene on one rank, its output file out.h5 in a fresh folder under the tests' temporary folder;
// returns the file's path (the caller removes the folder once it has read the file).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "silodem/run/simulation.hpp"

namespace silodem::testing {

inline std::string runToFile(scene::Scene s, const std::string& folder) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / folder;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  s.output.file = (dir / "out.h5").string();
  parallel::Context context;
  run::Simulation sim(s, context, {.quiet = true});
  sim.run();
  return s.output.file;  // the simulation, gone, has closed it
}

}  // namespace silodem::testing
