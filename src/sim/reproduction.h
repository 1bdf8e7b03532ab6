// `mrac reproduce`: the paper's two experiments of section 4, Figures 1-4 and report.md with
// the paper's reported numbers beside the reproduced ones.
#pragma once

#include <filesystem>
#include <string>

namespace mrac {

struct ReproductionSummary {
  double mrac_max_error[2] = {0, 0};      // [rad] joints 1, 2
  double baseline_max_error[2] = {0, 0};  // [rad]
  bool plots = false;
};

// Reads <data_dir>/mrac.json and <data_dir>/hajjir_schwartz.json; writes into `out` atomically.
ReproductionSummary reproduce_paper(const std::filesystem::path& data_dir, const std::filesystem::path& out);

}  // namespace mrac
