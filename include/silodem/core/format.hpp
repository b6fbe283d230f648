#pragma once
// Numbers and vectors as messages show them.
#include <string>

#include "silodem/core/vec3.hpp"

namespace silodem {

// %g with `precision` significant digits and a short exponent: 2.1e-5, 0.001, 40.3.
std::string formatNumber(double x, int precision = 3);
// x rounded down to `precision` significant digits, so that "use dt <= X" is always safe.
std::string formatNumberDown(double x, int precision = 3);
// [x, y, z], 6 significant digits each.
std::string formatVec(const Vec3& v);

}  // namespace silodem
