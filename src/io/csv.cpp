#include "io/csv.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "common/error.h"
#include "common/number_text.h"

namespace mrac {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// The fields of one line: separated by commas, trimmed; a field in double quotes (as spreadsheets
// and pandas' QUOTE_ALL write them) is taken without its quotes, "" inside standing for one quote
// and commas inside belonging to the field. unterminated: set when a quote is never closed.
std::vector<std::string> split(const std::string& line, bool& unterminated) {
  std::vector<std::string> fields;
  unterminated = false;
  std::size_t i = 0;
  while (true) {
    std::string field;
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i < line.size() && line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"' && i + 1 < line.size() && line[i + 1] == '"') {
          field += '"';
          i += 2;
        } else if (line[i] == '"') {
          closed = true;
          ++i;
          break;
        } else {
          field += line[i++];
        }
      }
      if (!closed) unterminated = true;
      while (i < line.size() && line[i] != ',') field += line[i++];  // after the quotes: kept, so it fails
      fields.push_back(trim(field));
    } else {
      const std::size_t comma = line.find(',', i);
      fields.push_back(trim(line.substr(i, comma == std::string::npos ? std::string::npos : comma - i)));
      i = comma == std::string::npos ? line.size() : comma;
    }
    if (i >= line.size()) break;
    ++i;  // the comma
  }
  return fields;
}

// A comment line: its first non-blank character is '#' (loggers write their settings so).
bool is_comment(const std::string& line) {
  const auto b = line.find_first_not_of(" \t\r");
  return b != std::string::npos && line[b] == '#';
}

std::string where(const std::string& source, std::size_t line, std::size_t column) {
  return source + ":" + std::to_string(line) + ":" + std::to_string(column);
}

}  // namespace

bool CsvTable::has(const std::string& name) const {
  for (const auto& h : header)
    if (h == name) return true;
  return false;
}

std::size_t CsvTable::index(const std::string& name) const {
  for (std::size_t j = 0; j < header.size(); ++j)
    if (header[j] == name) return j;
  std::string list;
  for (const auto& h : header) list += (list.empty() ? "" : ", ") + h;
  fail(source, "missing column \"" + name + "\" (columns: " + list + ")");
}

const std::vector<double>& CsvTable::column(const std::string& name) const {
  const std::size_t j = index(name);
  if (!read.empty() && !read[j]) throw std::logic_error(source + ": column \"" + name + "\" was not selected for reading");
  return columns[j];
}

// "1,5": a decimal comma (digits on both sides of a comma).
bool has_decimal_comma(const std::string& line) {
  for (std::size_t i = 1; i + 1 < line.size(); ++i)
    if (line[i] == ',' && std::isdigit(static_cast<unsigned char>(line[i - 1])) &&
        std::isdigit(static_cast<unsigned char>(line[i + 1])))
      return true;
  return false;
}

// The lines of a text held once in memory (a log of a million rows is 170 MB: no copies), as
// std::getline gives them: without their '\n' (a CRLF's '\r' stays; trim drops it). A text with
// no '\n' at all is split at '\r' (classic Mac OS line ends).
class LineReader {
 public:
  explicit LineReader(std::string_view text)
      : text_(text), end_(text.find('\n') == std::string_view::npos ? '\r' : '\n') {}
  bool next(std::string& line) {
    if (at_ >= text_.size()) return false;
    const std::size_t stop = std::min(text_.find(end_, at_), text_.size());
    line.assign(text_.data() + at_, stop - at_);
    unterminated_ = stop == text_.size();
    at_ = stop + 1;
    return true;
  }
  // The line next() returned last is the text's end, with no line break after it.
  bool unterminated() const { return unterminated_; }

 private:
  std::string_view text_;
  char end_;
  std::size_t at_ = 0;
  bool unterminated_ = false;
};

// A header of one field that holds ';' or tabs: the file uses another separator.
// rest: the stream after the header; its first data line tells decimal commas (read only when
// the file is refused anyway).
void refuse_other_separator(const std::string& header, LineReader& rest, const std::string& at) {
  const bool semicolon = header.find(';') != std::string::npos, tab = header.find('\t') != std::string::npos;
  if (!semicolon && !tab) return;
  const std::string name = semicolon ? "';' (semicolon)" : "tab";
  std::string next_line;
  while (rest.next(next_line) && trim(next_line).empty()) {
  }
  const bool commas = has_decimal_comma(next_line);
  fail(at, "the header is one field separated by " + name + std::string(commas ? ", and the data use decimal commas" : "") +
               ": this reader expects comma-separated values with a decimal point (export as CSV with ',' between "
               "fields and '.' in numbers)");
}

namespace {

// Beyond any logged SI quantity (a nanosecond UNIX time is 1.7e18): a value past it is a logging
// fault, and its square would overflow the solvers' sums of squares.
constexpr double kMaxMagnitude = 1e100;  // the message below names it
// Rows of one width for the last field before a cut last line's shorter one is taken as cut.
constexpr std::size_t kFixedWidthRows = 20;

// One more field than the header, the last one empty: a trailing comma, as many loggers write.
void drop_trailing_empty(std::vector<std::string>& fields, std::size_t expected) {
  if (fields.size() == expected + 1 && fields.back().empty()) fields.pop_back();
}

std::vector<std::string> split_checked(const std::string& line, const std::string& at) {
  bool unterminated = false;
  auto fields = split(line, unterminated);
  if (unterminated) fail(at, "a quoted field is not closed (a '\"' without its pair)");
  return fields;
}

// A cell a logger leaves for a value it does not have yet: empty, nan, NA or null, any case
// (no copy: it runs on every cell of a log).
bool is_missing(const std::string& f) {
  if (f.size() > 4) return false;
  char lower[5] = {};
  for (std::size_t i = 0; i < f.size(); ++i) lower[i] = static_cast<char>(std::tolower(static_cast<unsigned char>(f[i])));
  const std::string_view v(lower, f.size());
  return v.empty() || v == "nan" || v == "-nan" || v == "+nan" || v == "na" || v == "null";
}

// Data line line_number's selected fields into values (the others left as they are), or an
// InputError naming the line and the column; last_width: the last field's characters, sign
// aside.
void parse_row(const CsvTable& table, const std::string& line, std::size_t line_number, std::vector<double>& values,
               bool missing_as_nan, std::size_t& last_width) {
  const std::string& source = table.source;
  auto fields = split_checked(line, where(source, line_number, 1));
  drop_trailing_empty(fields, table.header.size());
  // (A sign is not counted: fixed-width printing gives negative numbers one character more.)
  last_width = fields.empty() ? 0 : fields.back().size() - (!fields.back().empty() && (fields.back()[0] == '-' || fields.back()[0] == '+'));
  if (fields.size() != table.header.size()) {
    // Decimal commas split each number in two: many more fields, and no decimal point anywhere.
    const bool decimal_commas = fields.size() >= table.header.size() + (table.header.size() + 1) / 2 &&
                                line.find('.') == std::string::npos && has_decimal_comma(line);
    fail(where(source, line_number, std::min(fields.size(), table.header.size()) + 1),
         "row has " + std::to_string(fields.size()) + " fields, the header has " +
             std::to_string(table.header.size()) +
             (decimal_commas ? " (decimal commas? numbers must use '.' as the decimal point)" : ""));
  }
  for (std::size_t j = 0; j < fields.size(); ++j) {
    if (!table.read[j]) continue;
    const std::string& f = fields[j];
    double& value = values[j];
    if (missing_as_nan && is_missing(f)) {
      value = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    if (!parse_number(f, value))
      fail(where(source, line_number, j + 1), "column \"" + table.header[j] + "\": \"" + f.substr(0, 40) + "\" is not a number");
    if (!std::isfinite(value))
      fail(where(source, line_number, j + 1), "column \"" + table.header[j] + "\": value must be finite");
    if (std::abs(value) > kMaxMagnitude)
      fail(where(source, line_number, j + 1),
           "column \"" + table.header[j] + "\": " + f.substr(0, 40) +
               " is beyond 1e100 in magnitude: not a measurement in SI units (a logging fault?)");
  }
}

// A line's fields as a row has them (a trailing comma dropped); empty when a quote is left open.
std::vector<std::string> row_fields(const CsvTable& table, const std::string& line) {
  bool unterminated = false;
  auto fields = split(line, unterminated);
  if (unterminated) return {};
  drop_trailing_empty(fields, table.header.size());
  return fields;
}

// The header's fields again (a logger restarted in append mode).
bool repeats_header(const CsvTable& table, const std::string& line) { return row_fields(table, line) == table.header; }

// No selected cell a number, at least one a text that is not missing ("s", "rad"; a unit may be
// empty, for a dimensionless column); the header's own names are no units row (refused as data,
// at their line, as a restart).
bool is_units_row(const CsvTable& table, const std::string& line) {
  const auto fields = row_fields(table, line);
  if (fields.size() != table.header.size()) return false;
  bool any = false, header = true;
  for (std::size_t j = 0; j < fields.size(); ++j) {
    if (!table.read[j]) continue;
    double value = 0;
    if (parse_number(fields[j], value)) return false;
    header = header && fields[j] == table.header[j];
    any = any || (!fields[j].empty() && !is_missing(fields[j]));
  }
  return any && !header;
}

}  // namespace

CsvTable parse_csv(const std::string& text_in, const std::string& source, const std::vector<std::string>* only,
                   const CsvRules& rules) {
  const LineRange lines = rules.lines;
  CsvTable table;
  table.source = source;
  // A UTF-8 byte-order mark (spreadsheet exports write one) is not part of the first name.
  std::string_view text(text_in);
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  LineReader in(text);
  std::string line;
  std::size_t line_number = 0;
  bool found = false;
  while (in.next(line)) {
    ++line_number;
    if (!trim(line).empty() && !is_comment(line)) {
      found = true;
      break;
    }
  }
  if (!found) fail(source, "empty file: expected a header line and data rows ('#' lines are comments)");
  table.header = split_checked(line, where(source, line_number, 1));
  // A header that ends with a comma: the rows end with one too (or not); the empty name is dropped.
  if (table.header.size() > 1 && table.header.back().empty()) table.header.pop_back();
  if (table.header.size() == 1) refuse_other_separator(line, in, where(source, line_number, 1));
  for (std::size_t j = 0; j < table.header.size(); ++j) {
    if (table.header[j].empty()) fail(where(source, line_number, j + 1), "empty column name in header");
    for (std::size_t k = 0; k < j; ++k)
      if (table.header[k] == table.header[j])
        fail(where(source, line_number, j + 1), "duplicate column name \"" + table.header[j] + "\"");
  }
  table.columns.assign(table.header.size(), {});
  table.read.assign(table.header.size(), only ? 0 : 1);
  if (only)
    for (std::size_t j = 0; j < table.header.size(); ++j)
      table.read[j] = std::find(only->begin(), only->end(), table.header[j]) != only->end();
  std::vector<double> values(table.header.size());
  std::size_t width = 0, width_run = 0;  // the last field's width, and the rows in a row that had it
  while (in.next(line)) {
    ++line_number;
    if (lines.first > 0 && (line_number < lines.first || line_number > lines.second)) continue;
    if (trim(line).empty() || is_comment(line)) continue;
    // The file's end with no line break after it: the line a logger was writing when it stopped.
    const bool cut = in.unterminated();
    if (rules.units_row && table.rows() == 0 && table.units_line == 0 && is_units_row(table, line)) {
      table.units = row_fields(table, line);
      table.units_line = line_number;
      continue;
    }
    std::size_t last_width = 0;
    try {
      parse_row(table, line, line_number, values, rules.missing_as_nan, last_width);
      // A logger that prints fixed-width numbers (%.18e) and stopped within the last one: the
      // line parses, its last field shorter than on every one of the rows before.
      if (cut && width_run >= kFixedWidthRows && last_width < width)
        fail(where(source, line_number, table.header.size()),
             "the last field has " + std::to_string(last_width) + " characters, where the " +
                 std::to_string(width_run) + " rows before have " + std::to_string(width));
      width_run = last_width == width ? width_run + 1 : 1;
      width = last_width;
    } catch (const InputError& e) {
      if (repeats_header(table, line))  // looked for only here: a split more per row otherwise
        fail(where(source, line_number, 1),
             "the header again: a logger restarted in append mode? The runs before and after it are logs of their "
             "own: fit each with its lines (a log's \"lines\": [first, last])");
      if (!cut) throw;
      if (rules.last_line == LastLine::refuse)
        fail(e.where(), e.rule() + " (the file's last line, with no line break after it: was the file cut short?)");
      table.warnings.push_back(e.where() + ": the file's last line is cut short (" + e.rule() +
                               ", and no line break ends it): the logger stopped while writing it; it is dropped");
      break;
    }
    for (std::size_t j = 0; j < values.size(); ++j)
      if (table.read[j]) table.columns[j].push_back(values[j]);
    table.lines.push_back(line_number);
  }
  if (table.rows() == 0)
    fail(source, lines.first > 0 ? "no data rows within lines [" + std::to_string(lines.first) + ", " + std::to_string(lines.second) + "]"
                                 : std::string("no data rows after the header"));
  return table;
}

CsvTable read_csv(const std::string& path, const std::vector<std::string>* only, const CsvRules& rules) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(path, "is a directory, not a CSV file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open file for reading");
  std::string text;  // read once, at its size: no stream buffer beside it
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size > 0) {
    text.resize(static_cast<std::size_t>(size));
    in.read(text.data(), size);
    text.resize(static_cast<std::size_t>(in.gcount()));
  } else {  // not seekable (a pipe): streamed
    std::ostringstream buffer;
    buffer << in.rdbuf();
    text = buffer.str();
  }
  return parse_csv(text, path, only, rules);
}

void require_strictly_increasing(const CsvTable& table, const std::string& name) {
  const auto& c = table.column(name);
  const std::size_t j = table.index(name);
  for (std::size_t i = 1; i < c.size(); ++i)
    if (!(c[i] > c[i - 1]))
      fail(where(table.source, table.lines[i], j + 1),
           "column \"" + name + "\" must be strictly increasing (" + format_number(c[i]) +
               " after " + format_number(c[i - 1]) + ")");
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& header)
    : path_(path), width_(header.size()) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw std::runtime_error("cannot open " + path + " for writing");
  for (std::size_t j = 0; j < header.size(); ++j) std::fprintf(file_, "%s%s", j ? "," : "", header[j].c_str());
  std::fputc('\n', file_);
}

CsvWriter::~CsvWriter() {
  if (file_) std::fclose(file_);
}

void CsvWriter::row(const double* values, std::size_t count) {
  char buffer[32];
  for (std::size_t j = 0; j < count; ++j) {
    auto r = std::to_chars(buffer, buffer + sizeof buffer, values[j]);
    if (j) std::fputc(',', file_);
    std::fwrite(buffer, 1, static_cast<std::size_t>(r.ptr - buffer), file_);
  }
  std::fputc('\n', file_);
}

void CsvWriter::close() {
  if (file_ && std::fclose(file_) != 0) {
    file_ = nullptr;
    throw std::runtime_error("error writing " + path_);
  }
  file_ = nullptr;
}

}  // namespace mrac
