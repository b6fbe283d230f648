#pragma once
// Internal to the scene module: numbers and lists as error messages show them.
#include <string>
#include <string_view>
#include <vector>

#include "silodem/core/vec3.hpp"

namespace silodem::scene::detail {

// %g with `precision` significant digits and a short exponent: 2.1e-5, 0.001, 40.3.
std::string formatNumber(double x, int precision = 3);
// x rounded down to `precision` significant digits, so that "use dt <= X" is always safe.
std::string formatNumberDown(double x, int precision = 3);
std::string formatVec(const Vec3& v);
// "a", "b", "c" (each quoted), or `none` when empty.
std::string quotedList(const std::vector<std::string>& names, std::string_view none = "(none)");

}  // namespace silodem::scene::detail
