#pragma once
// Internal to the run module: a scene's interval of simulated time as a whole number of steps.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace silodem::run {

// At least one step; 0 for an interval of 0 (at the start and end only).
inline std::int64_t stepsFor(double interval, double dt) {
  return interval > 0.0 ? std::max<std::int64_t>(1, std::llround(interval / dt)) : 0;
}

}  // namespace silodem::run
