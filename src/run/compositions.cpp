#include "silodem/run/compositions.hpp"

#include <stdexcept>

#include "silodem/contact/laws.hpp"

namespace silodem::run {

// Defined in step_loop.hpp and instantiated in src/run/compositions/, one translation unit each.
template <class Law>
std::unique_ptr<Stepper> makeStepLoop(const parallel::Context& context);

std::unique_ptr<Stepper> makeStepper(const scene::Composition& composition, const parallel::Context& context) {
  using namespace contact;
  // Each normal law without friction, with friction, and with friction and rolling resistance on each
  // particle's spin or between the bodies.
  auto pick = [&]<class Normal>() -> std::unique_ptr<Stepper> {
    if (!composition.friction) return makeStepLoop<Law<Normal, NoTangential>>(context);
    if (!composition.rolling) return makeStepLoop<Law<Normal, CundallTangential>>(context);
    if (composition.rollingModel == scene::RollingModel::Epsd)
      return makeStepLoop<Law<Normal, CundallTangential, EpsdRolling>>(context);
    return makeStepLoop<Law<Normal, CundallTangential, SpinFrictionRolling>>(context);
  };
  switch (composition.normal) {
    case scene::NormalLaw::Hkk: return pick.template operator()<HkkNormal>();
    case scene::NormalLaw::Hertz: return pick.template operator()<HertzNormal>();
    case scene::NormalLaw::Linear: return pick.template operator()<LinearNormal>();
  }
  throw std::logic_error("unknown contact law composition");
}

}  // namespace silodem::run
