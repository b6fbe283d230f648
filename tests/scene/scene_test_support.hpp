#pragma once
// Helpers for the scene tests: parse TOML text as "scene.toml" and check where and why it fails.
#include <gtest/gtest.h>

#include <string>

#include "silodem/scene/parse.hpp"

namespace silodem::scene::testing {

// A valid head (lines 1-11: domain ±1 m, material "glass", a hertz glass-glass contact); text appended
// to it starts at line 12.
inline const std::string kHead = R"([simulation]
dt = 1e-6
domain = { min = [-1, -1, -1], max = [1, 1, 1] }
[[material]]
name = "glass"
density = 2800
youngs_modulus = 4.8e10
poisson_ratio = 0.2
[[contact]]
between = ["glass", "glass"]
normal = "hertz"
)";

// A valid wall after kHead (lines 12-15), of the head's material.
inline const std::string kFloor = R"([[wall]]
name = "floor"
material = "glass"
vertices = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
)";

// `text` with the first `from` replaced by `to` (a failure when there is none).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Succeeds when parsing fails with what() = "scene.toml:LINE:COL: ..." containing `fragment`.
inline ::testing::AssertionResult failsAt(const std::string& text, int line, int column, const std::string& fragment) {
  const std::string prefix = "scene.toml:" + std::to_string(line) + ":" + std::to_string(column) + ": ";
  try {
    (void)parseSceneText(text, "scene.toml");
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.rfind(prefix, 0) == 0 && what.find(fragment) != std::string::npos) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "\n  got:      " << what << "\n  expected: " << prefix << "... "
                                         << fragment;
  }
  return ::testing::AssertionFailure() << "parsed without error; expected " << prefix << "... " << fragment;
}

}  // namespace silodem::scene::testing
