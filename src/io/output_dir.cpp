#include "io/output_dir.h"

#include <fstream>
#include <random>
#include <stdexcept>
#include <cerrno>
#include <csignal>
#include <unistd.h>

#include "common/error.h"

namespace mrac {

namespace {
std::string unique_suffix() {
  return ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}());
}
}  // namespace

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + unique_suffix();
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + path.string());
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
  }
  std::filesystem::rename(tmp, path);
}

namespace {
// "runs/a/" -> "runs/a": the folder itself, so that its name and parent are what they seem.
std::filesystem::path without_trailing_separators(std::filesystem::path p) {
  while (!p.empty() && p.filename().empty() && p.has_parent_path() && p.parent_path() != p) p = p.parent_path();
  return p;
}

// The staging folder goes beside the result, in its parent, which is created if missing: the
// nearest folder that exists on the way there must accept a new entry. It is probed by creating
// and removing an entry, because permission bits do not tell (root passes them even where mkdir
// fails, as under /proc) and a read-only file system does not show in them.
void check_writable_parent(const std::filesystem::path& target, const std::string& option) {
  std::filesystem::path folder = target.parent_path();
  if (folder.empty()) folder = ".";
  std::error_code ec;
  while (!std::filesystem::exists(folder, ec) && folder.has_parent_path() && folder.parent_path() != folder)
    folder = folder.parent_path();
  // A relative path whose first folder is missing ("runs/a" with no runs/): it goes in "." .
  if (!std::filesystem::exists(folder, ec) && folder.is_relative()) folder = ".";
  if (std::filesystem::exists(folder, ec) && !std::filesystem::is_directory(folder, ec))
    fail(option, "cannot write into \"" + target.string() + "\": \"" + folder.string() + "\" is a file, not a folder");
  const std::filesystem::path probe = folder / (".mrac-probe" + unique_suffix());
  if (!std::filesystem::create_directory(probe, ec) || ec)
    fail(option, "cannot write into \"" + target.string() + "\": the folder \"" + folder.string() +
                     "\" does not accept new entries (" + (ec ? ec.message() : std::string("it exists already")) +
                     "); choose a writable folder");
  std::filesystem::remove(probe, ec);
}
}  // namespace

void check_output_folder(const std::string& path, const std::string& option) {
  if (path.empty()) fail(option, "must name an output folder (got an empty path)");
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (std::filesystem::exists(status) && !std::filesystem::is_directory(status))
    fail(option, "\"" + path + "\" exists and is not a folder; it will not be replaced");
  check_writable_parent(without_trailing_separators(path), option);
}

namespace {

// A run killed by a signal leaves its staging folder ".<name>.tmp-<pid>-<n>" (or, killed inside
// commit(), the previous result "<name>.tmp-<pid>-<n>") behind. Removed by the next run into the
// same folder when process <pid> no longer exists; a live pid (another run, or a reused pid) is
// left alone.
void remove_stale_siblings(const std::filesystem::path& parent, const std::string& name) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(parent, ec)) {
    const std::string f = entry.path().filename().string();
    for (const std::string& prefix : {"." + name + ".tmp-", name + ".tmp-"}) {
      if (f.rfind(prefix, 0) != 0) continue;
      const std::string rest = f.substr(prefix.size());
      const auto dash = rest.find('-');
      if (dash == std::string::npos || dash == 0) continue;
      const std::string digits = rest.substr(0, dash);
      if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) continue;
      const pid_t pid = static_cast<pid_t>(std::stol(digits));
      if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
      std::error_code ignored;
      std::filesystem::remove_all(entry.path(), ignored);
    }
  }
}
}  // namespace

StagedDirectory::StagedDirectory(const std::filesystem::path& target_in)
    : target_(without_trailing_separators(target_in)) {
  const std::filesystem::path& target = target_;
  std::filesystem::path parent = target.parent_path();
  if (parent.empty()) parent = ".";
  std::filesystem::create_directories(parent);
  remove_stale_siblings(parent, target.filename().string());
  staging_ = parent / ("." + target.filename().string() + unique_suffix());
  std::filesystem::create_directories(staging_);
}

StagedDirectory::~StagedDirectory() {
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove_all(staging_, ignored);
  }
}

void StagedDirectory::commit() {
  // rename() cannot replace a non-empty folder: move the old result aside first.
  std::filesystem::path old;
  if (std::filesystem::exists(target_)) {
    old = target_.string() + unique_suffix();
    std::filesystem::rename(target_, old);
  }
  std::filesystem::rename(staging_, target_);
  committed_ = true;
  if (!old.empty()) std::filesystem::remove_all(old);
}

}  // namespace mrac
