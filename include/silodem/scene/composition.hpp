#pragma once
// Which compiled contact-law composition serves a scene: the one place that decides it. A composition
// is a normal law with friction or not, and rolling resistance or not (contact/laws.hpp); silodem
// compiles each normal law without friction, with friction, and with friction and rolling resistance
// (src/run/compositions/). Hertz and hkk share a family (Hertz is hkk without damping): a scene whose
// contacts are all plain Hertz gets the Hertz composition, which skips the damping term; linear cannot
// be mixed with either, since one scene runs one composition.
#include <string>
#include <vector>

#include "silodem/scene/scene.hpp"

namespace silodem::scene {

struct Composition {
  NormalLaw normal = NormalLaw::Hkk;
  bool friction = false;  // cundall
  bool rolling = false;   // rolling resistance, only with friction
  RollingModel rollingModel = RollingModel::Spin;
};

Composition compositionOf(const std::vector<Contact>& contacts);

// Whether contacts with these two normal laws, or rolling models, can share a scene's composition.
inline bool shareComposition(NormalLaw a, NormalLaw b) {
  return (a == NormalLaw::Linear) == (b == NormalLaw::Linear);
}
inline bool shareComposition(RollingModel a, RollingModel b) { return a == b; }

const char* normalLawName(NormalLaw law);  // as the scene file spells it
const char* rollingModelName(RollingModel model);

}  // namespace silodem::scene
