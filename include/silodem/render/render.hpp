#pragma once
// Pictures: what to show and from where (ViewOptions), what this rank has to draw (FrameData), and the
// collective render() that draws each rank's share into a depth buffer and composites the ranks' buffers
// by depth. Free of physics: it reads positions, radii, field values, lines and polygons.
//
// Every fragment is a 64-bit key, depth (float bits) above colour: the nearest fragment wins and a tie
// is broken by colour, so the picture does not depend on drawing order, on which rank drew what, or on a
// fragment being drawn twice. Compositing is then one element-wise minimum over ranks.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "silodem/core/vec3.hpp"
#include "silodem/parallel/context.hpp"
#include "silodem/render/view.hpp"

namespace silodem::render {

// What this rank draws. Particles, lines and cells: each once over all ranks (a duplicate is harmless,
// only slower). Walls and domains: the same on every rank, drawn by root.
struct FrameData {
  std::vector<Vec3> position;  // particle centres, m
  std::vector<double> radius;  // m
  // The value of ViewOptions::color per particle (for Material and Rank the category index); empty for Grey.
  std::vector<double> field;
  std::string fieldLabel;               // for the legend, "speed [m/s]"
  std::vector<std::string> categories;  // names of a categorical field's values (materials, ranks)

  struct Line {
    Vec3 from = Vec3::Zero(), to = Vec3::Zero();
    double fromRadius = 0.0, toRadius = 0.0;  // of the particles at the ends (0 at a wall contact point)
    double force = 0.0;                       // N, normal force magnitude
  };
  std::vector<Line> pairLines;  // particle–particle, centre to centre, from the lower id
  std::vector<Line> wallLines;  // particle–wall, centre to the contact point

  struct WallShape {
    std::array<Vec3, 4> vertices{};
    int vertexCount = 4;  // 3 or 4; the active side is where the right-hand-rule normal points
    bool active = true;
    bool face = true, edges = true;  // a load map's cell: its face alone; its wall: the edges alone
    double value = std::numeric_limits<double>::quiet_NaN();  // Pa, with WallColor::Pressure
  };
  std::vector<WallShape> walls;

  std::vector<Box> cells;  // link cells to outline
  struct Domain {
    Box box;
    int rank = 0;
  };
  std::vector<Domain> domains;  // blocks of cells and their owning rank
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major from the top row, 3 bytes a pixel
};

struct RenderTimes {
  double draw = 0.0, composite = 0.0, finish = 0.0;  // s: this rank's drawing, compositing, root's legend
};

// Collective. The picture on root, an empty image elsewhere. Throws InputError (the same message on
// every rank) when the view cannot be drawn: nothing inside the clip box, a camera inside a particle.
Image render(const ViewOptions& options, const FrameData& mine, const parallel::Context& context,
             RenderTimes* times = nullptr);

// PNG through stb (Debian's libstb-dev). Throws InputError naming the file when it cannot be written/read.
void writePng(const std::string& path, const Image& image);
// Collective: root creates the PNG's folder and writes root's image; a failure throws InputError on every rank.
void savePicture(const std::string& path, const Image& image, const parallel::Context& context);
Image readPng(const std::string& path);

}  // namespace silodem::render
