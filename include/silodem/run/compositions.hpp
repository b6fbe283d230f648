#pragma once
#include <memory>

#include "silodem/run/world.hpp"
#include "silodem/scene/scene.hpp"

namespace silodem::run {

// The one table of compiled contact-law compositions: picks the Stepper for the scene's laws.
std::unique_ptr<Stepper> makeStepper(scene::NormalLaw normal, scene::TangentialLaw tangential);

}  // namespace silodem::run
