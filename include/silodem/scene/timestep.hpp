#pragma once
#include <cmath>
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

// The relative restitution error of one hkk impact integrated with dt = fraction × t_c, from the
// time-step study (docs/accuracy.md, docs/studies/timestep-impact.md): the
// least-squares fit C (dt/t_c)^p over dt = t_c/5 to t_c/200 against dt = t_c/1000.
struct RestitutionErrorFit {
  static constexpr double coefficient = 0.070, exponent = 1.42;
  static double at(double fraction) { return coefficient * std::pow(fraction, exponent); }
};

}  // namespace silodem::scene
