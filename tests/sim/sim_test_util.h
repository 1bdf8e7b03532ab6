// Helpers for the simulator tests: designs built from the paper's files with overrides, and
// runs that capture the whole log.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "config/design.h"
#include "sim/simulator.h"
#include "test_util.h"

namespace mrac::simtest {

using Json = nlohmann::json;

// data/paper/<name>.json as JSON, to be modified by a test.
inline Json paper_json(const std::string& name) {
  return Json::parse(testing::read_text(testing::source_path("data/paper/" + name + ".json")));
}

inline Design design_from(const Json& j, const std::string& source = "test.json") {
  return parse_design(j.dump(), source);
}

// Column name "<name><i>" (written out to avoid GCC 12's false -Wrestrict on "x" + to_string).
inline std::string col(const char* name, int i) {
  std::string s(name);
  s += std::to_string(i);
  return s;
}

struct Log {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;

  std::size_t index(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return i;
    ADD_FAILURE() << "no log column " << name;
    return 0;
  }
  std::vector<double> column(const std::string& name) const {
    const std::size_t c = index(name);
    std::vector<double> out;
    out.reserve(rows.size());
    for (const auto& r : rows) out.push_back(r[c]);
    return out;
  }
};

struct Run {
  SimulationResult result;
  Log log;
};

inline Run run(const Design& d) {
  Run r;
  r.log.columns = log_columns(d);
  r.result = simulate(d, [&](const std::vector<double>& row) { r.log.rows.push_back(row); });
  return r;
}

inline Run run(const Json& j) { return run(design_from(j)); }

// max_k |a[k] - b[k]| over the common length.
inline double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) m = std::max(m, std::abs(a[k] - b[k]));
  return m;
}

// Unit-step response of 25 / (s^2 + 10 s + 25) (the paper's W_m, double pole at -5).
inline double paper_step_response(double t) { return t < 0 ? 0.0 : 1.0 - (1.0 + 5.0 * t) * std::exp(-5.0 * t); }

}  // namespace mrac::simtest
