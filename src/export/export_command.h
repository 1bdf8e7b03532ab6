// mrac export: what the embeddable runtime needs from a design (docs/runtime.md).
#pragma once

#include <string>

#include "config/design.h"
#include "runtime/runtime.h"

namespace mrac {

// The runtime's parameters for a design's MRAC: synthesized gains, the sample period and
// discretization of scenario (zoh when the scenario gives none), theta_hat0, projection,
// torque limits; for a serial chain its description, base parameters and (physically
// consistent) pi_hat0; the plant's theta and friction for example programs. Throws InputError
// naming the field when the design cannot be exported.
RuntimeParameters runtime_parameters(const Design& design);

// Writes <out>/runtime.txt and <out>/config.json (the effective design), atomically.
int run_export_command(const std::string& design_path, const std::string& out_dir);

}  // namespace mrac
