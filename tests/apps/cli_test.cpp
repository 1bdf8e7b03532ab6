// The command line end to end: exit status, stdout/stderr, and that nothing is written on error.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace mrac {
namespace {

using testing::run_mrac;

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
