// Atomic outputs (src/io/output_dir.h): a failed run leaves the previous result in place, byte
// for byte, and no temporary folder behind; a successful run replaces the folder as a whole.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <map>
#include <string>

#include "reliability/reliability_util.h"
#include "test_util.h"

namespace mrac {
namespace {

namespace fs = std::filesystem;
using reliability::list_dir;
using reliability::run_shell;
using reliability::shell_quote;

std::map<std::string, std::string> snapshot(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& name : list_dir(dir)) files[name] = testing::read_text(dir + "/" + name);
  return files;
}

std::string short_design(const std::string& dir) {
  const std::string path = dir + "/good.json";
  testing::write_text(path, R"({
  "robot": {"model": "two_link_planar", "physical": {"masses": [10, 5], "lengths": [1, 1]}},
  "reference_model": {"num": [25], "den": [1, 10, 25]},
  "controller": {"type": "mrac", "lambda": 10, "observer": {"L1": 200, "L2": 10000}, "gamma": 0.1},
  "scenario": {"duration": 1, "reference": {"type": "step", "amplitude": 1}, "theta_hat0_scale": 0.75}
})");
  return path;
}

std::string mrac_cmd(const std::string& args) { return shell_quote(reliability::mrac_binary()) + " " + args; }

TEST(ReliabilityAtomic, FailedRunsLeaveThePreviousResultIntact) {
  const std::string in = testing::temp_dir("atomic_in");
  const std::string parent = testing::temp_dir("atomic_parent");
  const std::string out = parent + "/result";
  auto r = run_shell(mrac_cmd("simulate " + shell_quote(short_design(in)) + " --out " + shell_quote(out)));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto before = snapshot(out);
  ASSERT_TRUE(before.count("log.csv") && before.count("metrics.json")) << ::testing::PrintToString(list_dir(out));

  const std::string bad = std::string(MRAC_SOURCE_DIR) + "/tests/data/bad/";
  // Refused while loading; refused after the staging folder exists (the reference model is
  // checked when the controller is built); the other commands' failures into the same folder.
  for (const std::string& args :
       {"simulate " + shell_quote(bad + "zero_duration.json"), "simulate " + shell_quote(bad + "unstable_reference_model_sim.json"),
        "tune " + shell_quote(bad + "tune_lower_gt_upper.json"), "identify " + shell_quote(bad + "id_log_nan.json"),
        "synth " + shell_quote(bad + "syntax_truncated.json")}) {
    SCOPED_TRACE(args);
    r = run_shell(mrac_cmd(args + " --out " + shell_quote(out)));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(snapshot(out), before) << "the previous result changed";
    EXPECT_EQ(list_dir(parent), std::vector<std::string>{"result"}) << "temporaries left behind";
  }
}

TEST(ReliabilityAtomic, SuccessfulRunReplacesTheWholeFolder) {
  const std::string in = testing::temp_dir("atomic_replace_in");
  const std::string parent = testing::temp_dir("atomic_replace_parent");
  const std::string out = parent + "/result";
  fs::create_directories(out);
  testing::write_text(out + "/stale.txt", "from an older run");
  const auto r = run_shell(mrac_cmd("simulate " + shell_quote(short_design(in)) + " --out " + shell_quote(out)));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(out + "/stale.txt")) << "the folder was merged into, not replaced";
  EXPECT_TRUE(fs::exists(out + "/metrics.json"));
  EXPECT_EQ(list_dir(parent), std::vector<std::string>{"result"}) << "temporaries left behind";
}

// A run killed half-way (SIGKILL: no handler, no destructor) cannot touch the previous result:
// everything goes to a hidden staging sibling until the final rename. That sibling stays behind
// (nothing can remove it at SIGKILL); the test only asserts on the result folder.
TEST(ReliabilityAtomic, KilledRunLeavesThePreviousResult) {
  const std::string in = testing::temp_dir("atomic_kill_in");
  const std::string parent = testing::temp_dir("atomic_kill_parent");
  const std::string out = parent + "/result";
  auto r = run_shell(mrac_cmd("simulate " + shell_quote(short_design(in)) + " --out " + shell_quote(out)));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto before = snapshot(out);
  // 1000 s of a 1 kHz sampled controller (several seconds even on a fast machine, then the
  // plots): far longer than the 0.5 s before the kill.
  testing::write_text(in + "/long.json", R"({
  "robot": {"model": "two_link_planar", "physical": {"masses": [10, 5], "lengths": [1, 1]}},
  "reference_model": {"num": [25], "den": [1, 10, 25]},
  "controller": {"type": "mrac", "lambda": 10, "observer": {"L1": 200, "L2": 10000}, "gamma": 0.1},
  "scenario": {"duration": 1000, "reference": {"type": "sine", "amplitude": 0.5, "frequency": 0.2},
               "sampling_period": 0.001, "output_interval": 0.001}
})");
  r = run_shell(mrac_cmd("simulate " + shell_quote(in + "/long.json") + " --out " + shell_quote(out)) +
                " & pid=$!; sleep 0.5; kill -KILL $pid; wait $pid; echo $?");
  EXPECT_EQ(r.out, std::to_string(128 + SIGKILL) + "\n") << "the run was expected to be killed, not to finish: " << r.err;
  EXPECT_EQ(snapshot(out), before);
  // The killed run's staging folder is left behind (nothing can remove it at SIGKILL) ...
  std::vector<std::string> left;
  for (const auto& name : list_dir(parent))
    if (name != "result") left.push_back(name);
  ASSERT_EQ(left.size(), 1u) << "expected the killed run's staging folder";
  EXPECT_EQ(left[0].rfind(".result.tmp-", 0), 0u) << left[0];
  // ... and the next run into the same folder removes it (its process is gone), but not a
  // staging folder of a live process (here this test's own pid: a concurrent run).
  const std::string live = parent + "/.result.tmp-" + std::to_string(::getpid()) + "-1";
  std::filesystem::create_directories(live);
  r = run_shell(mrac_cmd("simulate " + shell_quote(short_design(in)) + " --out " + shell_quote(out)));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(parent + "/" + left[0])) << left[0];
  EXPECT_TRUE(std::filesystem::exists(live));
}

}  // namespace
}  // namespace mrac
