#pragma once
#include <string>
#include <vector>

#include "silodem/scene/scene.hpp"

namespace silodem::scene {

// Reads, parses and validates a scene file; throws InputError with FILE:LINE:COL on any problem.
// `overrides` ("simulation.dt=1e-6", "material[beads].youngs_modulus=5e5", "stage[2].run=0.1") replace
// or add values before validation, as `silodem run --set` does.
Scene parseSceneFile(const std::string& path, const std::vector<std::string>& overrides = {});
// The same from text in memory; `path` names it in messages.
Scene parseSceneText(const std::string& text, const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace silodem::scene
