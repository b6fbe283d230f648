#include "format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace silodem::scene::detail {

std::string quotedList(const std::vector<std::string>& names, std::string_view none) {
  if (names.empty()) return std::string(none);
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", \"" : "\"") + names[i] + "\"";
  return out;
}

}  // namespace silodem::scene::detail
