#include "silodem/core/format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace silodem {

std::string formatNumber(double x, int precision) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (std::isnan(x)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, x);
  std::string s = buf;
  // 2.1e-05 -> 2.1e-5, 1e+10 -> 1e10
  const auto e = s.find('e');
  if (e != std::string::npos) {
    std::string mantissa = s.substr(0, e);
    std::string exponent = s.substr(e + 1);
    const bool negative = !exponent.empty() && exponent[0] == '-';
    if (!exponent.empty() && (exponent[0] == '-' || exponent[0] == '+')) exponent.erase(0, 1);
    exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
    s = mantissa + "e" + (negative ? "-" : "") + exponent;
  }
  return s;
}

std::string formatNumberDown(double x, int precision) {
  if (!(x > 0) || !std::isfinite(x)) return formatNumber(x, precision);
  const double scale = std::pow(10.0, std::floor(std::log10(x)) - (precision - 1));
  // The small factor keeps an exactly representable x from being floored one digit too low.
  const double down = std::floor(x / scale * (1 + 1e-12)) * scale;
  return formatNumber(down, precision);
}

std::string formatVec(const Vec3& v) {
  std::string out = "[";
  out.append(formatNumber(v.x(), 6)).append(", ").append(formatNumber(v.y(), 6)).append(", ");
  out.append(formatNumber(v.z(), 6)).append("]");
  return out;
}

}  // namespace silodem
