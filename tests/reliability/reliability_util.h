// Helpers shared by the reliability tests (issue 6): running shell commands with a captured
// stdout/stderr, listing folders, and the peak memory of child processes.
#pragma once

#include <string>
#include <vector>

namespace mrac::reliability {

struct ShellResult {
  int status = -1;  // exit status; 128 + signal when killed by a signal
  std::string out, err;
};

// Runs `command` with /bin/sh in `cwd` (empty: the current folder); stdin is /dev/null.
ShellResult run_shell(const std::string& command, const std::string& cwd = "");

// Same, from a forked helper process, so that `peak_rss_mib` is the peak resident set size of
// the command's own process tree (the largest of its processes), not of earlier children.
struct MeasuredResult : ShellResult {
  double peak_rss_mib = 0;
};
MeasuredResult run_shell_measured(const std::string& command);

// Single-quotes text for /bin/sh.
std::string shell_quote(const std::string& text);

// Names of the entries of a folder (sorted; "." and ".." excluded); empty if it does not exist.
std::vector<std::string> list_dir(const std::string& dir);

// Lines of text without their line ends (a last line without '\n' counts).
std::vector<std::string> split_lines(const std::string& text);

// Peak resident set size [MiB] of this process, and of the largest child waited for so far.
double self_peak_rss_mib();
double children_peak_rss_mib();

// The mrac binary under test, and a file of the repository.
std::string mrac_binary();
std::string repo_path(const std::string& relative);

}  // namespace mrac::reliability
