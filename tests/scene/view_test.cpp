// View options in a scene (render stages, [output.render]) and on the command line: one table, so the
// same names, values and messages.
#include <gtest/gtest.h>

#include <string>

#include "scene/scene_test_support.hpp"
#include "silodem/scene/parse.hpp"
#include "silodem/scene/view_options.hpp"

namespace silodem::scene {
namespace {

using testing::failsAt;
using testing::kHead;

std::string stage(const std::string& line) { return kHead + "[[stage]]\n" + line + "\n"; }

TEST(ViewOptions, RenderStageReadsEveryKind) {
  const Scene scene = parseSceneText(
      stage("render = { file = \"a.png\", camera = \"top\", projection = \"parallel\", position = [0, 0, 2], "
            "up = [0, 1, 0], zoom = 2, size = [640, 480], color = \"material\", range = [0, 1], particles = false, "
            "forces = true, force_width = 5, walls = \"wireframe\", inactive_walls = \"dashed\", cells = \"occupied\", "
            "domains = true, clip = { min = [-1, -1, 0], max = [1, 1, 0.5] }, legend = false }"),
      "scene.toml");
  ASSERT_EQ(scene.stages.size(), 1u);
  const auto& r = std::get<RenderAction>(scene.stages[0].action);
  EXPECT_EQ(r.file, "a.png");
  const render::ViewOptions& v = r.view;
  EXPECT_EQ(v.preset, render::Preset::Top);
  EXPECT_EQ(v.projection, render::Projection::Parallel);
  EXPECT_EQ(*v.position, Vec3(0, 0, 2));
  EXPECT_EQ(*v.up, Vec3(0, 1, 0));
  EXPECT_EQ(v.zoom, 2.0);
  EXPECT_EQ(v.width, 640);
  EXPECT_EQ(v.height, 480);
  EXPECT_EQ(v.color, render::ColorField::Material);
  EXPECT_EQ((*v.range)[1], 1.0);
  EXPECT_FALSE(v.particles);
  EXPECT_TRUE(v.forces);
  EXPECT_EQ(v.forceWidth, 5.0);
  EXPECT_EQ(v.walls, render::WallStyle::Wireframe);
  EXPECT_EQ(v.inactiveWalls, render::InactiveWalls::Dashed);
  EXPECT_EQ(v.cells, render::CellStyle::Occupied);
  EXPECT_TRUE(v.domains);
  EXPECT_EQ(v.clip->max, Vec3(1, 1, 0.5));
  EXPECT_FALSE(v.legend);
}

TEST(ViewOptions, OutputRenderNumbersFramesAfterTheFile) {
  const Scene scene = parseSceneText(
      kHead + "[output]\nfile = \"out/run.h5\"\ncontacts = true\nrender_every = 0.01\nrender = { color = \"id\" }\n",
      "scene.toml");
  EXPECT_TRUE(scene.output.contacts);
  EXPECT_EQ(scene.output.renderEvery, 0.01);
  EXPECT_EQ(scene.output.renderFile, "out/run_frame");
  EXPECT_EQ(scene.output.renderView.color, render::ColorField::Id);
}

TEST(ViewOptions, BadValuesSayWhatIsAllowed) {
  EXPECT_TRUE(failsAt(stage("render = { file = \"a.png\", color = \"velocity\" }"), 13, 36,
                      "render.color must be \"speed\", \"radius\", \"material\", \"id\", \"rank\", \"contacts\" or "
                      "\"grey\", got \"velocity\""));
  EXPECT_TRUE(failsAt(stage("render = { file = \"a.png\", colr = \"speed\" }"), 13, 35,
                      "unknown view option 'render.colr' (did you mean 'color'?)"));
  EXPECT_TRUE(failsAt(stage("render = { file = \"a.png\", clip = { min = [0, 0, 1], max = [1, 1, 1] } }"), 13, 35,
                      "render.clip is an empty box: its min (0, 0, 1) must be below its max (1, 1, 1) on every axis"));
  EXPECT_TRUE(failsAt(stage("render = { file = \"a.png\", fov = 0 }"), 13, 34,
                      "render.fov must be a field of view in degrees, > 0 and < 180"));
  EXPECT_TRUE(failsAt(stage("render = { file = \"a.png\", size = [10, 10] }"), 13, 35,
                      "render.size must be width and height in pixels, 16 to 16384 each"));
  EXPECT_TRUE(failsAt(stage("render = { file = \"a.png\", position = [0, 0] }"), 13, 39,
                      "render.position must be three numbers x, y, z"));
  EXPECT_TRUE(failsAt(stage("render = { color = \"speed\" }"), 13, 10,
                      "render is missing required key 'file' (the PNG file to write)"));
  EXPECT_TRUE(failsAt(kHead + "[output]\nfile = \"a.h5\"\nrender_every = 0.1\n", 14, 16,
                      "render_every needs an [output.render] table"));
}

TEST(ViewOptions, CommandLineSpellingAndMessages) {
  render::ViewOptions view;
  applyViewOption(view, "force_width", "3", {}, "--force-width");
  EXPECT_EQ(view.forceWidth, 3.0);
  applyViewOption(view, "size", "1920x1080", {}, "--size");
  EXPECT_EQ(view.width, 1920);
  applyViewOption(view, "clip", "-1,-1,-1,1,1,0", {}, "--clip");
  EXPECT_EQ(view.clip->min, Vec3(-1, -1, -1));
  try {
    applyViewOption(view, "color", "spead", {}, "--color");
    FAIL() << "accepted an unknown field";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--color must be \"speed\""), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("did you mean \"speed\""), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace silodem::scene
