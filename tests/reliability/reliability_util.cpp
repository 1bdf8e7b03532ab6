#include "reliability/reliability_util.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace mrac::reliability {

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}
}  // namespace

std::string shell_quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

ShellResult run_shell(const std::string& command, const std::string& cwd) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mrac_reliability_capture_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::filesystem::create_directories(dir);
  const std::string out = (dir / "out").string(), err = (dir / "err").string();
  std::string full = "(" + command + ") >" + shell_quote(out) + " 2>" + shell_quote(err) + " </dev/null";
  if (!cwd.empty()) full = "cd " + shell_quote(cwd) + " && " + full;
  const int raw = std::system(full.c_str());
  ShellResult r;
  if (WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
  else if (WIFSIGNALED(raw)) r.status = 128 + WTERMSIG(raw);
  r.out = slurp(out);
  r.err = slurp(err);
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  return r;
}

MeasuredResult run_shell_measured(const std::string& command) {
  int fds[2];
  MeasuredResult m;
  if (::pipe(fds) != 0) return m;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    const ShellResult r = run_shell(command);
    rusage u{};
    getrusage(RUSAGE_CHILDREN, &u);
    const long values[2] = {static_cast<long>(r.status), static_cast<long>(u.ru_maxrss)};
    [[maybe_unused]] const auto written = ::write(fds[1], values, sizeof values);
    ::_exit(0);
  }
  ::close(fds[1]);
  long values[2] = {-1, 0};
  const auto got = ::read(fds[0], values, sizeof values);
  ::close(fds[0]);
  int ignored = 0;
  ::waitpid(pid, &ignored, 0);
  if (got != static_cast<long>(sizeof values)) return m;
  m.status = static_cast<int>(values[0]);
  m.peak_rss_mib = static_cast<double>(values[1]) / 1024.0;
  return m;
}

std::vector<std::string> list_dir(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

double self_peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

double children_peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

std::string mrac_binary() { return MRAC_BINARY; }
std::string repo_path(const std::string& relative) { return std::string(MRAC_SOURCE_DIR) + "/" + relative; }

}  // namespace mrac::reliability
