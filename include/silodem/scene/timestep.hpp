#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "silodem/scene/scene.hpp"

namespace silodem::scene {

// Time-step estimates from the scene's particle contacts (walls enter through their material only).
//
// The stable range is derived (docs/physics.md "Time step"): leapfrog with a damping force that sees
// the velocity half a step behind is stable for a spring of frequency ω0 = √(k/m) and damping ratio
// ζ = c/(2√(k m)) only while ω0 dt ≤ 2(√(1+ζ²) − ζ). Each contact the scene can make (particle pairs
// and particles on walls, by material, the smallest spheres of each) gives its normal spring (linear:
// k = kn, c = γn; hertz, hkk: linearised at the largest overlap the characteristic speed gives,
// k = 1.5 kn √ξ, c = γn √ξ) on the reduced mass m*, and its tangential spring (kt, γt) on the tangential
// mass 2/7 m*. One contact: the smallest of their bounds, above which a dt is refused. A dense bed: a
// sphere among others moves against several contacts at once, and its fastest mode is faster than one
// contact's by up to √denseStiffening (4 in the densest packings, FCC and HCP: ω² = 8 k/m against a
// pair's 2 k/m; 2 along a column), with its damping ratio raised by as much (damping proportional to
// stiffness, contact by contact); between that bound and the one-contact bound a dt draws a warning.
struct TimeStepEstimate {
  double characteristicSpeed = 0.0;  // m/s, the impact speed the Hertz contact time is evaluated at
  double contactTime = 0.0;          // s, shortest contact duration among the scene's contacts
  double rayleighStep = 0.0;         // s, shortest Rayleigh step among particle materials
  double stabilityLimit = 0.0;       // s, the one-contact bound: leapfrog turns unstable above this
  std::string limitingContact;       // which contact / effect sets stabilityLimit
  double denseLimit = 0.0;           // s, the dense-packing bound (<= stabilityLimit)
  std::string denseLimitingContact;  // which contact sets denseLimit
};

// How much stiffer than one contact a sphere's fastest mode in a dense packing is, as ω²/ω0².
inline constexpr double denseStiffening = 4.0;

// The largest ω0 dt at which leapfrog keeps a spring with damping ratio ζ stable (ζ >= 0).
inline double stableFrequencyStep(double dampingRatio) {
  return 2.0 * (std::sqrt(1.0 + dampingRatio * dampingRatio) - dampingRatio);
}

TimeStepEstimate estimateTimeStep(const Scene& scene);

// The relative restitution error of one hkk impact integrated with dt = fraction × t_c, from the
// time-step study (docs/accuracy.md, docs/studies/timestep-impact.md): the
// least-squares fit C (dt/t_c)^p over dt = t_c/5 to t_c/200 against dt = t_c/1000.
struct RestitutionErrorFit {
  static constexpr double coefficient = 0.070, exponent = 1.42;
  static double at(double fraction) { return coefficient * std::pow(fraction, exponent); }
};

}  // namespace silodem::scene
