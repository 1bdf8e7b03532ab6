// Atomic outputs: results are written into a temporary sibling and renamed into place at the
// end, so a failed or interrupted run leaves the previous result or nothing, never a half.
#pragma once

#include <filesystem>
#include <string>

namespace mrac {

// Writes text to path atomically (temporary file in the same folder, then rename).
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

// Refuses (InputError naming `option`) an output folder path that is empty or names an existing
// file that is not a folder. Commands call it before any work, so a bad --out costs nothing.
void check_output_folder(const std::string& path, const std::string& option = "--out");

// A folder being filled: files go into staging(); commit() replaces `target` with it.
// Destroyed without commit(), it removes the staging folder. A trailing '/' is ignored.
class StagedDirectory {
 public:
  explicit StagedDirectory(const std::filesystem::path& target);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;
  const std::filesystem::path& staging() const { return staging_; }
  std::filesystem::path file(const std::string& name) const { return staging_ / name; }
  void commit();

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

}  // namespace mrac
