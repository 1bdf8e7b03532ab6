// JSON form of a synthesis result (the output of `mrac synth`, schema in docs/cli.md).
#pragma once

#include <string>

#include "synth/mrac_synthesis.h"

namespace mrac {

std::string synthesis_to_json(const SynthesisResult& result);

}  // namespace mrac
