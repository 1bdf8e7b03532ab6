// parse_design on a JSON document already in memory: for callers that build designs as JSON
// (the tuner patches one per scenario and evaluation), which would otherwise write the text and
// parse it again. The same rules and errors as parse_design (design.h), which calls it, except
// that a text's own checks (syntax, duplicate keys) are the caller's.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "config/design.h"

namespace mrac {

Design parse_design_document(const nlohmann::json& document, const std::string& source, const std::string& directory);

}  // namespace mrac
