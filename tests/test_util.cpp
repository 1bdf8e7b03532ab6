#include "test_util.h"

#include "common/error.h"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace mrac::testing {

std::string source_path(const std::string& relative) { return std::string(MRAC_SOURCE_DIR) + "/" + relative; }

std::string temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("mrac_test_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

CommandResult run_mrac(const std::string& args) {
  const std::string dir = temp_dir("cli_capture");
  const std::string out = dir + "/out.txt", err = dir + "/err.txt";
  const std::string cmd = std::string(MRAC_BINARY) + " " + args + " >" + out + " 2>" + err + " </dev/null";
  const int raw = std::system(cmd.c_str());
  CommandResult r{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, read_text(out), read_text(err)};
  return r;
}

}  // namespace mrac::testing

namespace mrac::testing {

std::string paper_run_on_chain(bool physical, bool discrete, double duration, double output_interval) {
  nlohmann::json j = nlohmann::json::parse(read_text(source_path("data/paper/mrac.json")));
  j["robot"] = {{"urdf",
                 {{"file", source_path("data/examples/arms/two_link_paper.urdf")},
                  {"base_link", "base_link"},
                  {"tip_link", "tool0"}}},
                {"gravity", {0, -9.81, 0}}};
  j["controller"]["projection"]["physically_consistent"] = physical;
  j["scenario"]["duration"] = duration;
  j["scenario"]["output_interval"] = output_interval;
  if (discrete) j["scenario"]["sampling_period"] = 0.001, j["scenario"]["discretization"] = "zoh";
  return j.dump();
}

}  // namespace mrac::testing

namespace mrac::testing {
namespace {
std::vector<std::string>* g_warning_capture = nullptr;
void collect_warning(const std::string& text) { g_warning_capture->push_back(text); }
}  // namespace

WarningCapture::WarningCapture() {
  g_warning_capture = &warnings_;
  set_warning_sink(&collect_warning);
}

WarningCapture::~WarningCapture() {
  set_warning_sink(nullptr);
  g_warning_capture = nullptr;
}

std::vector<std::string> WarningCapture::containing(const std::string& part) const {
  std::vector<std::string> out;
  for (const auto& w : warnings_)
    if (w.find(part) != std::string::npos) out.push_back(w);
  return out;
}

}  // namespace mrac::testing
