// docs/tutorial.md cannot rot: every ```sh block is run, in order, from a scratch folder that
// sees the repository's data/ and the mrac under test as build/release/mrac; each must exit 0.
// The design shown in full must be data/examples/tutorial/arm.json byte for byte, the tune
// section shown must be the one in arm_tune.json, arm_tune.json must otherwise equal arm.json,
// and the numbers the tutorial took from `mrac identify` must be what it prints now.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reliability/reliability_util.h"
#include "test_util.h"

namespace mrac {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using reliability::repo_path;

struct Block {
  std::string language, text;
  int line;  // of the opening fence, 1-based
};

std::vector<Block> fenced_blocks(const std::string& markdown) {
  std::vector<Block> blocks;
  const auto lines = reliability::split_lines(markdown);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("```", 0) != 0 || lines[i].size() == 3) continue;
    Block b{lines[i].substr(3), "", static_cast<int>(i + 1)};
    for (++i; i < lines.size() && lines[i] != "```"; ++i) b.text += lines[i] + "\n";
    blocks.push_back(b);
  }
  return blocks;
}

std::vector<Block> blocks_of(const std::string& language) {
  std::vector<Block> out;
  for (const auto& b : fenced_blocks(testing::read_text(repo_path("docs/tutorial.md"))))
    if (b.language == language) out.push_back(b);
  return out;
}

TEST(ReliabilityTutorial, ShownFilesAreTheShippedOnes) {
  const auto json_blocks = blocks_of("json");
  ASSERT_EQ(json_blocks.size(), 2u) << "the tutorial shows arm.json, then the tune section of arm_tune.json";
  EXPECT_EQ(json_blocks[0].text, testing::read_text(repo_path("data/examples/tutorial/arm.json")))
      << "docs/tutorial.md line " << json_blocks[0].line << " must show data/examples/tutorial/arm.json in full";
  const Json arm = Json::parse(json_blocks[0].text);
  Json tune = Json::parse(testing::read_text(repo_path("data/examples/tutorial/arm_tune.json")));
  EXPECT_EQ(Json::parse(json_blocks[1].text)["tune"], tune["tune"])
      << "docs/tutorial.md line " << json_blocks[1].line << " must show the tune section of arm_tune.json";
  tune.erase("tune");
  tune.erase("description");
  Json arm_rest = arm;
  arm_rest.erase("description");
  EXPECT_EQ(tune, arm_rest) << "arm_tune.json must be arm.json plus a tune section";
}

TEST(ReliabilityTutorial, EveryShellBlockRuns) {
  const auto blocks = blocks_of("sh");
  ASSERT_GE(blocks.size(), 6u);
  const std::string scratch = testing::temp_dir("tutorial");
  fs::create_directory_symlink(repo_path("data"), scratch + "/data");
  fs::create_directories(scratch + "/build/release");
  fs::create_symlink(reliability::mrac_binary(), scratch + "/build/release/mrac");
  for (const auto& b : blocks) {
    const auto r = reliability::run_shell("bash -eo pipefail -c " + reliability::shell_quote(b.text), scratch);
    ASSERT_EQ(r.status, 0) << "docs/tutorial.md, the block at line " << b.line << ":\n"
                           << b.text << "--- stdout:\n" << r.out << "--- stderr:\n" << r.err;
    EXPECT_FALSE(r.out.empty()) << "the block at line " << b.line << " shows nothing";
  }

  // The numbers written into arm.json by hand: four decimals of theta and of theta +- 3 std.
  // kDecimal: rounding to four decimals is off by at most 0.5e-4; one more unit admits
  // last-bit differences between platforms, and nothing else.
  constexpr double kDecimal = 1e-4;
  const Json id = Json::parse(testing::read_text(scratch + "/runs/tutorial/identify/identified.json"));
  const Json arm = Json::parse(testing::read_text(repo_path("data/examples/tutorial/arm.json")));
  const Json& proj = arm["controller"]["projection"];
  for (std::size_t i = 0; i < 5; ++i) {
    const double theta = id["theta"][i].get<double>(), sd = id["theta_std_correlated"][i].get<double>();
    EXPECT_NEAR(arm["scenario"]["theta_hat0"][i].get<double>(), theta, kDecimal) << "theta_hat0[" << i << "]";
    EXPECT_NEAR(proj["lower"][i].get<double>(), theta - 3 * sd, kDecimal) << "projection.lower[" << i << "]";
    EXPECT_NEAR(proj["upper"][i].get<double>(), theta + 3 * sd, kDecimal) << "projection.upper[" << i << "]";
  }
  for (const char* file : {"runs/tutorial/gains.json", "runs/tutorial/before/metrics.json",
                           "runs/tutorial/tune/tuned.json", "runs/tutorial/after/metrics.json"})
    EXPECT_TRUE(fs::exists(scratch + "/" + file)) << file;
  EXPECT_EQ(Json::parse(testing::read_text(scratch + "/runs/tutorial/after/metrics.json"))["diverged"], false);
}

}  // namespace
}  // namespace mrac
