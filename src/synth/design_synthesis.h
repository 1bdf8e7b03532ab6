// The MRAC gains of a whole design: its per-joint reference models with the controller's
// lambda and l, messages naming the design file's fields. Used by `mrac synth` and by the
// simulator's MRAC alike, so both refuse the same designs with the same words.
#pragma once

#include "config/design.h"
#include "synth/mrac_synthesis.h"

namespace mrac {

// Throws InputError when the design has no reference model, its controller is not "mrac", or
// synthesize_mrac refuses a model or an option.
SynthesisResult synthesize_design(const Design& design);

}  // namespace mrac
