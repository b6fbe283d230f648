#pragma once
#include <string>
#include <vector>

#include "silodem/scene/scene.hpp"

namespace silodem::scene {

// Time-step estimates from the scene's particle contacts (walls enter through their material only).
struct TimeStepEstimate {
  double characteristicSpeed = 0.0;  // m/s, the impact speed the Hertz contact time is evaluated at
  double contactTime = 0.0;          // s, shortest contact duration among the scene's contacts
  double rayleighStep = 0.0;         // s, shortest Rayleigh step among particle materials
  double stabilityLimit = 0.0;       // s, leapfrog turns unstable above this
  std::string limitingContact;       // which contact / effect sets stabilityLimit
};

TimeStepEstimate estimateTimeStep(const Scene& scene);

}  // namespace silodem::scene
