// One composition of the table in src/run/compositions.cpp, in a translation unit of its own.
#include "../step_loop.hpp"

namespace silodem::run {
template std::unique_ptr<Stepper>
makeStepLoop<contact::Law<contact::HertzNormal, contact::CundallTangential, contact::EpsdRolling>>(const parallel::Context&);
}  // namespace silodem::run
