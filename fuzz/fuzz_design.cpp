// libFuzzer target: design-file loading on arbitrary bytes. parse_design, then the readers of
// the sections other commands read (tune, identify, excite) and the MRAC synthesis of `mrac synth`.
// The contract: bad input is an mrac::InputError; any other exception, a crash, a sanitizer
// report or a hang is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "config/design.h"
#include "excite/excite_spec.h"
#include "identify/identify_spec.h"
#include "synth/mrac_synthesis.h"
#include "tune/tune_spec.h"

namespace {

template <typename F>
void refusal_allowed(F&& f) {
  try {
    f();
  } catch (const mrac::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  refusal_allowed([&] {
    // Relative files (csv references, logs) resolve into a folder that does not exist.
    const mrac::Design design = mrac::parse_design(text, "fuzz.json", "/nonexistent/mrac-fuzz");
    if (!design.tune_json.empty()) refusal_allowed([&] { mrac::parse_tune_spec(design.tune_json, design.source); });
    if (!design.identify_json.empty()) refusal_allowed([&] { mrac::identify::read_identify_spec(design); });
    if (!design.excite_json.empty()) refusal_allowed([&] { mrac::excite::read_excite_spec(design); });
    if (!design.reference_models.empty())
      refusal_allowed([&] {
        mrac::SynthesisOptions options;
        if (design.has_controller && design.controller.type == "mrac") {
          options.lambda = design.controller.mrac.lambda;
          options.l = design.controller.mrac.l;
        }
        mrac::synthesize_mrac(design.reference_models, options, design.reference_model_paths);
      });
  });
  return 0;
}
