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
