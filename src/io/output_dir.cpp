#include "io/output_dir.h"

#include <fstream>
#include <random>
#include <stdexcept>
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

void check_output_folder(const std::string& path, const std::string& option) {
  if (path.empty()) fail(option, "must name an output folder (got an empty path)");
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (std::filesystem::exists(status) && !std::filesystem::is_directory(status))
    fail(option, "\"" + path + "\" exists and is not a folder; it will not be replaced");
}

namespace {
// "runs/a/" -> "runs/a": the folder itself, so that its name and parent are what they seem.
std::filesystem::path without_trailing_separators(std::filesystem::path p) {
  while (!p.empty() && p.filename().empty() && p.has_parent_path() && p.parent_path() != p) p = p.parent_path();
  return p;
}
}  // namespace

StagedDirectory::StagedDirectory(const std::filesystem::path& target_in)
    : target_(without_trailing_separators(target_in)) {
  const std::filesystem::path& target = target_;
  std::filesystem::path parent = target.parent_path();
  if (parent.empty()) parent = ".";
  std::filesystem::create_directories(parent);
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
