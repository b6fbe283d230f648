#pragma once
#include <memory>

#include "silodem/parallel/context.hpp"
#include "silodem/run/stepper.hpp"
#include "silodem/scene/composition.hpp"

namespace silodem::run {

// The one table of compiled contact-law compositions (src/run/compositions.cpp): the step loop for a
// scene's composition (scene/composition.hpp decides which).
std::unique_ptr<Stepper> makeStepper(const scene::Composition& composition, const parallel::Context& context);

}  // namespace silodem::run
