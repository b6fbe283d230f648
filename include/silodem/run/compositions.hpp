#pragma once
#include <memory>

#include "silodem/run/world.hpp"
#include "silodem/scene/scene.hpp"

namespace silodem::run {

// The one table of compiled contact-law compositions: picks the Stepper for the scene's laws.
// Rolling resistance is only compiled with friction.
std::unique_ptr<Stepper> makeStepper(scene::NormalLaw normal, scene::TangentialLaw tangential, bool rolling = false);

}  // namespace silodem::run
