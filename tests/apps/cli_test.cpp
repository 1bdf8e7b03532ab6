// The command line end to end: exit status, stdout/stderr, and that nothing is written on error.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace mrac {
namespace {

using testing::read_text;
using testing::run_mrac;
using testing::source_path;
using testing::temp_dir;
using testing::write_text;
namespace fs = std::filesystem;

TEST(Cli, SynthPrintsThePaperGains) {
  const auto r = run_mrac("synth " + testing::source_path("data/paper/mrac.json"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["joints"].size(), 2u);
  for (const auto& joint : j["joints"]) {
    EXPECT_EQ(joint["d0"], -125.0);
    EXPECT_EQ(joint["d1"], -10.0);
    EXPECT_EQ(joint["d2"], 1000.0);
    EXPECT_EQ(joint["k"], 25.0);
    EXPECT_EQ(joint["l"], 1.0);
    EXPECT_EQ(joint["lambda"], 10.0);
    EXPECT_EQ(joint["W"]["den"].size(), 4u);
    EXPECT_EQ(joint["poles"].size(), 3u);
  }
  EXPECT_LT(j["max_matching_error"].get<double>(), 1e-9);
}

TEST(Cli, SynthWritesToOut) {
  const std::string dir = testing::temp_dir("synth_out");
  const auto r = run_mrac("synth " + testing::source_path("data/paper/mrac.json") + " --out " + dir + "/g.json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(nlohmann::json::parse(testing::read_text(dir + "/g.json"))["joints"][0]["d2"], 1000.0);
}

TEST(Cli, BadDesignExitsWithStatus2AndWritesNothing) {
  const std::string dir = testing::temp_dir("synth_bad");
  testing::write_text(dir + "/bad.json", R"({"robot": {"joints": 1}, "reference_model": {"num": [1], "den": [1, -1, 1]},
    "controller": {"type": "mrac", "lambda": 10}})");
  const auto r = run_mrac("synth " + dir + "/bad.json --out " + dir + "/g.json");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("reference_model: unstable"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/g.json"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);  // no temporary left
}

TEST(Cli, MissingFileAndUsageErrorsExitWith2) {
  EXPECT_EQ(run_mrac("synth /nonexistent/design.json").status, 2);
  EXPECT_EQ(run_mrac("frobnicate").status, 2);
  EXPECT_EQ(run_mrac("").status, 2);
}

TEST(Cli, MistypedCommandsAndOptionsAreNamedWithTheNearestValidOne) {
  auto r = run_mrac("simlate x.json --out y");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown command \"simlate\" (did you mean \"simulate\"?)"), std::string::npos) << r.err;
  r = run_mrac("simulate " + source_path("data/paper/mrac.json") + " --ot y");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown option \"--ot\" for simulate (did you mean \"--out\"?)"), std::string::npos) << r.err;
  r = run_mrac("frobnicate");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown command \"frobnicate\"; commands: synth, simulate"), std::string::npos) << r.err;
}

TEST(Cli, SynthCreatesTheFolderOfOutAndNeedsNoObserver) {
  const std::string dir = temp_dir("cli_synth_out");
  // The paper's design without its observer: synthesis does not use it.
  std::string text = read_text(source_path("data/paper/mrac.json"));
  const auto at = text.find("\"observer\"");
  ASSERT_NE(at, std::string::npos);
  text.erase(at, text.find('}', at) + 2 - at);  // "observer": {...},
  write_text(dir + "/no_observer.json", text);
  auto r = run_mrac("synth " + dir + "/no_observer.json --out " + dir + "/new/sub/gains.json");
  ASSERT_EQ(r.status, 0) << r.err << "\n" << text;
  EXPECT_NE(read_text(dir + "/new/sub/gains.json").find("\"d0\""), std::string::npos);
  // Simulation needs it, and says so.
  r = run_mrac("simulate " + dir + "/no_observer.json --out " + dir + "/sim");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("controller.observer: is required for simulation"), std::string::npos) << r.err;
}

// mrac model --states: the column names of excite's trajectory.csv (qdot, qddot) work as well as
// qd, qdd; --out's folder is made; a directory as --out, or a state beyond any arm's range, is
// bad input (exit 2) and leaves no file behind.
TEST(Cli, ModelStatesTakesEitherNamesAndFailsCleanly) {
  const std::string dir = temp_dir("cli_model_states");
  const std::string design = source_path("data/paper/mrac.json");
  write_text(dir + "/a.csv", "q1,q2,qd1,qd2,qdd1,qdd2\n0.1,0.2,0.3,0.4,0.5,0.6\n");
  write_text(dir + "/b.csv", "q1,q2,qdot1,qdot2,qddot1,qddot2\n0.1,0.2,0.3,0.4,0.5,0.6\n");
  auto r = run_mrac("model " + design + " --states " + dir + "/a.csv --out " + dir + "/a_out.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_mrac("model " + design + " --states " + dir + "/b.csv --out " + dir + "/new/sub/b_out.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_text(dir + "/a_out.csv"), read_text(dir + "/new/sub/b_out.csv"));
  fs::create_directories(dir + "/isdir");
  r = run_mrac("model " + design + " --states " + dir + "/a.csv --out " + dir + "/isdir");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  write_text(dir + "/c.csv", "q1,q2,qd1,qd2,qdd1,qdd2\n0.1,0.2,1e101,1,0.5,0.6\n");
  r = run_mrac("model " + design + " --states " + dir + "/c.csv --out " + dir + "/c_out.csv");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("c.csv:2:3: column \"qd1\": 1e101 is beyond 1e100"), std::string::npos) << r.err;
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos) << entry.path();
  EXPECT_FALSE(fs::exists(dir + "/c_out.csv"));
}

// A relative --out whose first folder is missing ("runs/a/b" with no runs/) is made, as synth's
// is: the writability probe looked for the missing folder itself and refused it.
TEST(Cli, ARelativeOutWithMissingFoldersIsMade) {
  const std::string dir = temp_dir("cli_relative_out");
  const fs::path before = fs::current_path();
  fs::current_path(dir);
  const auto r = run_mrac("simulate " + source_path("data/paper/mrac.json") + " --out runs/a/b");
  fs::current_path(before);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir + "/runs/a/b/metrics.json"));
}

TEST(Cli, HelpAndVersion) {
  auto r = run_mrac("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("synth"), std::string::npos);
  r = run_mrac("synth --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--out"), std::string::npos);
  r = run_mrac("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("mrac "), std::string::npos);
}

}  // namespace
}  // namespace mrac
