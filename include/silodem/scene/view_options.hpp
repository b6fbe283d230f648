#pragma once
// The view options by name, one table for the command line (`--force-width 8`) and the scene
// (`force_width = 8` in a render stage or [output.render]): what each accepts, and the checks.
#include <string>
#include <string_view>
#include <vector>

#include "silodem/core/error.hpp"
#include "silodem/render/view.hpp"

namespace silodem::scene {

struct ViewOptionInfo {
  std::string_view name;     // scene spelling; the command line uses '-' for '_'
  std::string_view accepts;  // for messages and usage: "\"parallel\" or \"perspective\""
  bool flag = false;         // a yes/no option: `--forces` / `--no-forces` on the command line
};
const std::vector<ViewOptionInfo>& viewOptions();

// Sets option `name` from its value written as text ("8", "1, 2, 3", "speed", "1920x1080", "true");
// `spelled` is how the user wrote the option ("--fov", "render.fov"). Throws InputError at `where`
// saying what was wrong and what is allowed; an unknown name suggests the nearest known one.
void applyViewOption(render::ViewOptions& view, std::string_view name, std::string_view text,
                     const SourceLocation& where, std::string_view spelled);

}  // namespace silodem::scene
