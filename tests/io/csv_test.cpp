// The CSV reader on what real loggers and spreadsheets write (comments, quotes, a '+' sign,
// trailing commas, CR-only line ends): the same numbers and line numbers as the plain file; and
// the faults it must name: an unclosed quote, a value no SI measurement reaches, a directory.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/error.h"
#include "io/csv.h"
#include "test_util.h"

namespace mrac {
namespace {

// The plain form: every variant below must read as this (values and file line numbers).
const char* kPlain = "t,q1,tau1\n0,0.5,-1.25\n0.01,0.25,3e-2\n";

void expect_same_table(const CsvTable& got, const std::vector<std::size_t>& lines, const std::string& what) {
  const CsvTable want = parse_csv(kPlain, "plain.csv");
  ASSERT_EQ(got.header, want.header) << what;
  ASSERT_EQ(got.rows(), want.rows()) << what;
  for (std::size_t j = 0; j < want.columns.size(); ++j) EXPECT_EQ(got.columns[j], want.columns[j]) << what;
  EXPECT_EQ(got.lines, lines) << what;
}

TEST(CsvReader, ReadsWhatLoggersAndSpreadsheetsWrite) {
  expect_same_table(parse_csv("# rig A, firmware 1.2\nt,q1,tau1\n0,0.5,-1.25\n# pause\n0.01,0.25,3e-2\n", "c.csv"),
                    {3, 5}, "comments");
  expect_same_table(parse_csv("  # indented comment\nt,q1,tau1\n0,0.5,-1.25\n0.01,0.25,3e-2\n# end\n", "c.csv"),
                    {3, 4}, "indented and final comments");
  expect_same_table(parse_csv("\"t\",\"q1\",\"tau1\"\n\"0\",\"0.5\",\"-1.25\"\n\"0.01\",\"0.25\",\"3e-2\"\n", "q.csv"),
                    {2, 3}, "quoted fields");
  expect_same_table(parse_csv("t,q1,tau1\n+0,+0.5,-1.25\n+1.0E-02,+2.5e-01,+3e-2\n", "p.csv"), {2, 3}, "'+' signs");
  expect_same_table(parse_csv("t,q1,tau1,\n0,0.5,-1.25,\n0.01,0.25,3e-2,\n", "tc.csv"), {2, 3}, "trailing commas");
  expect_same_table(parse_csv("t,q1,tau1\n0,0.5,-1.25,\n0.01,0.25,3e-2,\n", "tc.csv"), {2, 3}, "rows' trailing commas");
  expect_same_table(parse_csv("t,q1,tau1\r0,0.5,-1.25\r0.01,0.25,3e-2\r", "cr.csv"), {2, 3}, "CR-only line ends");
  expect_same_table(parse_csv("\xEF\xBB\xBFt,q1,tau1\r\n\r\n0,0.5,-1.25\r\n0.01,0.25,3e-2\r\n", "b.csv"), {3, 4},
                    "byte-order mark, CRLF, a blank line");
}

TEST(CsvReader, AQuotedHeaderNameKeepsItsCommaAndQuote) {
  const CsvTable t = parse_csv("\"q1, rad\",\"tau \"\"1\"\"\"\n1,2\n", "q.csv");
  ASSERT_EQ(t.header.size(), 2u);
  EXPECT_EQ(t.header[0], "q1, rad");
  EXPECT_EQ(t.header[1], "tau \"1\"");
}

void expect_error(const std::string& text, const std::string& where, const std::string& rule) {
  try {
    parse_csv(text, "log.csv");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(where), std::string::npos) << m;
    EXPECT_NE(m.find(rule), std::string::npos) << m;
  }
}

TEST(CsvReader, NamesTheFaultsItRefuses) {
  expect_error("t,q1\n0,\"0.5\n", "log.csv:2:1", "quoted field is not closed");
  expect_error("t,q1\n0,1e101\n", "log.csv:2:2", "beyond 1e100");
  expect_error("t,q1\n0,-1e101\n", "log.csv:2:2", "beyond 1e100");
  expect_error("t,q1\n0,+-1\n", "log.csv:2:2", "\"+-1\" is not a number");
  expect_error("# only a comment\n", "log.csv", "empty file");
  expect_error("t;q1;tau1;\n0;0.5;1;\n", "log.csv:1:1", "separated by ';' (semicolon)");  // a trailing ';' too
  // Integers with one field too many: no decimal commas to suggest.
  expect_error("a,b,c,d\n1,2,3,4,5\n", "log.csv:2:5", "row has 5 fields, the header has 4");
  expect_error("a,b,c,d\n1,2,3,4,5\n", "log.csv:2:5", "the header has 4");
  expect_error("a,b,c,d\n0,5,1,25,2,0,3,5\n", "log.csv:2:5", "decimal commas?");
  try {
    parse_csv("a,b,c,d\n1,2,3,4,5\n", "log.csv");
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find("decimal"), std::string::npos) << e.what();
  }
}

// Selected columns: the others' fields are not parsed (text, NaN, empty), and asking for one
// of them is the caller's bug, not the file's; the selected ones stay strict.
TEST(CsvReader, ReadsOnlyTheSelectedColumns) {
  const std::vector<std::string> only = {"t", "tau1", "absent"};
  const CsvTable t = parse_csv("t,mode,q1,tau1\n0,run,nan,-1.25\n0.01,,x,3e-2\n", "s.csv", &only);
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.column("t"), (std::vector<double>{0, 0.01}));
  EXPECT_EQ(t.column("tau1"), (std::vector<double>{-1.25, 3e-2}));
  EXPECT_TRUE(t.columns[1].empty() && t.columns[2].empty());
  EXPECT_THROW(t.column("q1"), std::logic_error);
  EXPECT_THROW(t.column("absent"), InputError);  // named in `only`, not in the file
  try {
    parse_csv("t,mode,tau1\n0,run,nan\n", "s.csv", &only);
    ADD_FAILURE() << "a NaN in a selected column was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.csv:2:3"), std::string::npos) << e.what();
  }
  try {
    parse_csv("t,mode,tau1\n0,run\n", "s.csv", &only);
    ADD_FAILURE() << "a short row was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("row has 2 fields"), std::string::npos) << e.what();
  }
}

// A logger stopped while writing its last line: with no line break after it, that line is
// dropped with a note when reading a log, and refused, saying the file looks cut short,
// otherwise. A short last line that a line break ends, or a short line before the last, is a
// malformed row either way; a whole last line without a line break is data.
TEST(CsvReader, ALogsLastLineCutShortIsDroppedWithANote) {
  const std::string whole = "t,q1,tau1\n0,1,2\n0.01,1.5,2.5\n";
  const CsvTable kept = parse_csv(whole + "0.02,1.75,3", "log.csv", nullptr, {.last_line = LastLine::drop_cut});
  EXPECT_EQ(kept.rows(), 3u);
  EXPECT_TRUE(kept.warnings.empty());
  for (const std::string cut : {"0.02,1.7", "0.02,1.75,3e", "0.02,\"1.7"}) {
    const CsvTable t = parse_csv(whole + cut, "log.csv", nullptr, {.last_line = LastLine::drop_cut});
    EXPECT_EQ(t.rows(), 2u) << cut;
    EXPECT_EQ(t.column("q1"), (std::vector<double>{1, 1.5})) << cut;
    ASSERT_EQ(t.warnings.size(), 1u) << cut;
    EXPECT_EQ(t.warnings[0].rfind("log.csv:4:", 0), 0u) << t.warnings[0];
    EXPECT_NE(t.warnings[0].find("last line is cut short"), std::string::npos) << t.warnings[0];
    try {
      parse_csv(whole + cut, "log.csv");
      ADD_FAILURE() << "a cut last line was accepted without drop_cut: " << cut;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("was the file cut short?"), std::string::npos) << e.what();
    }
  }
  for (const std::string& bad : {whole + "0.02,1.7\n", std::string("t,q1,tau1\n0,1\n0.01,1.5,2.5")}) {
    try {
      parse_csv(bad, "log.csv", nullptr, {.last_line = LastLine::drop_cut});
      ADD_FAILURE() << "a short row was accepted:\n" << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("row has 2 fields"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find("cut short"), std::string::npos) << e.what();
    }
  }
}

// A logger printing fixed-width numbers, stopped within the last one: the last line parses but
// its last field is shorter than on the 20 or more rows before; dropped as cut. With a line break
// after it, or after rows of varying width (shortest round-trip printing), it is data.
TEST(CsvReader, AFixedWidthLastFieldCutShortIsDropped) {
  std::string fixed = "t,tau1\n", varying = "t,tau1\n";
  for (int i = 0; i < 25; ++i) {
    char row[64];
    std::snprintf(row, sizeof row, "%.6e,%.6e\n", 0.01 * i, -0.618 + 0.001 * i);
    fixed += row;
    varying += format_number(0.01 * i) + "," + format_number(-0.618 + 0.001 * i) + "\n";  // 0.003, 0.30000000000000004, ...
  }
  const CsvRules log{.last_line = LastLine::drop_cut};
  const CsvTable cut = parse_csv(fixed + "2.500000e-01,-6.18e-0", "log.csv", nullptr, log);
  EXPECT_EQ(cut.rows(), 25u);
  ASSERT_EQ(cut.warnings.size(), 1u);
  EXPECT_NE(cut.warnings[0].find("log.csv:27:2: the file's last line is cut short (the last field has 7 characters, where "
                                 "the 25 rows before have 12"), std::string::npos) << cut.warnings[0];
  EXPECT_EQ(parse_csv(fixed + "2.500000e-01,-6.18e-0\n", "log.csv", nullptr, log).rows(), 26u);
  EXPECT_EQ(parse_csv(fixed + "2.500000e-01,6.180000e-01", "log.csv", nullptr, log).rows(), 26u);  // no sign: whole
  EXPECT_EQ(parse_csv(varying + "25,2", "log.csv", nullptr, log).rows(), 26u);
  EXPECT_THROW(parse_csv(fixed + "2.500000e-01,-6.18e-0", "log.csv"), InputError);
}

// A log's empty or NaN cells read as NaN (infinities stay refused), and its units row is kept
// apart; strictly read, both are refused.
TEST(CsvReader, ALogsMissingCellsAndUnitsRowAreKeptForTheCaller) {
  const std::string text = "t,q1,tau1,note\ns,rad,N m,\n0,,NaN,x\n0.01,1.5,null,\n0.02,nan,NA,\n";
  const CsvRules log{.missing_as_nan = true, .units_row = true};
  const std::vector<std::string> mapped{"t", "q1", "tau1"};  // (an empty unit in a selected column: no units row)
  const CsvTable t = parse_csv(text, "log.csv", &mapped, log);
  EXPECT_EQ(t.units_line, 2u);
  EXPECT_EQ(t.units, (std::vector<std::string>{"s", "rad", "N m", ""}));
  EXPECT_EQ(t.rows(), 3u);
  EXPECT_EQ(t.lines, (std::vector<std::size_t>{3, 4, 5}));
  EXPECT_TRUE(std::isnan(t.column("q1")[0]) && t.column("q1")[1] == 1.5 && std::isnan(t.column("q1")[2]));
  for (double x : t.column("tau1")) EXPECT_TRUE(std::isnan(x));
  EXPECT_THROW(parse_csv(text, "log.csv", &mapped), InputError);
  EXPECT_THROW(parse_csv(text, "log.csv", nullptr, log), InputError);
  EXPECT_THROW(parse_csv("t,q1\n0,inf\n", "log.csv", nullptr, log), InputError);
  // A row of numbers first is data: no units row then, and a later text row is refused.
  EXPECT_THROW(parse_csv("t,q1\n0,1\ns,rad\n", "log.csv", nullptr, log), InputError);
  // Only the selected columns decide: a units row whose selected cell is a number is data.
  const std::vector<std::string> only{"t"};
  EXPECT_EQ(parse_csv("t,q1\n0,rad\n1,2\n", "log.csv", &only, log).units_line, 0u);
}

TEST(CsvReader, ADirectoryIsNotACsvFile) {
  const std::string dir = testing::temp_dir("csv_directory");
  try {
    read_csv(dir);
    ADD_FAILURE() << "a directory was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mrac
