#pragma once
// A developer's check that a change keeps behaviour bit for bit: with SILODEM_STATE_DIGEST=FILE in the
// environment, each Simulation appends on destruction one line per rank with a digest of its particles'
// state (by id), springs and wall forces, tagged with the process's command line. Two builds run on the
// same tests give the same lines or differ in behaviour (tools/compare-digests).
#include "silodem/run/world.hpp"

namespace silodem::run {

void appendStateDigest(const World& world);

}  // namespace silodem::run
