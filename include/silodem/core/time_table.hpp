#pragma once
// A value that is constant or tabulated against time (piecewise linear between the rows, held at the
// last row's value after it and at the first's before it), and its exact integral from 0.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace silodem {

template <class T>
struct TimeTable {
  std::vector<double> time;  // s, increasing; empty: the constant value[0]
  std::vector<T> value;

  static TimeTable constant(const T& v) { return {{}, {v}}; }
  bool isConstant() const { return time.empty(); }

  T at(double t) const {
    if (time.empty() || t <= time.front()) return value.front();
    if (t >= time.back()) return value.back();
    std::size_t k = 1;
    while (time[k] < t) ++k;
    const double s = (t - time[k - 1]) / (time[k] - time[k - 1]);
    return value[k - 1] + s * (value[k] - value[k - 1]);
  }

  // ∫_0^t of the value (t >= 0), segment by segment, the same bits on every rank.
  T integral(double t) const {
    if (time.empty()) return t * value.front();
    T sum = (std::min(t, time.front()) - 0.0) * value.front();  // held before the first row
    for (std::size_t k = 1; k < time.size() && time[k - 1] < t; ++k) {
      const double end = std::min(t, time[k]);
      const double s = (end - time[k - 1]) / (time[k] - time[k - 1]);
      const T atEnd = value[k - 1] + s * (value[k] - value[k - 1]);  // the row's segment only: one pass
      sum += (end - time[k - 1]) * 0.5 * (value[k - 1] + atEnd);
    }
    if (t > time.back()) sum += (t - time.back()) * value.back();
    return sum;
  }
};

}  // namespace silodem
