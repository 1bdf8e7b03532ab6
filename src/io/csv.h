// Numeric CSV tables: strict reading (one header line, then numbers only) and writing.
// Errors name the file, the line and the column: "arm.csv:12:3: <rule>".
#pragma once

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace mrac {

struct CsvTable {
  std::string source;                      // file name, for messages
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;  // columns[j][i]: column j, data row i (empty if not read)
  std::vector<char> read;                  // read[j]: column j was parsed (every one, unless selected)
  std::vector<std::size_t> lines;          // file line number of each data row (1-based)
  std::vector<std::string> warnings;       // what was read but not kept (LastLine::drop_cut), "file:line:col: ..."
  std::vector<std::string> units;          // units[j]: column j's cell of the units row (CsvRules::units_row), else empty
  std::size_t units_line = 0;              // its line, 0 when none

  std::size_t rows() const { return lines.size(); }
  bool has(const std::string& name) const;
  // The column's values; an InputError naming the file and listing the columns if absent;
  // std::logic_error if it is in the file but was not selected for reading.
  const std::vector<double>& column(const std::string& name) const;
  std::size_t index(const std::string& name) const;
};

// Reads a comma-separated file with a header line. Every field must be a finite number of at most
// 1e100 in magnitude (a leading '+' allowed); every row must have as many fields as the header;
// at least one data row. Taken as real loggers and spreadsheets write them: a UTF-8 byte-order
// mark, CRLF or CR-only line ends, blank lines, lines whose first non-blank character is '#'
// (comments, anywhere), fields in double quotes ("" for a quote inside), and a trailing comma
// on the header or on the rows. Throws InputError naming file:line:column and the rule broken.
// With `only` given, the columns it names are the ones parsed and kept (names it has that the
// file lacks are left to column() to refuse); the others' fields may hold anything, text or
// NaN, as a real log's status and time-stamp columns do, and cost no memory. Every row must
// still have the header's number of fields.
// How a log is read, beyond the rules above (the defaults read a trajectory or a reference,
// which must be whole, strictly):
// - last_line: the file's last line, when no line break ends it and it breaks a rule (too few
//   fields, a field that is not a number), or its last field is shorter (sign aside) than on
//   each of the 20 or more rows before (fixed-width printing), is a line a logger stopped while
//   writing.
//   LastLine::drop_cut drops it with a note in `warnings`; refuse refuses it as any other line,
//   saying that the file looks cut short.
// - lines, when not {0, 0}: the file's lines [first, last] (1-based) whose data rows are read; the
//   others are skipped unread (a second header, a run before a restart). The header is the
//   file's first line that is neither blank nor a comment, wherever the range starts.
// - missing_as_nan: an empty cell, or nan / NA / null (any case), of a selected column is read
//   as a quiet NaN, for the caller to judge (a sensor not yet started); infinities stay refused.
// - units_row: a first data row whose selected cells are none of them numbers, at least one a
//   text ("s", "rad", "N m": a logger's units line; a unit may be empty) and not the header's
//   names, is kept in `units` and not read as data.
enum class LastLine { refuse, drop_cut };
using LineRange = std::pair<std::size_t, std::size_t>;
struct CsvRules {
  LastLine last_line = LastLine::refuse;
  LineRange lines{0, 0};
  bool missing_as_nan = false;
  bool units_row = false;
};
CsvTable read_csv(const std::string& path, const std::vector<std::string>* only = nullptr, const CsvRules& rules = {});
CsvTable parse_csv(const std::string& text, const std::string& source, const std::vector<std::string>* only = nullptr,
                   const CsvRules& rules = {});

// Refuses a column that is not strictly increasing, naming the first offending line.
void require_strictly_increasing(const CsvTable& table, const std::string& column);

// Streams rows to a file (so long runs do not grow in memory); full precision.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& header);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  void row(const double* values, std::size_t count);
  void close();

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::size_t width_ = 0;
};

}  // namespace mrac
