#pragma once
#include <string>

#include "silodem/scene/scene.hpp"

namespace silodem::scene {

// Reads, parses and validates a scene file; throws InputError with FILE:LINE:COL on any problem.
Scene parseSceneFile(const std::string& path);
// The same from text in memory; `path` names it in messages.
Scene parseSceneText(const std::string& text, const std::string& path);

}  // namespace silodem::scene
