#include "synth/design_synthesis.h"

#include "common/error.h"

namespace mrac {

SynthesisResult synthesize_design(const Design& design) {
  if (design.reference_models.empty())
    fail(design.source + ": reference_model", "is required for synthesis but missing");
  SynthesisOptions options;
  if (design.has_controller) {
    if (design.controller.type != "mrac")
      fail(design.source + ": controller.type",
           "synthesis computes the gains of the \"mrac\" controller (got \"" + design.controller.type + "\")");
    options.lambda = design.controller.mrac.lambda;
    options.l = design.controller.mrac.l;
  }
  options.lambda_path = design.source + ": controller.lambda";
  options.l_path = design.source + ": controller.l";
  std::vector<std::string> wheres;
  for (const auto& p : design.reference_model_paths) wheres.push_back(design.source + ": " + p);
  return synthesize_mrac(design.reference_models, options, wheres);
}

}  // namespace mrac
