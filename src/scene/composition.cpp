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
      if (contact.rollingFriction > 0.0) {
        c.rolling = true;
        c.rollingModel = contact.rollingModel;
      }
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

const char* rollingModelName(RollingModel model) { return model == RollingModel::Epsd ? "epsd" : "spin"; }

}  // namespace silodem::scene
