// The software renderer: where things land on the image, what hides what, line widths, colours, the
// independence of drawing order, the errors, the legend's survival in small images, PNG round trips.
// Pixel (i, j) is column i, row j from the top; its centre is at (i + 0.5, j + 0.5).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <tuple>

#include "silodem/core/error.hpp"
#include "silodem/render/render.hpp"

namespace silodem::render {
namespace {

struct Pixel {
  int r, g, b;
  bool operator==(const Pixel&) const = default;
};

Pixel at(const Image& image, int i, int j) {
  const std::uint8_t* p = &image.rgb[(static_cast<std::size_t>(j) * image.width + i) * 3];
  return {p[0], p[1], p[2]};
}
bool background(const Pixel& p) { return p.r == 255 && p.g == 255 && p.b == 255; }

// Centroid (in continuous pixel coordinates) and count of the pixels that pass `select`.
template <class Select>
void coverage(const Image& image, Select select, double& x, double& y, int& count) {
  x = y = 0.0;
  count = 0;
  for (int j = 0; j < image.height; ++j)
    for (int i = 0; i < image.width; ++i)
      if (select(at(image, i, j))) x += i + 0.5, y += j + 0.5, ++count;
  if (count) x /= count, y /= count;
}

// A parallel view along +y (right = +x, up = +z) with the camera's centre at (0, -10, 0).
ViewOptions frontParallel(int width, int height, double viewHeight) {
  ViewOptions o;
  o.projection = Projection::Parallel;
  o.position = Vec3(0, -10, 0);
  o.target = Vec3(0, 0, 0);
  o.up = Vec3(0, 0, 1);
  o.viewHeight = viewHeight;
  o.width = width;
  o.height = height;
  o.color = ColorField::Grey;
  o.walls = WallStyle::None;
  o.legend = false;
  return o;
}

void addParticle(FrameData& d, const Vec3& p, double r, double field = 0.0) {
  d.position.push_back(p);
  d.radius.push_back(r);
  d.field.push_back(field);
}

std::string messageOf(const ViewOptions& o, const FrameData& d) {
  parallel::Context context;
  try {
    render(o, d, context);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// 1. Parallel: centre and size of a sphere's disc, ±1 px.
TEST(Render, ParallelSphereLandsWhereProjected) {
  parallel::Context context;
  const ViewOptions o = frontParallel(200, 100, 2.0);  // 0.02 m per px
  const double s = 2.0 / 100;
  struct Case {
    Vec3 centre;
    double radius;
  };
  for (const Case& c : {Case{Vec3(0, 0, 0), 0.5}, Case{Vec3(0.6, 0.3, -0.3), 0.3}}) {
    FrameData d;
    addParticle(d, c.centre, c.radius);
    const Image image = render(o, d, context);
    ASSERT_EQ(image.width, 200);
    ASSERT_EQ(image.height, 100);
    double x, y;
    int count;
    coverage(
        image, [](Pixel p) { return !background(p); }, x, y, count);
    const double expectedX = 100 + c.centre.x() / s, expectedY = 50 - c.centre.z() / s;
    EXPECT_NEAR(x, expectedX, 1.0);
    EXPECT_NEAR(y, expectedY, 1.0);
    EXPECT_NEAR(std::sqrt(count / std::numbers::pi), c.radius / s, 1.0);
  }
}

// 2. Perspective: a sphere of radius r at distance d on the axis covers a disc of radius F tan(asin(r/d)),
// F = (height/2) / tan(fov/2). Each radius ±1 px, their ratio within 3 %.
TEST(Render, PerspectiveSizeFallsWithDistance) {
  parallel::Context context;
  ViewOptions o;
  o.projection = Projection::Perspective;
  o.position = Vec3(0, 0, 0);
  o.target = Vec3(0, 1, 0);
  o.up = Vec3(0, 0, 1);
  o.fov = 30.0;
  o.width = o.height = 400;
  o.color = ColorField::Grey;
  o.walls = WallStyle::None;
  o.legend = false;
  const double focal = 200.0 / std::tan(15.0 * std::numbers::pi / 180.0);
  const double r = 0.5, d1 = 5.0, d2 = 10.0;
  double measured[2], expected[2];
  for (int k = 0; k < 2; ++k) {
    const double d = k == 0 ? d1 : d2;
    FrameData data;
    addParticle(data, Vec3(0, d, 0), r);
    const Image image = render(o, data, context);
    double x, y;
    int count;
    coverage(
        image, [](Pixel p) { return !background(p); }, x, y, count);
    EXPECT_NEAR(x, 200.0, 1.0);
    EXPECT_NEAR(y, 200.0, 1.0);
    measured[k] = std::sqrt(count / std::numbers::pi);
    expected[k] = focal * std::tan(std::asin(r / d));
    EXPECT_NEAR(measured[k], expected[k], 1.0) << "distance " << d;
  }
  EXPECT_NEAR(measured[0] / measured[1], expected[0] / expected[1], 0.03 * expected[0] / expected[1]);
  EXPECT_NEAR(measured[0] / measured[1], d2 / d1, 0.05 * d2 / d1);  // nearly d2 / d1 for small spheres
}

// Perspective screen rectangles: spheres off the axis, and one straddling the camera plane beside the
// camera, cover exactly the pixels whose rays hit them (brute force over the whole image; a pixel may
// differ where a ray grazes the sphere within rounding).
TEST(Render, PerspectiveCoverageMatchesRays) {
  parallel::Context context;
  ViewOptions o;
  o.position = Vec3(0, 0, 0);
  o.target = Vec3(0, 1, 0);
  o.up = Vec3(0, 0, 1);
  o.fov = 60.0;
  o.width = 240;
  o.height = 160;
  o.color = ColorField::Grey;
  o.walls = WallStyle::None;
  o.legend = false;
  const double focal = 80.0 / std::tan(30.0 * std::numbers::pi / 180.0);
  for (const Vec3& centre : {Vec3(1.5, 4, -0.8), Vec3(1.2, 0.5, 0.3), Vec3(-0.4, 0.3, 1.1)}) {
    const double r = 1.0;
    FrameData d;
    addParticle(d, centre, r);
    const Image image = render(o, d, context);
    int mismatches = 0, hits = 0;
    for (int j = 0; j < o.height; ++j)
      for (int i = 0; i < o.width; ++i) {
        // The ray through the pixel centre in world coordinates: right +x, up +z, forward +y.
        const Vec3 dir = Vec3((i + 0.5 - 120) / focal, 1.0, (80 - (j + 0.5)) / focal).normalized();
        const double b = dir.dot(centre), c = centre.squaredNorm() - r * r, disc = b * b - c;
        const bool hit = disc >= 0 && b - std::sqrt(disc) > 0;
        hits += hit;
        mismatches += hit != !background(at(image, i, j));
      }
    EXPECT_GT(hits, 100) << centre.transpose();
    EXPECT_LE(mismatches, 2) << centre.transpose();
  }
}

// A square wall in the plane y = 0, its normal towards -y (the camera's side in the front views).
FrameData::WallShape squareWall(double half, bool towardsCamera = true) {
  FrameData::WallShape w;
  w.vertices = {Vec3(-half, 0, -half), Vec3(half, 0, -half), Vec3(half, 0, half), Vec3(-half, 0, half)};
  if (!towardsCamera) std::reverse(w.vertices.begin(), w.vertices.end());
  return w;
}

// 3. Wireframe: the edges (1.5 px wide) of a square wall lie on the hand-projected vertices, the inside
// stays background. Parallel and perspective.
TEST(Render, WireframeWallEdgesLandOnProjectedVertices) {
  parallel::Context context;
  for (const Projection projection : {Projection::Parallel, Projection::Perspective}) {
    ViewOptions o = frontParallel(200, 200, 4.0);
    o.projection = projection;
    o.particles = false;
    o.walls = WallStyle::Wireframe;
    FrameData d;
    d.walls.push_back(squareWall(1.0));
    const Image image = render(o, d, context);
    // The corners' projections: parallel 0.02 m per px; perspective F x / z with z = 10.
    const double focal = 100.0 / std::tan(15.0 * std::numbers::pi / 180.0);
    const double half = projection == Projection::Parallel ? 1.0 / 0.02 : focal * 1.0 / 10.0;
    const double lo = 100 - half, hi = 100 + half;  // columns and rows alike
    const Pixel edge{40, 40, 40};
    int checked = 0;
    // Pixels whose centre is within 0.5 px of an edge line, away from the corners.
    for (int k = static_cast<int>(lo) + 2; k < static_cast<int>(hi) - 2; ++k) {
      for (int m = 0; m < 200; ++m) {
        const double c = m + 0.5;
        if (std::abs(c - lo) <= 0.5 || std::abs(c - hi) <= 0.5) {
          EXPECT_EQ(at(image, k, m), edge) << "column " << k << " row " << m;  // top and bottom edges
          EXPECT_EQ(at(image, m, k), edge) << "column " << m << " row " << k;  // left and right edges
          checked += 2;
        }
      }
    }
    EXPECT_GE(checked, 4 * static_cast<int>(2 * half - 6));  // 1 or 2 rows per edge
    // The inside, 2 px clear of the edges, and the outside are background.
    for (int j = 0; j < 200; ++j)
      for (int i = 0; i < 200; ++i) {
        const double x = i + 0.5, y = j + 0.5;
        const bool in = x > lo + 2 && x < hi - 2 && y > lo + 2 && y < hi - 2;
        const bool out = x < lo - 2 || x > hi + 2 || y < lo - 2 || y > hi + 2;
        if (in || out) {
          EXPECT_TRUE(background(at(image, i, j))) << "column " << i << " row " << j;
        }
      }
  }
}

// 4. A solid wall hides a sphere behind it, not one in front; the side facing the camera decides the
// colour: the active side grey-blue, the inactive side tinted orange.
TEST(Render, SolidWallHidesWhatIsBehind) {
  parallel::Context context;
  ViewOptions o = frontParallel(200, 200, 4.0);
  o.walls = WallStyle::Solid;
  auto greyPixels = [](const Image& image) {  // the grey sphere: R = G = B, not background
    int n = 0;
    for (int j = 0; j < image.height; ++j)
      for (int i = 0; i < image.width; ++i) {
        const Pixel p = at(image, i, j);
        if (!background(p) && p.r == p.g && p.g == p.b) ++n;
      }
    return n;
  };
  FrameData behind;
  behind.walls.push_back(squareWall(1.0));
  addParticle(behind, Vec3(0, 1, 0), 0.3);
  EXPECT_EQ(greyPixels(render(o, behind, context)), 0);

  FrameData before = behind;
  before.position[0] = Vec3(0, -1, 0);
  EXPECT_GT(greyPixels(render(o, before, context)), 500);  // about π 15² ≈ 700

  // The wall's colour at a pixel off the sphere: (190, 195, 205) × (0.55 + 0.45 |n·L|) with n = -y and
  // L = normalize(-f + 0.5 u - 0.3 r) = normalize(-0.3, -1, 0.5).
  const double light = 0.55 + 0.45 * (1.0 / std::sqrt(0.09 + 1.0 + 0.25));
  auto scaled = [&](int r, int g, int b) {
    return Pixel{static_cast<int>(std::lround(r * light)), static_cast<int>(std::lround(g * light)),
                 static_cast<int>(std::lround(b * light))};
  };
  const Image front = render(o, behind, context);
  EXPECT_EQ(at(front, 60, 60), scaled(190, 195, 205));
  EXPECT_EQ(at(front, 100, 100), scaled(190, 195, 205));  // over the hidden sphere

  FrameData reversed;
  reversed.walls.push_back(squareWall(1.0, false));
  addParticle(reversed, Vec3(0, 1, 0), 0.3);
  const Image back = render(o, reversed, context);
  const Pixel tinted = at(back, 60, 60);
  EXPECT_EQ(tinted, scaled(215, 160, 120));
  EXPECT_GT(tinted.r, tinted.b + 50);  // distinguishable from the active side
  EXPECT_EQ(greyPixels(back), 0);      // an inactive side hides too

  // Switched-off walls: hidden by default, dashed edges on request.
  FrameData off = behind;
  off.walls[0].active = false;
  EXPECT_GT(greyPixels(render(o, off, context)), 500);
  o.inactiveWalls = InactiveWalls::Dashed;
  const Image dashed = render(o, off, context);
  int dark = 0, gaps = 0;
  for (int i = 52; i < 148; ++i) {  // the top edge, row 50 (centre 50.5, edge at 50)
    const Pixel p = at(dashed, i, 50);
    if (p == Pixel{40, 40, 40}) ++dark;
    if (background(p)) ++gaps;
  }
  EXPECT_NEAR(dark, 96 * 8 / 14, 8);
  EXPECT_NEAR(gaps, 96 * 6 / 14, 8);
}

// Walls by pressure: a wall drawn as its edges alone and two map cells (its left and right halves) as faces
// coloured by their pressure between the range's ends, light (the low end) to dark red (the high end),
// shaded as plain walls are; the walls' colour bar sits at the top left.
TEST(Render, WallCellsColouredByPressure) {
  parallel::Context context;
  ViewOptions o = frontParallel(200, 200, 4.0);
  o.walls = WallStyle::Combined;
  o.wallColor = WallColor::Pressure;
  FrameData d;
  FrameData::WallShape wall = squareWall(1.0);
  wall.face = false;
  d.walls.push_back(wall);
  for (const auto& [x0, x1, value] : {std::tuple{-1.0, 0.0, 100.0}, std::tuple{0.0, 1.0, 300.0}}) {
    FrameData::WallShape cell;
    cell.vertices = {Vec3(x0, 0, -1), Vec3(x1, 0, -1), Vec3(x1, 0, 1), Vec3(x0, 0, 1)};
    cell.edges = false;
    cell.value = value;
    d.walls.push_back(cell);
  }
  addParticle(d, Vec3(0, 5, 0), 0.01);  // behind the wall: something to draw besides it
  const double light = 0.55 + 0.45 * (1.0 / std::sqrt(0.09 + 1.0 + 0.25));
  auto scaled = [&](int r, int g, int b) {
    return Pixel{static_cast<int>(std::lround(r * light)), static_cast<int>(std::lround(g * light)),
                 static_cast<int>(std::lround(b * light))};
  };
  const Image image = render(o, d, context);
  EXPECT_EQ(at(image, 70, 120), scaled(255, 255, 204)) << "the low end (100 Pa)";
  EXPECT_EQ(at(image, 130, 120), scaled(128, 0, 38)) << "the high end (300 Pa)";
  EXPECT_EQ(at(image, 100, 50), (Pixel{40, 40, 40})) << "the wall's own edge";
  o.wallRange = std::array<double, 2>{0.0, 400.0};
  const Image ranged = render(o, d, context);
  EXPECT_EQ(at(ranged, 70, 120), scaled(254, 217, 118)) << "100 Pa of 0..400: a quarter up the map";
  o.legend = true;
  const Image legend = render(o, d, context);
  int heat = 0;  // the bar's dark red end, in the top left corner
  for (int j = 0; j < 60; ++j)
    for (int i = 0; i < 30; ++i)
      if (at(legend, i, j) == Pixel{128, 0, 38} || at(legend, i, j).r > 120 && at(legend, i, j).g < 20) ++heat;
  EXPECT_GT(heat, 5);
}

// 5. Force lines: width forceWidth × force / forceMax (±1 px), flat colours: pairs blue, walls red.
TEST(Render, ForceLinesWidthAndColour) {
  parallel::Context context;
  ViewOptions o = frontParallel(200, 200, 4.0);  // 0.02 m per px, row = 100 - z / 0.02
  o.particles = false;
  o.forces = true;
  o.forceWidth = 9.0;
  o.forceMax = 3.0;
  FrameData d;
  addParticle(d, Vec3(-1, 0, 0), 0.1);
  addParticle(d, Vec3(1, 0, 0), 0.1);
  // Centre lines on pixel centres: rows 40.5, 100.5 and 160.5.
  auto line = [](double z, double force) {
    FrameData::Line l;
    l.from = Vec3(-1, 0, z);
    l.to = Vec3(1, 0, z);
    l.force = force;
    return l;
  };
  d.pairLines = {line(1.19, 1.0), line(-0.01, 3.0)};
  d.wallLines = {line(-1.21, 2.0)};
  d.pairLines.push_back(line(0.5, 0.0));  // no force: not drawn
  const Image image = render(o, d, context);
  const Pixel blue{40, 90, 230}, red{220, 40, 40};
  auto runAt = [&](int column, int fromRow, int toRow, Pixel colour) {
    int n = 0;
    for (int j = fromRow; j < toRow; ++j) n += at(image, column, j) == colour;
    return n;
  };
  EXPECT_NEAR(runAt(100, 20, 60, blue), 3, 1);
  EXPECT_NEAR(runAt(100, 80, 120, blue), 9, 1);
  EXPECT_NEAR(runAt(100, 140, 180, red), 6, 1);
  EXPECT_EQ(runAt(100, 60, 80, blue), 0);  // the zero-force line
  // Flat caps at the ends' projections, columns 50 and 150.
  EXPECT_EQ(at(image, 51, 100), blue);
  EXPECT_EQ(at(image, 148, 100), blue);
  EXPECT_TRUE(background(at(image, 48, 100)));
  EXPECT_TRUE(background(at(image, 151, 100)));
  const Pixel b = at(image, 100, 100);
  EXPECT_GT(b.b, b.r);
  EXPECT_GT(b.b, b.g);

  // Without forceMax the largest shown force gets forceWidth: the force-3 line 9 px.
  o.forceMax.reset();
  const Image fitted = render(o, d, context);
  int n = 0;
  for (int j = 80; j < 120; ++j) n += at(fitted, 100, j) == blue;
  EXPECT_NEAR(n, 9, 1);

  // Over the particles they join (drawn on their front), and hidden by a particle in front.
  o.particles = true;
  FrameData joined;
  addParticle(joined, Vec3(-0.5, 0, 0), 0.5);
  addParticle(joined, Vec3(0.5, 0, 0), 0.5);
  FrameData::Line l;
  l.from = Vec3(-0.5, 0, 0);
  l.to = Vec3(0.5, 0, 0);
  l.fromRadius = l.toRadius = 0.5;
  l.force = 1.0;
  joined.pairLines = {l};
  EXPECT_EQ(at(render(o, joined, context), 75, 100), blue);  // over the left sphere's centre
  addParticle(joined, Vec3(-0.5, -2, 0), 0.2);               // a sphere in front of it
  EXPECT_NE(at(render(o, joined, context), 75, 100), blue);
}

// A random frame: particles with a field, lines and walls.
FrameData randomFrame(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), r(0.02, 0.12), f(0.0, 5.0);
  FrameData d;
  for (int k = 0; k < 300; ++k) addParticle(d, Vec3(u(rng), u(rng), u(rng)), r(rng), f(rng));
  for (int k = 0; k < 100; ++k) {
    FrameData::Line l;
    const int a = static_cast<int>(rng() % 300), b = static_cast<int>(rng() % 300);
    l.from = d.position[a], l.to = d.position[b];
    l.fromRadius = d.radius[a], l.toRadius = d.radius[b];
    l.force = f(rng);
    (k % 3 ? d.pairLines : d.wallLines).push_back(l);
  }
  FrameData::WallShape floor;
  floor.vertices = {Vec3(-1.5, -1.5, -1.2), Vec3(1.5, -1.5, -1.2), Vec3(1.5, 1.5, -1.2), Vec3(-1.5, 1.5, -1.2)};
  d.walls.push_back(floor);
  FrameData::WallShape side;
  side.vertices = {Vec3(1.3, -1.5, -1.2), Vec3(1.3, 1.5, -1.2), Vec3(1.3, 0, 1.5), Vec3::Zero()};
  side.vertexCount = 3;
  d.walls.push_back(side);
  d.cells = {Box{Vec3(-1, -1, -1), Vec3(0, 0, 0)}, Box{Vec3(0, 0, 0), Vec3(1, 1, 1)}};
  d.domains = {{Box{Vec3(-1, -1, -1), Vec3(1, 0, 1)}, 0}, {Box{Vec3(-1, 0, -1), Vec3(1, 1, 1)}, 1}};
  d.fieldLabel = "speed [m/s]";
  return d;
}

// 6. The picture does not depend on the order of particles and lines, nor on duplicates: bit-identical.
TEST(Render, IndependentOfOrderAndDuplicates) {
  parallel::Context context;
  std::mt19937 rng(7);
  const FrameData d = randomFrame(rng);
  for (const Projection projection : {Projection::Perspective, Projection::Parallel}) {
    ViewOptions o;
    o.projection = projection;
    o.width = 320;
    o.height = 240;
    o.forces = true;
    o.legend = true;
    const Image reference = render(o, d, context);

    std::vector<std::size_t> order(d.position.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::shuffle(order.begin(), order.end(), rng);
    FrameData shuffled = d;
    shuffled.position.clear(), shuffled.radius.clear(), shuffled.field.clear();
    for (std::size_t k : order) addParticle(shuffled, d.position[k], d.radius[k], d.field[k]);
    for (std::size_t k = 0; k < 40; ++k) addParticle(shuffled, d.position[k], d.radius[k], d.field[k]);  // duplicates
    std::shuffle(shuffled.pairLines.begin(), shuffled.pairLines.end(), rng);
    std::shuffle(shuffled.wallLines.begin(), shuffled.wallLines.end(), rng);
    shuffled.pairLines.push_back(shuffled.pairLines.front());
    std::reverse(shuffled.walls.begin(), shuffled.walls.end());
    std::reverse(shuffled.cells.begin(), shuffled.cells.end());
    const Image image = render(o, shuffled, context);
    ASSERT_EQ(image.rgb.size(), reference.rgb.size());
    EXPECT_TRUE(image.rgb == reference.rgb);
    int drawn = 0;
    for (std::size_t k = 0; k < image.rgb.size(); k += 3) drawn += image.rgb[k] != 255 || image.rgb[k + 1] != 255;
    EXPECT_GT(drawn, 320 * 240 / 10);  // not an empty picture
  }
}

// 7. Errors name the problem.
TEST(Render, ErrorsNameTheProblem) {
  FrameData d;
  addParticle(d, Vec3(0, 0, 0), 1.0);
  ViewOptions o;
  o.color = ColorField::Grey;
  o.position = Vec3(0.2, 0.1, 0);
  o.target = Vec3(0, 5, 0);
  for (const Projection projection : {Projection::Perspective, Projection::Parallel}) {
    o.projection = projection;
    const std::string m = messageOf(o, d);
    EXPECT_NE(m.find("the camera at (0.2, 0.1, 0) is inside the particle at (0, 0, 0) of radius 1"), std::string::npos)
        << m;
    EXPECT_NE(m.find("move the camera"), std::string::npos) << m;
  }

  ViewOptions clipped;
  clipped.clip = Box{Vec3(5, 5, 5), Vec3(6, 6, 6)};
  std::string m = messageOf(clipped, d);
  EXPECT_NE(m.find("nothing to draw"), std::string::npos) << m;
  EXPECT_NE(m.find("clip box (5, 5, 5)"), std::string::npos) << m;
  m = messageOf(ViewOptions{}, FrameData{});
  EXPECT_NE(m.find("nothing to draw"), std::string::npos) << m;

  ViewOptions up;
  up.position = Vec3(0, -5, 0);
  up.target = Vec3(0, 0, 0);
  up.up = Vec3(0, 2, 0);
  m = messageOf(up, d);
  EXPECT_NE(m.find("up vector is parallel to its view direction"), std::string::npos) << m;
  ViewOptions top;
  top.preset = Preset::Top;
  top.up = Vec3(0, 0, 1);
  m = messageOf(top, d);
  EXPECT_NE(m.find("up vector is parallel"), std::string::npos) << m;

  ViewOptions same;
  same.position = same.target = Vec3(3, 3, 3);
  m = messageOf(same, d);
  EXPECT_NE(m.find("position and target are the same point"), std::string::npos) << m;

  FrameData bad = d;
  bad.field.clear();
  m = messageOf(ViewOptions{}, bad);
  EXPECT_NE(m.find("values of the colour field"), std::string::npos) << m;
}

// 8. Colours: the range's ends get the map's end colours (viridis: dark purple, yellow) at the brightest
// pixel of each sphere (channels within 4, the shading there is ~1); grey mode is grey.
TEST(Render, ColourMapEndsAndGrey) {
  parallel::Context context;
  ViewOptions o = frontParallel(200, 100, 2.0);
  o.color = ColorField::Speed;
  o.range = std::array<double, 2>{1.0, 2.0};
  FrameData d;
  addParticle(d, Vec3(-0.5, 0, 0), 0.4, 0.5);  // below lo: clamped to lo
  addParticle(d, Vec3(0.5, 0, 0), 0.4, 2.0);
  const Image image = render(o, d, context);
  auto brightest = [&](int i0, int i1) {
    Pixel best{0, 0, 0};
    for (int j = 0; j < image.height; ++j)
      for (int i = i0; i < i1; ++i) {
        const Pixel p = at(image, i, j);
        if (!background(p) && p.r + p.g + p.b > best.r + best.g + best.b) best = p;
      }
    return best;
  };
  const Pixel lo = brightest(0, 100), hi = brightest(100, 200);
  EXPECT_NEAR(lo.r, 68, 4);
  EXPECT_NEAR(lo.g, 1, 4);
  EXPECT_NEAR(lo.b, 84, 4);
  EXPECT_GT(lo.b, lo.r);  // purple: blue dominant, then red
  EXPECT_GT(lo.r, lo.g);
  EXPECT_NEAR(hi.r, 253, 4);
  EXPECT_NEAR(hi.g, 231, 4);
  EXPECT_NEAR(hi.b, 37, 4);
  EXPECT_GT(hi.r, hi.b + 150);  // yellow
  EXPECT_GT(hi.g, hi.b + 150);

  // Without a range the field's own min and max are the ends.
  FrameData own;
  addParticle(own, Vec3(-0.5, 0, 0), 0.4, 10.0);
  addParticle(own, Vec3(0.5, 0, 0), 0.4, 20.0);
  o.range.reset();
  const Image fitted = render(o, own, context);
  EXPECT_EQ(fitted.rgb, image.rgb);

  // Categories: tab10.
  o.color = ColorField::Material;
  FrameData materials;
  addParticle(materials, Vec3(0, 0, 0), 0.4, 3.0);  // tab10 red (214, 39, 40)
  const Image red = render(o, materials, context);
  const Pixel centre = at(red, 100, 50);
  EXPECT_GT(centre.r, 2 * centre.g);
  EXPECT_GT(centre.r, 2 * centre.b);

  o.color = ColorField::Grey;
  const Image grey = render(o, d, context);
  int drawn = 0;
  for (int j = 0; j < grey.height; ++j)
    for (int i = 0; i < grey.width; ++i) {
      const Pixel p = at(grey, i, j);
      if (background(p)) continue;
      ++drawn;
      EXPECT_EQ(p.r, p.g);
      EXPECT_EQ(p.g, p.b);
    }
  EXPECT_GT(drawn, 2000);
  const Pixel g = at(grey, 75, 50);  // the left sphere's centre
  EXPECT_LE(g.r, 200);
  EXPECT_GE(g.r, 50);  // at least the ambient 0.25 × 200
}

// 9. writePng then readPng gives the same pixels.
TEST(Render, PngRoundTrip) {
  char folder[] = "/tmp/silodem_render_test_XXXXXX";
  ASSERT_NE(mkdtemp(folder), nullptr);
  const std::string path = std::string(folder) + "/picture.png";
  Image image{37, 23, {}};
  std::mt19937 rng(3);
  for (int k = 0; k < 37 * 23 * 3; ++k) image.rgb.push_back(static_cast<std::uint8_t>(rng()));
  writePng(path, image);
  const Image back = readPng(path);
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 23);
  EXPECT_TRUE(back.rgb == image.rgb);
  std::filesystem::remove_all(folder);
  EXPECT_THROW(readPng(std::string(folder) + "/missing.png"), InputError);
  EXPECT_THROW(writePng(std::string(folder) + "/no/such/folder.png", image), InputError);
}

// The default fits put everything inside the picture, and fill a fair part of it.
TEST(Render, DefaultFitShowsEverything) {
  parallel::Context context;
  std::mt19937 rng(11);
  FrameData d;
  std::uniform_real_distribution<double> u(0.0, 2.0);
  for (int k = 0; k < 200; ++k) addParticle(d, Vec3(u(rng), 0.5 * u(rng), 3.0 + u(rng)), 0.05);
  for (const Preset preset : {Preset::Front, Preset::Side, Preset::Top, Preset::Iso})
    for (const Projection projection : {Projection::Perspective, Projection::Parallel}) {
      ViewOptions o;
      o.preset = preset;
      o.projection = projection;
      o.width = 160;
      o.height = 90;
      o.color = ColorField::Grey;
      RenderTimes times;
      const Image image = render(o, d, context, &times);
      int border = 0, drawn = 0;
      int iLo = image.width, iHi = -1, jLo = image.height, jHi = -1;
      for (int j = 0; j < image.height; ++j)
        for (int i = 0; i < image.width; ++i) {
          if (background(at(image, i, j))) continue;
          ++drawn;
          if (i == 0 || j == 0 || i == image.width - 1 || j == image.height - 1) ++border;
          iLo = std::min(iLo, i), iHi = std::max(iHi, i), jLo = std::min(jLo, j), jHi = std::max(jHi, j);
        }
      EXPECT_EQ(border, 0) << static_cast<int>(preset) << " " << static_cast<int>(projection);
      // The drawing spans at least a third of the width or of the height.
      EXPECT_TRUE(iHi - iLo > image.width / 3 || jHi - jLo > image.height / 3)
          << static_cast<int>(preset) << " " << static_cast<int>(projection);
      EXPECT_GE(times.draw, 0.0);
      EXPECT_GE(times.composite, 0.0);
      EXPECT_GE(times.finish, 0.0);
    }
}

// The clip box: a particle is shown iff its centre is inside; walls and cells are cut per fragment.
TEST(Render, ClipBoxCutsTheFrame) {
  parallel::Context context;
  ViewOptions o = frontParallel(200, 200, 4.0);
  o.walls = WallStyle::Solid;
  o.clip = Box{Vec3(-2, -2, -2), Vec3(0, 2, 2)};  // x <= 0 only
  FrameData d;
  addParticle(d, Vec3(-0.5, -1, 0), 0.3);
  addParticle(d, Vec3(0.5, -1, 0), 0.3);
  d.walls.push_back(squareWall(1.0));
  const Image image = render(o, d, context);
  auto grey = [](Pixel p) { return !background(p) && p.r == p.g && p.g == p.b; };
  EXPECT_TRUE(grey(at(image, 75, 100)));        // the left sphere
  EXPECT_FALSE(grey(at(image, 125, 100)));      // the right one is gone
  EXPECT_FALSE(background(at(image, 60, 60)));  // the wall's left half
  EXPECT_TRUE(background(at(image, 140, 60)));  // its right half is cut away
}

// Cells and rank domains: outlines in grey and in the rank's tab10 colour.
TEST(Render, CellsAndDomains) {
  parallel::Context context;
  ViewOptions o = frontParallel(200, 200, 4.0);
  o.particles = false;
  FrameData d;
  addParticle(d, Vec3(0, 0, 0), 0.1);
  d.cells = {Box{Vec3(-1, -1, -1), Vec3(0, 0, 0)}};
  d.domains = {{Box{Vec3(0, -1, 0), Vec3(1, 0, 1)}, 1}};
  const Image image = render(o, d, context);
  EXPECT_EQ(at(image, 75, 100), (Pixel{150, 150, 150}));  // the cell's top edge, z = 0 at row 100
  EXPECT_EQ(at(image, 75, 150), (Pixel{150, 150, 150}));  // its bottom edge, z = -1 at row 150
  EXPECT_EQ(at(image, 125, 50), (Pixel{255, 127, 14}));   // the domain's top edge: tab10 orange
  EXPECT_TRUE(background(at(image, 75, 125)));
}

// The legend fits small pictures and marks large ones; the picture elsewhere is untouched.
TEST(Render, LegendInSmallAndLargePictures) {
  parallel::Context context;
  std::mt19937 rng(5);
  FrameData d = randomFrame(rng);
  d.categories = {"steel", "glass", "a material with a long name"};
  for (const ColorField field : {ColorField::Speed, ColorField::Material}) {
    FrameData data = d;
    if (field == ColorField::Material)
      for (auto& v : data.field) v = std::floor(v) > 2 ? 2 : std::floor(v);
    for (const auto size : {std::array<int, 2>{64, 64}, std::array<int, 2>{16, 9}, std::array<int, 2>{640, 360}}) {
      ViewOptions o;
      o.color = field;
      o.width = size[0];
      o.height = size[1];
      o.legend = false;
      const Image plain = render(o, data, context);
      o.legend = true;
      const Image marked = render(o, data, context);
      ASSERT_EQ(marked.rgb.size(), static_cast<std::size_t>(size[0]) * size[1] * 3);
      if (size[0] < 64) continue;
      int black = 0, changedLeft = 0;
      for (int j = 0; j < marked.height; ++j)
        for (int i = 0; i < marked.width; ++i) {
          black += at(marked, i, j) == Pixel{0, 0, 0} && at(plain, i, j) != Pixel{0, 0, 0};
          if (i < marked.width / 4) changedLeft += !(at(marked, i, j) == at(plain, i, j));
        }
      EXPECT_GT(black, 20) << size[0];  // text and outlines
      if (size[0] >= 640) {
        EXPECT_EQ(changedLeft, 0);
      }
    }
  }
}

}  // namespace
}  // namespace silodem::render
