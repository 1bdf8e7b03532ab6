#pragma once

#include <string>

namespace mrac {
int run_identify_command(const std::string& design_path, const std::string& out_dir);
}
