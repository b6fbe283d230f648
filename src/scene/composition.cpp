#include "silodem/scene/composition.hpp"

namespace silodem::scene {

Composition compositionOf(const std::vector<Contact>& contacts) {
  Composition c;
  bool allHertz = !contacts.empty();
  bool linear = false;
  for (const auto& contact : contacts) {
    linear |= contact.normal == NormalLaw::Linear;
    allHertz &= contact.normal == NormalLaw::Hertz;
    if (contact.tangential == TangentialLaw::Cundall) {
      c.friction = true;
      c.rolling |= contact.rollingFriction > 0.0;
    }
  }
  c.normal = linear ? NormalLaw::Linear : allHertz ? NormalLaw::Hertz : NormalLaw::Hkk;
  return c;
}

const char* normalLawName(NormalLaw law) {
  switch (law) {
    case NormalLaw::Hkk: return "hkk";
    case NormalLaw::Hertz: return "hertz";
    case NormalLaw::Linear: return "linear";
  }
  return "?";
}

}  // namespace silodem::scene
