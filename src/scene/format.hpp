#pragma once
// Internal to the scene module: numbers and lists as error messages show them.
#include <string>
#include <string_view>
#include <vector>

#include "silodem/core/format.hpp"

namespace silodem::scene::detail {

using silodem::formatNumber;
using silodem::formatNumberDown;
using silodem::formatVec;
// "a", "b", "c" (each quoted), or `none` when empty.
std::string quotedList(const std::vector<std::string>& names, std::string_view none = "(none)");

}  // namespace silodem::scene::detail
