// Test utilities: matrix comparison that prints both sides, paths, running the CLI.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>
#include <string>
#include <vector>

namespace mrac::testing {

// Passes when |a - b| <= tol elementwise (absolute), else prints both matrices.
template <typename A, typename B>
::testing::AssertionResult matrices_near(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                         double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "sizes differ: " << a.rows() << "x" << a.cols() << " vs "
                                         << b.rows() << "x" << b.cols();
  // A NaN on either side fails: maxCoeff's default may pass over it.
  const double err = (a - b).cwiseAbs().template maxCoeff<Eigen::PropagateNaN>();
  if (err <= tol) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(17);
  os << "max |a - b| = " << err << " > " << tol << "\na =\n" << a << "\nb =\n" << b;
  return ::testing::AssertionFailure() << os.str();
}

std::string source_path(const std::string& relative);  // inside the repository
std::string temp_dir(const std::string& name);         // a fresh folder for one test

struct CommandResult {
  int status;
  std::string out, err;
};
// Runs the mrac binary with the given arguments (a shell-quoted string).
CommandResult run_mrac(const std::string& args);
std::string read_text(const std::string& path);
void write_text(const std::string& path, const std::string& text);
// The paper's MRAC run (data/paper/mrac.json) on the paper's arm described as a URDF chain
// (data/examples/arms/two_link_paper.urdf), with the chain's physically consistent projection on
// or off, continuous or sampled at 1 kHz (ZOH), as design text for parse_design.
std::string paper_run_on_chain(bool physical, bool discrete = false, double duration = 10, double output_interval = 0.01);

// While it lives, mrac::warn's texts are collected here instead of printed (every call, not once
// per text as on stderr). One at a time: the sink is process-wide.
class WarningCapture {
 public:
  WarningCapture();
  ~WarningCapture();
  WarningCapture(const WarningCapture&) = delete;
  WarningCapture& operator=(const WarningCapture&) = delete;
  const std::vector<std::string>& all() const { return warnings_; }
  std::vector<std::string> containing(const std::string& part) const;  // in the order raised

 private:
  std::vector<std::string> warnings_;
};

}  // namespace mrac::testing
