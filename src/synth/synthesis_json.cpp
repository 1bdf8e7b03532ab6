#include "synth/synthesis_json.h"

#include <nlohmann/json.hpp>

#include "config/json_reader.h"

namespace mrac {

namespace {

nlohmann::json vec(const Eigen::VectorXd& v) { return config::to_json(v); }

nlohmann::json tf(const TransferFunction& t) { return {{"num", vec(t.num)}, {"den", vec(t.den)}}; }

}  // namespace

std::string synthesis_to_json(const SynthesisResult& result) {
  nlohmann::json joints = nlohmann::json::array();
  for (const auto& g : result.joints) {
    nlohmann::json poles = nlohmann::json::array();
    for (Eigen::Index i = 0; i < g.poles.size(); ++i) poles.push_back({g.poles[i].real(), g.poles[i].imag()});
    joints.push_back({{"structure", g.structure},
                      {"lambda", g.lambda},
                      {"d0", g.d0},
                      {"d1", g.d1},
                      {"d2", g.d2},
                      {"k", g.k},
                      {"l", g.l},
                      {"W_m", tf(g.W_m)},
                      {"W", tf(g.W)},
                      {"W_eta", tf(g.W_eta)},
                      {"W_phi", tf(g.W_phi)},
                      {"poles", poles},
                      {"matching_error", g.matching_error}});
  }
  nlohmann::json out = {{"joints", joints}, {"max_matching_error", result.max_matching_error}};
  return out.dump(2) + "\n";
}

}  // namespace mrac
