#pragma once
// What a picture shows and from where: the view options of `silodem render`, of a scene's render
// stage and of [output.render] (scene/view_options.hpp reads them from text).
#include <array>
#include <optional>

#include "silodem/core/vec3.hpp"

namespace silodem::render {

enum class Projection { Parallel, Perspective };
enum class Preset { Front, Side, Top, Iso };  // looking along +y, along -x, down -z, from (+x, -y, +z)
enum class ColorField { Grey, Speed, Radius, Material, Id, Rank, Contacts };
enum class WallStyle { None, Wireframe, Solid, Combined };
enum class InactiveWalls { Hidden, Dashed };  // walls switched off
enum class CellStyle { None, All, Occupied };
enum class WallColor { Plain, Pressure };  // pressure: each wall's load map cells by their pressure

struct Box {
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();
};

struct ViewOptions {
  Preset preset = Preset::Iso;
  Projection projection = Projection::Perspective;
  std::optional<Vec3> position;      // default: from the preset's direction, far enough to fit the view
  std::optional<Vec3> target;        // default: the centre of what is shown
  std::optional<Vec3> up;            // default: +z (+y for top)
  double fov = 30.0;                 // degrees across the image height, perspective
  double zoom = 1.0;                 // magnification over the fitted view
  std::optional<double> viewHeight;  // m across the image height, parallel; replaces the fit and zoom
  int width = 1280, height = 720;    // px
  ColorField color = ColorField::Speed;
  std::optional<std::array<double, 2>> range;  // of the colour map; default the field's min and max
  bool particles = true;
  bool forces = false;             // normal contact forces as lines
  double forceWidth = 8.0;         // px, of the line at forceMax
  std::optional<double> forceMax;  // N; default the largest force shown
  WallStyle walls = WallStyle::Combined;
  InactiveWalls inactiveWalls = InactiveWalls::Hidden;
  WallColor wallColor = WallColor::Plain;
  std::optional<std::array<double, 2>> wallRange;  // Pa, of the walls' colour map; default their min and max
  CellStyle cells = CellStyle::None;
  bool domains = false;     // rank domains: each rank's blocks of cells in its colour
  std::optional<Box> clip;  // only what lies inside
  bool legend = true;
};

}  // namespace silodem::render
