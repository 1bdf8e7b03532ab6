// The bad-input corpus (tests/data/bad, table expected.tsv): every file is refused with exit
// status 2 and exactly one line on stderr that names the file, the JSON path or line:column and
// the rule; nothing is written (the --out target is not created, no temporary is left behind).
// Also the inputs too large to commit (a huge line), generated at run time, and the known bugs.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "common/error.h"
#include "config/design.h"
#include "io/csv.h"
#include "reliability/reliability_util.h"
#include "test_util.h"

namespace mrac {
namespace {

namespace fs = std::filesystem;
using reliability::list_dir;
using reliability::run_shell;
using reliability::shell_quote;
using reliability::split_lines;

const std::string kCorpus = std::string(MRAC_SOURCE_DIR) + "/tests/data/bad";

struct BadCase {
  std::string file, command, where, rule, bug;
};

std::string expand(std::string text) {
  const std::string token = "{dir}";
  for (auto at = text.find(token); at != std::string::npos; at = text.find(token, at + kCorpus.size()))
    text.replace(at, token.size(), kCorpus);
  return text;
}

std::vector<BadCase> load_table() {
  std::vector<BadCase> cases;
  std::ifstream in(kCorpus + "/expected.tsv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, '\t')) f.push_back(cell);
    while (f.size() < 5) f.emplace_back();
    cases.push_back({f[0], f[1], expand(f[2]), expand(f[3]), f[4]});
  }
  return cases;
}

// For gtest's and ctest's listings: the file, not the bytes of the struct.
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.command << " " << c.file; }

std::string test_name(const ::testing::TestParamInfo<BadCase>& info) {
  std::string name;
  for (char c : info.param.file) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return name;
}

// The checks every refused input must pass; `named` is the file the message must name.
void expect_refused(const reliability::ShellResult& r, const std::string& named, const std::string& where,
                    const std::string& rule, const std::string& tmp) {
  EXPECT_EQ(r.status, 2) << r.err;
  const auto lines = split_lines(r.err);
  ASSERT_EQ(lines.size(), 1u) << "stderr must be exactly one line:\n" << r.err;
  const std::string& msg = lines[0];
  const std::string prefix = "mrac: error: " + where + ": ";
  EXPECT_EQ(msg.rfind(prefix, 0), 0u) << "expected the message to start with\n  " << prefix << "\ngot\n  " << msg;
  EXPECT_NE(msg.find(rule), std::string::npos) << "rule fragment\n  " << rule << "\nnot in\n  " << msg;
  EXPECT_NE(msg.find(named), std::string::npos) << "the message does not name " << named << ":\n  " << msg;
  EXPECT_TRUE(r.out.empty()) << r.out;
  // Atomic outputs: nothing at --out, and no temporary sibling left in its folder.
  EXPECT_FALSE(fs::exists(tmp + "/out"));
  EXPECT_TRUE(list_dir(tmp).empty()) << "left behind: " << ::testing::PrintToString(list_dir(tmp));
}

class ReliabilityBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(ReliabilityBadInput, RefusedWithOneMessageAndNothingWritten) {
  const BadCase& c = GetParam();
  if (!c.bug.empty()) GTEST_SKIP() << "BUG: " << c.bug;
  const std::string tmp = testing::temp_dir("bad_" + c.file);
  const std::string file = kCorpus + "/" + c.file;
  const auto r = run_shell(shell_quote(reliability::mrac_binary()) + " " + c.command + " " + shell_quote(file) +
                           " --out " + shell_quote(tmp + "/out"));
  expect_refused(r, file, c.where, c.rule, tmp);
}

INSTANTIATE_TEST_SUITE_P(ReliabilityCorpus, ReliabilityBadInput, ::testing::ValuesIn(load_table()), test_name);

// The table covers every design file of the corpus, every log is used by some design, and the
// corpus has at least the 40 files the issue asks for.
TEST(ReliabilityBadInputCorpus, TableCoversTheCorpus) {
  const auto cases = load_table();
  std::set<std::string> in_table;
  for (const auto& c : cases) {
    EXPECT_TRUE(in_table.insert(c.file).second) << "listed twice: " << c.file;
    EXPECT_TRUE(c.command == "synth" || c.command == "simulate" || c.command == "tune" || c.command == "identify" ||
                c.command == "excite")
        << c.file << ": " << c.command;
  }
  std::string designs_text;
  int files = 0;
  for (const auto& name : list_dir(kCorpus)) {
    if (name == "expected.tsv") continue;
    ++files;
    if (fs::path(name).extension() == ".json") {
      EXPECT_TRUE(in_table.count(name)) << name << " is not in expected.tsv";
      designs_text += testing::read_text(kCorpus + "/" + name);
    }
  }
  for (const auto& name : list_dir(kCorpus)) {
    if (fs::path(name).extension() == ".csv") {
      EXPECT_NE(designs_text.find("\"" + name + "\""), std::string::npos) << name << " is used by no design";
    }
  }
  EXPECT_GE(files, 40);
}

// ---- generated at run time: too large to commit ------------------------------------------------

// A design file that is one 16 MiB line with a syntax error at its very end: the message gives
// the exact line and column (counted in bytes, 1-based).
TEST(ReliabilityBadInputGenerated, HugeLineDesign) {
  const std::string tmp = testing::temp_dir("huge_line_design");
  const std::string dir = testing::temp_dir("huge_line_design_in");
  const std::string file = dir + "/huge.json";
  const std::size_t filler = 16u << 20;
  std::string text = "{\"description\": \"" + std::string(filler, 'x') + "\", \"robot\": {\"joints\": 1}";
  const std::size_t column = text.size() + 1;  // the end of input, where '}' is missing
  testing::write_text(file, text);
  const auto r = run_shell(shell_quote(reliability::mrac_binary()) + " synth " + shell_quote(file) + " --out " +
                           shell_quote(tmp + "/out"));
  expect_refused(r, file, file + ":1:" + std::to_string(column), "unexpected end of input", tmp);
  EXPECT_LT(r.err.size(), 1000u) << "the message must not echo the huge line";
}

// A log with a row of 10^6 fields (about 2 MB on one line) read through an identify design.
TEST(ReliabilityBadInputGenerated, HugeLineLog) {
  const std::string tmp = testing::temp_dir("huge_line_log");
  const std::string dir = testing::temp_dir("huge_line_log_in");
  std::string log = "time,pos1,pos2,tau1,tau2\n0,0,0,0,0\n";
  const std::size_t fields = 1000000;
  for (std::size_t i = 0; i < fields; ++i) log += i ? ",1" : "0.01";
  log += "\n0.02,0,0,0,0\n";
  testing::write_text(dir + "/wide.csv", log);
  testing::write_text(dir + "/design.json", R"({"robot": {"model": "two_link_planar", "physical": {"masses": [10, 5], "lengths": [1, 1]}},
    "identify": {"log": {"file": "wide.csv", "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]}}, "initial": "ols"}})");
  const auto r = run_shell(shell_quote(reliability::mrac_binary()) + " identify " + shell_quote(dir + "/design.json") +
                           " --out " + shell_quote(tmp + "/out"));
  expect_refused(r, dir + "/design.json", dir + "/wide.csv:3:6", "row has 1000000 fields, the header has 5", tmp);
  EXPECT_LT(r.err.size(), 1000u) << "the message must not echo the huge line";
}

// A header of 10^4 distinct columns with a duplicate of the first at the end: the column is exact.
TEST(ReliabilityBadInputGenerated, WideHeaderWithDuplicateAtTheEnd) {
  std::string header;
  const int columns = 10000;
  for (int j = 0; j < columns; ++j) header += (j ? ",c" : "c") + std::to_string(j);
  header += ",c0\n";
  try {
    parse_csv(header + "1\n", "wide.csv");
    ADD_FAILURE() << "a duplicate column was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "wide.csv:1:" + std::to_string(columns + 1));
    EXPECT_NE(e.rule().find("duplicate column name \"c0\""), std::string::npos) << e.what();
  }
}

// Spreadsheet exports: a UTF-8 byte-order mark before the header is skipped (it would otherwise
// be part of the first column's name, "\xEF\xBB\xBFtime", and the column "not found").
TEST(ReliabilityCsv, AByteOrderMarkIsSkipped) {
  const CsvTable t = parse_csv("\xEF\xBB\xBFtime,q1\n0,1\n0.1,2\n", "bom.csv");
  ASSERT_EQ(t.header.size(), 2u);
  EXPECT_EQ(t.header[0], "time");
  EXPECT_EQ(t.column("q1")[1], 2.0);
  // Only at the very start: a mark elsewhere stays a bad cell.
  EXPECT_THROW(parse_csv("time,q1\n0,\xEF\xBB\xBF" "1\n", "bom.csv"), InputError);
}

// ---- bugs found by this corpus, fixed: regression tests -------------------------------------

// 100000 nested arrays (200 kB) in a design file used to crash mrac (SIGSEGV: the recursive copy
// of the document overflowed the stack); parse_json_text now refuses nesting beyond 100 levels.
TEST(ReliabilityBadInputGenerated, DeeplyNestedDesign) {
  const std::string tmp = testing::temp_dir("deep");
  const std::string dir = testing::temp_dir("deep_in");
  const std::size_t depth = 100000;
  testing::write_text(dir + "/deep.json", "{\"description\": " + std::string(depth, '[') + std::string(depth, ']') +
                                              ", \"robot\": {\"joints\": 1}}");
  const auto r = run_shell(shell_quote(reliability::mrac_binary()) + " synth " + shell_quote(dir + "/deep.json") +
                           " --out " + shell_quote(tmp + "/out"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(split_lines(r.err).size(), 1u) << r.err;
}

// `--out DIR/` (a trailing slash, as shell completion writes it) used to put the staging folder
// inside DIR and fail at the end with status 1; the trailing separator is now ignored.
TEST(ReliabilityBadInputGenerated, OutWithTrailingSlash) {
  const std::string tmp = testing::temp_dir("trailing_slash");
  const auto r = run_shell(shell_quote(reliability::mrac_binary()) + " simulate " +
                           shell_quote(reliability::repo_path("data/paper/mrac.json")) + " --out " +
                           shell_quote(tmp + "/res/"));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(tmp + "/res/metrics.json"));
}

// `--out` naming an existing regular file, even the design file itself, used to replace (delete)
// the file; it is now refused with status 2 before the run, and the file kept.
TEST(ReliabilityBadInputGenerated, OutNamingAnExistingFileKeepsIt) {
  const std::string dir = testing::temp_dir("out_is_file");
  const std::string design = dir + "/d.json";
  testing::write_text(design, testing::read_text(reliability::repo_path("data/paper/mrac.json")));
  const auto r = run_shell(shell_quote(reliability::mrac_binary()) + " simulate " + shell_quote(design) + " --out " +
                           shell_quote(design));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(fs::is_regular_file(design)) << "the design file was replaced";
}

// `--out ""` used to run the whole simulation and then fail with status 1; an empty output path
// is now a usage error (status 2, before the run).
TEST(ReliabilityBadInputGenerated, EmptyOutIsAUsageError) {
  const std::string dir = testing::temp_dir("out_empty");
  const auto r = run_shell("cd " + shell_quote(dir) + " && " + shell_quote(reliability::mrac_binary()) +
                           " simulate " + shell_quote(reliability::repo_path("data/paper/mrac.json")) + " --out ''");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(list_dir(dir).empty());
}

// An `--out` that cannot be written (under a file, or where the file system takes no new entry)
// used to run the whole simulation and then fail as an internal error (status 1). It is refused
// before the run with status 2, naming --out and the folder, and leaves nothing behind.
TEST(ReliabilityBadInputGenerated, UnwritableOutIsRefusedBeforeTheRun) {
  const std::string dir = testing::temp_dir("out_unwritable");
  testing::write_text(dir + "/file", "x");
  std::vector<std::string> outs{dir + "/file/run", dir + "/file/a/b/"};
  if (fs::exists("/proc/self")) outs.push_back("/proc/mrac-test-" + std::to_string(::getpid()) + "/run");
  for (const std::string& out : outs) {
    const auto r = run_shell(shell_quote(reliability::mrac_binary()) + " simulate " +
                             shell_quote(reliability::repo_path("data/paper/mrac.json")) + " --out " + shell_quote(out));
    EXPECT_EQ(r.status, 2) << out << "\n" << r.err;
    EXPECT_NE(r.err.find("mrac: error: --out: cannot write into"), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "") << "the run went ahead: " << out;
  }
  EXPECT_EQ(list_dir(dir), std::vector<std::string>{"file"});
}

// Usage errors (CLI11) are one line in the "mrac: error: ..." form of every other message.
TEST(ReliabilityBadInputGenerated, UsageErrorsHaveTheCommonForm) {
  const auto r = run_shell(shell_quote(reliability::mrac_binary()) + " simulate " +
                           shell_quote(reliability::repo_path("data/paper/mrac.json")));
  EXPECT_EQ(r.status, 2);
  if (split_lines(r.err).size() != 1 || r.err.rfind("mrac: error: ", 0) != 0)
    ADD_FAILURE() << "a usage error must be one \"mrac: error: <rule>\" line; got:\n" << r.err;
}

}  // namespace
}  // namespace mrac
