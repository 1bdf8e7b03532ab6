#include "io/csv.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "common/error.h"

namespace mrac {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(trim(field));
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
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
  return columns[index(name)];
}

// "1,5": a decimal comma (digits on both sides of a comma).
bool has_decimal_comma(const std::string& line) {
  for (std::size_t i = 1; i + 1 < line.size(); ++i)
    if (line[i] == ',' && std::isdigit(static_cast<unsigned char>(line[i - 1])) &&
        std::isdigit(static_cast<unsigned char>(line[i + 1])))
      return true;
  return false;
}

// A header of one field that holds ';' or tabs: the file uses another separator.
// rest: the stream after the header; its first data line tells decimal commas (read only when
// the file is refused anyway).
void refuse_other_separator(const std::string& header, std::istream& rest, const std::string& at) {
  const bool semicolon = header.find(';') != std::string::npos, tab = header.find('\t') != std::string::npos;
  if (!semicolon && !tab) return;
  const std::string name = semicolon ? "';' (semicolon)" : "tab";
  std::string next_line;
  while (std::getline(rest, next_line) && trim(next_line).empty()) {
  }
  const bool commas = has_decimal_comma(next_line);
  fail(at, "the header is one field separated by " + name + std::string(commas ? ", and the data use decimal commas" : "") +
               ": this reader expects comma-separated values with a decimal point (export as CSV with ',' between "
               "fields and '.' in numbers)");
}

CsvTable parse_csv(const std::string& text_in, const std::string& source) {
  CsvTable table;
  table.source = source;
  // A UTF-8 byte-order mark (spreadsheet exports write one) is not part of the first name.
  const std::string text = text_in.rfind("\xEF\xBB\xBF", 0) == 0 ? text_in.substr(3) : text_in;
  std::istringstream in(text);
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!trim(line).empty()) break;
  }
  if (trim(line).empty()) fail(source, "empty file: expected a header line and data rows");
  table.header = split(line);
  if (table.header.size() == 1) refuse_other_separator(line, in, where(source, line_number, 1));
  for (std::size_t j = 0; j < table.header.size(); ++j) {
    if (table.header[j].empty()) fail(where(source, line_number, j + 1), "empty column name in header");
    for (std::size_t k = 0; k < j; ++k)
      if (table.header[k] == table.header[j])
        fail(where(source, line_number, j + 1), "duplicate column name \"" + table.header[j] + "\"");
  }
  table.columns.assign(table.header.size(), {});
  while (std::getline(in, line)) {
    ++line_number;
    if (trim(line).empty()) continue;
    const auto fields = split(line);
    if (fields.size() != table.header.size())
      fail(where(source, line_number, std::min(fields.size(), table.header.size()) + 1),
           "row has " + std::to_string(fields.size()) + " fields, the header has " +
               std::to_string(table.header.size()) +
               (fields.size() > table.header.size() && has_decimal_comma(line)
                    ? " (decimal commas? numbers must use '.' as the decimal point)"
                    : ""));
    for (std::size_t j = 0; j < fields.size(); ++j) {
      const std::string& f = fields[j];
      double value = 0;
      const auto result = std::from_chars(f.data(), f.data() + f.size(), value);
      if (f.empty() || result.ec != std::errc() || result.ptr != f.data() + f.size())
        fail(where(source, line_number, j + 1),
             "column \"" + table.header[j] + "\": \"" + f.substr(0, 40) + "\" is not a number");
      if (!std::isfinite(value))
        fail(where(source, line_number, j + 1), "column \"" + table.header[j] + "\": value must be finite");
      table.columns[j].push_back(value);
    }
    table.lines.push_back(line_number);
  }
  if (table.rows() == 0) fail(source, "no data rows after the header");
  return table;
}

CsvTable read_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_csv(buffer.str(), path);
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
