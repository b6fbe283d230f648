// [[motion]] and the move stage: what they parse to, and each bad motion's FILE:LINE:COL and message.
// kHead is lines 1-11, the floor lines 12-15, so a [[motion]] starts at line 16.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "scene/scene_test_support.hpp"
#include "silodem/scene/parse.hpp"

namespace silodem::scene {
namespace {

using testing::failsAt;
using testing::kHead;

using testing::kFloor;

std::string motion(const std::string& body) { return kHead + kFloor + "[[motion]]\n" + body + "\n"; }

TEST(Motion, EachKindParsesToItsData) {
  Scene s = parseSceneText(motion("walls = \"floor\"\nvelocity = [0, 0, -0.001]\nstart = 0.5\nstop = 1.5"), "scene.toml");
  ASSERT_EQ(s.motions.size(), 1u);
  EXPECT_EQ(s.motions[0].kind, WallMotion::Kind::Translation);
  EXPECT_EQ(s.motions[0].walls, std::vector<int>{0});
  EXPECT_DOUBLE_EQ(s.motions[0].start, 0.5);
  EXPECT_DOUBLE_EQ(s.motions[0].duration, 1.0);
  EXPECT_DOUBLE_EQ(s.motions[0].fastestPoint, 0.001);

  s = parseSceneText(motion("walls = [\"floor\"]\nvelocity = { time = [0, 1, 2], value = [[0, 0, 0], [0, 0, -2e-3], "
                            "[0, 0, 0]] }"),
                     "scene.toml");
  EXPECT_EQ(s.motions[0].velocity.time.size(), 3u);
  EXPECT_DOUBLE_EQ(s.motions[0].velocity.integral(2.0).z(), -2e-3);  // the triangle's area
  EXPECT_TRUE(std::isinf(s.motions[0].duration));

  s = parseSceneText(motion("walls = \"floor\"\noscillation = { amplitude = [0, 0, 1e-3], frequency = 10, phase = 90 }"),
                     "scene.toml");
  EXPECT_DOUBLE_EQ(s.motions[0].phase, std::numbers::pi / 2);
  EXPECT_NEAR(s.motions[0].fastestPoint, 1e-3 * 2 * std::numbers::pi * 10, 1e-15);

  s = parseSceneText(motion("walls = \"floor\"\nrotation = { axis = [0, 0, 2], point = [0, 0, 0], angular_velocity = 0.5 }"),
                     "scene.toml");
  EXPECT_DOUBLE_EQ(s.motions[0].axis.z(), 1.0);
  EXPECT_NEAR(s.motions[0].fastestPoint, 0.5 * std::sqrt(2.0), 1e-15);  // the corner farthest from the axis

  s = parseSceneText(motion("walls = \"floor\"\nservo = { direction = [0, 0, -1], pressure = 100, gain = 1e-3, max_speed = "
                            "0.01 }"),
                     "scene.toml");
  EXPECT_DOUBLE_EQ(s.motions[0].targetForce.at(0.0), 400.0);  // 100 Pa on 4 m²
  EXPECT_DOUBLE_EQ(s.motions[0].fastestPoint, 0.01);
}

TEST(Motion, AMoveStageStartsANamedMotion) {
  const Scene s = parseSceneText(motion("name = \"lower\"\nwalls = \"floor\"\nvelocity = [0, 0, -1e-3]\nduration = 2") +
                                     "[[stage]]\nmove = [\"lower\"]\n",
                                 "scene.toml");
  EXPECT_TRUE(s.motions[0].startedByStage);
  EXPECT_EQ(std::get<MoveAction>(s.stages[0].action).motions, std::vector<int>{0});
}

TEST(MotionErrors, BadMotionsNameTheirKey) {
  EXPECT_TRUE(failsAt(motion("walls = \"flor\"\nvelocity = [0, 0, 1]"), 17, 9,
                      "unknown wall \"flor\"; did you mean \"floor\"?"));
  EXPECT_TRUE(failsAt(motion("walls = \"floor\"\nrotation = { axis = [0, 0, 0], point = [0, 0, 0], angular_velocity = 1 }"),
                      18, 21, "rotation.axis must not be zero"));
  EXPECT_TRUE(failsAt(motion("walls = \"floor\"\noscillation = { amplitude = [0, 0, 1e-3], frequency = -5 }"), 18, 55,
                      "oscillation.frequency must be > 0"));
  EXPECT_TRUE(failsAt(motion("walls = \"floor\"\nvelocity = { time = [0, 2, 1], value = [[0, 0, 0], [0, 0, 1], [0, 0, 0]] }"),
                      18, 28, "velocity.time must increase"));
  EXPECT_TRUE(failsAt(motion("walls = \"floor\"\nvelocity = { time = [0, 1], value = [[0, 0, 0]] }"), 18, 37,
                      "velocity.value has 1 rows"));
  EXPECT_TRUE(failsAt(motion("walls = \"floor\"\nvelocity = [0, 0, 1]\nrotation = { axis = [0, 0, 1], point = [0, 0, 0], "
                             "angular_velocity = 1 }"),
                      19, 12, "a motion is one of velocity, oscillation, rotation, servo"));
  EXPECT_TRUE(failsAt(motion("walls = \"floor\"\nservo = { direction = [0, 0, -1], gain = 1, max_speed = 1 }"), 18, 9,
                      "servo needs one target"));
  EXPECT_TRUE(failsAt(motion("walls = \"floor\"\nvelocity = [0, 0, 1]\nstart = 2\nstop = 1"), 20, 8,
                      "stop = 1 s must be after start = 2 s"));
}

TEST(MotionErrors, OneWallOneMotionAtATime) {
  EXPECT_TRUE(failsAt(motion("walls = \"floor\"\nvelocity = [0, 0, 1]\nstop = 1") +
                          "[[motion]]\nwalls = \"floor\"\nvelocity = [0, 0, -1]\nstart = 0.5\n",
                      20, 1, "while the [[motion]] at line 16 still moves it"));
  EXPECT_TRUE(failsAt(motion("walls = \"floor\"\nvelocity = [0, 0, 1]") + "[[stage]]\nmove = [\"lift\"]\n", 20, 9,
                      "unknown motion \"lift\""));
}

// The servo's speed feeds the damping of its walls' contacts: gain × c >= 1 makes it chatter (found in
// the servo column test), so check warns from half that, naming the gain to stay below.
TEST(Motion, AServoThatWouldChatterIsWarnedOf) {
  const std::string linearHead = testing::replaced(kHead, "normal = \"hertz\"",
                                                   "normal = \"linear\"\nnormal_stiffness = 1e4\nnormal_damping = 10");
  const std::string particle =
      "[[stage]]\ncreate = { particles = [{ position = [0, 0, 0.5], radius = 0.01, material = \"glass\" }] }\n";
  auto servo = [&](double gain) {
    return linearHead + kFloor + "[[motion]]\nwalls = \"floor\"\nservo = { direction = [0, 0, 1], force = 1, gain = " +
           std::to_string(gain) + ", max_speed = 0.01 }\n" + particle;
  };
  const Scene chattering = parseSceneText(servo(0.2), "scene.toml");
  ASSERT_EQ(chattering.warnings.size(), 1u);
  EXPECT_NE(chattering.warnings[0].find("scene.toml:18:1: warning: servo.gain = 0.2 m/s per N times the damping of its "
                                        "walls' contacts (up to 10 kg/s) is 2"),
            std::string::npos)
      << chattering.warnings[0];
  EXPECT_NE(chattering.warnings[0].find("keep gain below 0.05"), std::string::npos) << chattering.warnings[0];
  EXPECT_TRUE(parseSceneText(servo(0.01), "scene.toml").warnings.empty());
}

TEST(MotionErrors, AWallTooFastForTheStepIsRefused) {
  const std::string particle =
      "[[stage]]\ncreate = { particles = [{ position = [0, 0, 0.5], radius = 0.01, material = \"glass\" }] }\n";
  // 1e-6 s steps at 2000 m/s: 2 mm per step against a tenth of 1 cm.
  EXPECT_TRUE(failsAt(motion("walls = \"floor\"\nvelocity = [0, 0, 2000]") + particle, 16, 1,
                      "more than 0.1 of the smallest radius"));
}

}  // namespace
}  // namespace silodem::scene
