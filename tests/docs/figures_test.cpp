// Issue 13: every figure quoted in README.md and docs/*.md comes from a command, and is rerun.
//
// A quoted figure carries an invisible tag right after it, `0.3045<!-- figure: readme_paper_mrac -->`,
// and docs/figures.tsv has one `figure` row per tag: the doc it is in, the run(s) that produce it,
// an expression that extracts the value from the runs' outputs, and the tolerance. A `run` row
// holds the command line (typed from the repository root; outputs go to runs/), whether it is
// cheap (rerun by this test) or expensive (rerun by the script it names, scripts/figures.sh), and
// whether it needs the real-arm logs. The format is documented at the top of docs/figures.tsv.
//
// DocsFigures.* checks the registry against the docs: every tag has a row, every row's tag is in
// its doc exactly once and follows a number, expressions parse, tolerances have reasons, scripts
// exist, every run yields a figure. Docs/DocsFiguresRun.QuotedFiguresHold/<run> runs one run
// (and the runs its figures also need) in a scratch folder laid out like the repository (data/,
// scripts/, tests/ linked, the mrac under test as build/release/mrac, a gnuplot stub first on
// PATH: plots cost most of the time and no figure comes from them), each command once per
// process, and compares every figure of that run with the numbers written before its tag; a
// failure prints both, the doc line, the expression and the command. Runs that need the
// double-pendulum logs skip without them, like tests/identify/real_arm_test.cpp. MRAC_FIGURES=all
// also runs the expensive ones; MRAC_FIGURES_VERBOSE=1 prints every figure beside its value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "reliability/reliability_util.h"
#include "test_util.h"

namespace mrac {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using Values = std::vector<double>;

// ---------------------------------------------------------------------------------------------
// The registry, docs/figures.tsv.

struct RunSpec {
  std::string name, cost, needs, command;
  int line = 0;
  bool cheap() const { return cost == "cheap"; }
};

struct Figure {
  std::string id, doc, run, value, tolerance, reason;
  int line = 0;
};

struct Registry {
  std::vector<RunSpec> runs;
  std::vector<Figure> figures;
  std::vector<std::string> errors;  // malformed lines
  const RunSpec* run(const std::string& name) const {
    for (const auto& r : runs)
      if (r.name == name) return &r;
    return nullptr;
  }
};

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, '\t')) out.push_back(cell);
  if (!line.empty() && line.back() == '\t') out.push_back("");
  return out;
}

const std::string kRegistry = "docs/figures.tsv";

Registry load_registry() {
  Registry reg;
  const auto lines = reliability::split_lines(testing::read_text(testing::source_path(kRegistry)));
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& line = lines[i];
    const int n = static_cast<int>(i + 1);
    if (line.empty() || line[0] == '#') continue;
    const auto f = split_tabs(line);
    const std::string where = kRegistry + ":" + std::to_string(n) + ": ";
    if (f[0] == "run" && f.size() == 5) {
      reg.runs.push_back({f[1], f[2], f[3], f[4], n});
    } else if (f[0] == "figure" && (f.size() == 6 || f.size() == 7)) {
      reg.figures.push_back({f[1], f[2], f[3], f[4], f[5], f.size() == 7 ? f[6] : "", n});
    } else {
      reg.errors.push_back(where + "expected `run` with 4 tab-separated fields or `figure` with 5 or 6, got " +
                           std::to_string(f.size() - 1) + " after `" + f[0] + "`: " + line);
    }
  }
  return reg;
}

// ---------------------------------------------------------------------------------------------
// Tags in the docs.

struct Number {
  double value;
  std::string text;  // as printed
  std::size_t begin, end;
};

struct Tag {
  std::string id, doc, line_text;
  int line = 0;
  std::vector<Number> numbers;  // between the previous tag on the line (or its start) and this one
};

const std::regex kTag(R"(<!--\s*figure:\s*([A-Za-z0-9_]+)\s*-->)");

// Numbers in text[from, to): an optional sign (only after a space, '(', '[', '|', ',', '=', '/',
// '*' or the start, so that the dash of "24-38" is not a minus), digits, a fraction, an exponent.
// A number glued to a letter, digit or '_' before it (theta4, x2) is not a number.
std::vector<Number> numbers_in(const std::string& text, std::size_t from, std::size_t to) {
  std::vector<Number> out;
  auto digit = [&](std::size_t k) { return k < to && std::isdigit(static_cast<unsigned char>(text[k])); };
  auto before = [&](std::size_t k) { return k == 0 ? ' ' : text[k - 1]; };
  std::size_t i = from;
  while (i < to) {
    const std::size_t start = i;
    const bool sign = (text[i] == '-' || text[i] == '+') && digit(i + 1) &&
                      std::string(" ([|,=/*").find(before(i)) != std::string::npos;
    if (sign) ++i;
    if (!digit(i)) {
      ++i;
      continue;
    }
    const char b = before(start);
    const bool glued = !sign && (std::isalnum(static_cast<unsigned char>(b)) || b == '_' || b == '.');
    std::size_t k = i;
    while (digit(k)) ++k;
    if (k + 1 < to && text[k] == '.' && digit(k + 1)) {
      ++k;
      while (digit(k)) ++k;
    }
    if (k < to && (text[k] == 'e' || text[k] == 'E')) {
      std::size_t m = k + 1;
      if (m < to && (text[m] == '-' || text[m] == '+')) ++m;
      if (digit(m)) {
        k = m;
        while (digit(k)) ++k;
      }
    }
    if (!glued) {
      const std::string s = text.substr(start, k - start);
      out.push_back({std::stod(s), s, start, k});
    }
    i = k;
  }
  return out;
}

struct DocScan {
  std::vector<Tag> tags;
  std::vector<std::string> errors;
};

std::vector<std::string> doc_files() {
  std::vector<std::string> docs{"README.md"};
  std::vector<std::string> rest;
  for (const auto& e : fs::directory_iterator(testing::source_path("docs")))
    if (e.path().extension() == ".md") rest.push_back("docs/" + e.path().filename().string());
  std::sort(rest.begin(), rest.end());
  docs.insert(docs.end(), rest.begin(), rest.end());
  return docs;
}

DocScan scan_docs() {
  DocScan scan;
  for (const auto& doc : doc_files()) {
    const auto lines = reliability::split_lines(testing::read_text(testing::source_path(doc)));
    bool fenced = false;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const int n = static_cast<int>(i + 1);
      if (lines[i].rfind("```", 0) == 0) fenced = !fenced;
      // Inline code (`...`) is neither a tag nor a figure: blanked, positions kept.
      std::string line = lines[i];
      for (std::size_t open = line.find('`'); open != std::string::npos; open = line.find('`', open)) {
        const std::size_t close = line.find('`', open + 1);
        if (close == std::string::npos) break;
        std::fill(line.begin() + static_cast<long>(open), line.begin() + static_cast<long>(close) + 1, ' ');
        open = close + 1;
      }
      std::size_t previous_end = 0;
      int found = 0;
      for (auto it = std::sregex_iterator(line.begin(), line.end(), kTag); it != std::sregex_iterator(); ++it) {
        ++found;
        const auto begin = static_cast<std::size_t>(it->position(0));
        Tag t{(*it)[1].str(), doc, lines[i], n, numbers_in(line, previous_end, begin)};
        // The figure is the number right before the tag: only spaces, '%', 'x', closing brackets
        // and bold markers may separate them ("0.3 %<!-- -->", "(-4.8 %)<!-- -->", "**2.11**<!-- -->").
        if (!t.numbers.empty()) {
          const std::string gap = line.substr(t.numbers.back().end, begin - t.numbers.back().end);
          if (gap.find_first_not_of(" %x)]*") != std::string::npos)
            scan.errors.push_back(doc + ":" + std::to_string(n) + ": tag " + t.id + " must follow its number directly, "
                                  "but `" + gap + "` separates them");
        }
        if (fenced)
          scan.errors.push_back(doc + ":" + std::to_string(n) + ": tag " + t.id +
                                " is inside a fenced code block, where it would show");
        previous_end = begin + static_cast<std::size_t>(it->length(0));
        scan.tags.push_back(t);
      }
      // Anything that looks like a tag but is not one would be silently ignored: refuse it.
      std::size_t pos = 0;
      int look = 0;
      while ((pos = line.find("figure:", pos)) != std::string::npos) ++look, ++pos;
      if (look != found && line.find("<!--") != std::string::npos)
        scan.errors.push_back(doc + ":" + std::to_string(n) + ": malformed figure tag (expected `<!-- figure: id -->`): " +
                              lines[i]);
    }
  }
  return scan;
}

// ---------------------------------------------------------------------------------------------
// Value expressions: numbers, vectors [a, b, ...] (nested vectors are concatenated), + - * /
// elementwise (a one-element side broadcasts), unary minus, parentheses, and functions:
//   json(file, pointer)    the number, or the numbers of the array, at a JSON pointer; a `*`
//                          component takes every element (/joints/*/max_abs_error)
//   text(file, regex)      the numbers captured by the regex's groups (the whole match if it
//                          has none), every match in order; file "-" is the run's stdout
//   csv(file, column)      a column of a CSV file with a header line
//   interp(x, y, x0)       y at x0, linear in x (x increasing)
//   abs, sqrt              elementwise
//   max, min, sum, mean, norm    of all their arguments' elements (norm: Euclidean)
//   at(v, i)               element i (0-based; negative counts from the end)
//   count(v)               the number of elements
//   zip(a, b, ...)         a0, b0, ..., a1, b1, ...: interleaves equally long vectors
// Files are relative to the folder the run ran in.

struct Node {
  enum Kind { kNumber, kString, kVector, kCall, kBinary, kNegate } kind;
  double number = 0;
  std::string text;  // string literal, function name, or operator
  std::vector<Node> args;
};

class Parser {
 public:
  explicit Parser(std::string s) : s_(std::move(s)) {}
  Node parse() {
    Node n = expr();
    skip();
    if (i_ != s_.size()) fail("unexpected `" + s_.substr(i_) + "`");
    return n;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("in `" + s_ + "` at " + std::to_string(i_) + ": " + what);
  }
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool eat(char c) {
    skip();
    if (i_ < s_.size() && s_[i_] == c) return ++i_, true;
    return false;
  }
  void expect(char c) {
    if (!eat(c)) fail(std::string("expected `") + c + "`");
  }
  Node expr() {
    Node left = term();
    for (;;) {
      if (eat('+')) left = Node{Node::kBinary, 0, "+", {left, term()}};
      else if (eat('-')) left = Node{Node::kBinary, 0, "-", {left, term()}};
      else return left;
    }
  }
  Node term() {
    Node left = unary();
    for (;;) {
      if (eat('*')) left = Node{Node::kBinary, 0, "*", {left, unary()}};
      else if (eat('/')) left = Node{Node::kBinary, 0, "/", {left, unary()}};
      else return left;
    }
  }
  Node unary() {
    if (eat('-')) return Node{Node::kNegate, 0, "", {unary()}};
    return primary();
  }
  Node primary() {
    skip();
    if (i_ >= s_.size()) fail("unexpected end");
    const char c = s_[i_];
    if (eat('(')) {
      Node n = expr();
      expect(')');
      return n;
    }
    if (eat('[')) {
      Node v{Node::kVector, 0, "", {}};
      if (!eat(']')) {
        do v.args.push_back(expr());
        while (eat(','));
        expect(']');
      }
      return v;
    }
    if (c == '"') {
      const auto end = s_.find('"', i_ + 1);
      if (end == std::string::npos) fail("unterminated string");
      Node n{Node::kString, 0, s_.substr(i_ + 1, end - i_ - 1), {}};
      i_ = end + 1;
      return n;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      std::size_t used = 0;
      const double x = std::stod(s_.substr(i_), &used);
      i_ += used;
      return Node{Node::kNumber, x, "", {}};
    }
    if (std::isalpha(static_cast<unsigned char>(c))) {
      std::size_t k = i_;
      while (k < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[k])) || s_[k] == '_')) ++k;
      Node call{Node::kCall, 0, s_.substr(i_, k - i_), {}};
      i_ = k;
      static const std::set<std::string> known{"json", "text", "csv",  "interp", "abs",  "sqrt", "max",
                                               "min",  "sum",  "mean", "norm",   "at",   "count", "zip"};
      if (!known.count(call.text)) fail("unknown function `" + call.text + "`");
      expect('(');
      if (!eat(')')) {
        do call.args.push_back(expr());
        while (eat(','));
        expect(')');
      }
      return call;
    }
    fail(std::string("unexpected `") + c + "`");
  }
  std::string s_;
  std::size_t i_ = 0;
};

struct Context {
  std::string root, stdout_text;
};

class Evaluator {
 public:
  explicit Evaluator(const Context& c) : c_(c) {}
  Values eval(const Node& n) {
    switch (n.kind) {
      case Node::kNumber:
        return {n.number};
      case Node::kString:
        throw std::runtime_error("a string \"" + n.text + "\" where a number is expected");
      case Node::kNegate: {
        Values v = eval(n.args[0]);
        for (auto& x : v) x = -x;
        return v;
      }
      case Node::kVector: {
        Values v;
        for (const auto& a : n.args) {
          const Values part = eval(a);
          v.insert(v.end(), part.begin(), part.end());
        }
        return v;
      }
      case Node::kBinary:
        return binary(n.text[0], eval(n.args[0]), eval(n.args[1]));
      case Node::kCall:
        return call(n);
    }
    return {};
  }

 private:
  static Values binary(char op, const Values& a, const Values& b) {
    if (a.size() != b.size() && a.size() != 1 && b.size() != 1)
      throw std::runtime_error("sizes " + std::to_string(a.size()) + " and " + std::to_string(b.size()) + " for `" +
                               op + "`");
    const std::size_t n = std::max(a.size(), b.size());
    Values r(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = a[a.size() == 1 ? 0 : i], y = b[b.size() == 1 ? 0 : i];
      r[i] = op == '+' ? x + y : op == '-' ? x - y : op == '*' ? x * y : x / y;
    }
    return r;
  }
  std::string string_arg(const Node& call, std::size_t k) const {
    if (k >= call.args.size() || call.args[k].kind != Node::kString)
      throw std::runtime_error(call.text + "(): argument " + std::to_string(k + 1) + " must be a \"string\"");
    return call.args[k].text;
  }
  std::string file_text(const std::string& file) {
    if (file == "-") return c_.stdout_text;
    const std::string path = c_.root + "/" + file;
    if (!fs::exists(path)) throw std::runtime_error("no file " + file + " after the run");
    return testing::read_text(path);
  }
  const Json& json_file(const std::string& file) {
    auto it = json_cache_.find(file);
    if (it == json_cache_.end()) it = json_cache_.emplace(file, Json::parse(file_text(file))).first;
    return it->second;
  }
  static void collect(const Json& node, const std::vector<std::string>& parts, std::size_t k, const std::string& file,
                      const std::string& pointer, Values& out) {
    if (k == parts.size()) {
      if (node.is_number()) out.push_back(node.get<double>());
      else if (node.is_boolean()) out.push_back(node.get<bool>() ? 1 : 0);
      else if (node.is_array())
        for (const auto& e : node) collect(e, parts, k, file, pointer, out);
      else throw std::runtime_error(file + " " + pointer + ": not a number but " + node.dump());
      return;
    }
    const std::string& p = parts[k];
    if (p == "*") {
      if (!node.is_array() && !node.is_object()) throw std::runtime_error(file + " " + pointer + ": `*` on a non-array");
      for (const auto& e : node) collect(e, parts, k + 1, file, pointer, out);
    } else if (node.is_array()) {
      const std::size_t idx = std::stoul(p);
      if (idx >= node.size()) throw std::runtime_error(file + " " + pointer + ": index " + p + " out of range");
      collect(node[idx], parts, k + 1, file, pointer, out);
    } else if (node.is_object() && node.contains(p)) {
      collect(node[p], parts, k + 1, file, pointer, out);
    } else {
      throw std::runtime_error(file + " " + pointer + ": no `" + p + "`");
    }
  }
  Values csv_column(const std::string& file, const std::string& column) {
    const auto lines = reliability::split_lines(file_text(file));
    if (lines.empty()) throw std::runtime_error(file + ": empty");
    const auto header = split_on(lines[0], ',');
    const auto at = std::find(header.begin(), header.end(), column);
    if (at == header.end()) throw std::runtime_error(file + ": no column " + column);
    const auto idx = static_cast<std::size_t>(at - header.begin());
    Values v;
    for (std::size_t i = 1; i < lines.size(); ++i) {
      if (lines[i].empty()) continue;
      const auto cells = split_on(lines[i], ',');
      v.push_back(std::stod(cells.at(idx)));
    }
    return v;
  }
  static std::vector<std::string> split_on(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string cell;
    std::istringstream in(s);
    while (std::getline(in, cell, sep)) out.push_back(cell);
    return out;
  }
  Values all(const Node& n) {
    Values v;
    for (const auto& a : n.args) {
      const Values part = eval(a);
      v.insert(v.end(), part.begin(), part.end());
    }
    if (v.empty()) throw std::runtime_error(n.text + "() of nothing");
    return v;
  }
  Values call(const Node& n) {
    const std::string& f = n.text;
    if (f == "json") {
      const std::string file = string_arg(n, 0), pointer = string_arg(n, 1);
      std::vector<std::string> parts;
      if (pointer.empty() || pointer[0] != '/') throw std::runtime_error("json(): the pointer must start with /");
      for (const auto& p : split_on(pointer.substr(1), '/')) parts.push_back(p);
      Values out;
      collect(json_file(file), parts, 0, file, pointer, out);
      if (out.empty()) throw std::runtime_error(file + " " + pointer + ": no numbers");
      return out;
    }
    if (f == "text") {
      const std::string file = string_arg(n, 0), pattern = string_arg(n, 1);
      const std::string text = file_text(file);
      const std::regex re(pattern);
      Values out;
      for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
        if (it->size() == 1) out.push_back(std::stod(it->str()));
        for (std::size_t g = 1; g < it->size(); ++g)
          if ((*it)[g].matched) out.push_back(std::stod((*it)[g].str()));
      }
      if (out.empty()) throw std::runtime_error((file == "-" ? std::string("stdout") : file) + ": no match for /" +
                                                pattern + "/");
      return out;
    }
    if (f == "csv") return csv_column(string_arg(n, 0), string_arg(n, 1));
    if (f == "interp") {
      if (n.args.size() != 3) throw std::runtime_error("interp(x, y, x0)");
      const Values x = eval(n.args[0]), y = eval(n.args[1]), x0 = eval(n.args[2]);
      if (x.size() != y.size() || x.size() < 2) throw std::runtime_error("interp(): x and y differ in size");
      Values out;
      for (double t : x0) {
        auto hi = std::lower_bound(x.begin(), x.end(), t);
        if (hi == x.end() || (hi == x.begin() && *hi != t)) throw std::runtime_error("interp(): outside the range");
        const auto k = static_cast<std::size_t>(hi - x.begin());
        if (x[k] == t) out.push_back(y[k]);
        else out.push_back(y[k - 1] + (y[k] - y[k - 1]) * (t - x[k - 1]) / (x[k] - x[k - 1]));
      }
      return out;
    }
    if (f == "abs" || f == "sqrt") {
      Values v = all(n);
      for (auto& x : v) x = f == "abs" ? std::abs(x) : std::sqrt(x);
      return v;
    }
    if (f == "max") { const Values v = all(n); return {*std::max_element(v.begin(), v.end())}; }
    if (f == "min") { const Values v = all(n); return {*std::min_element(v.begin(), v.end())}; }
    if (f == "sum" || f == "mean" || f == "norm") {
      const Values v = all(n);
      double s = 0;
      for (double x : v) s += f == "norm" ? x * x : x;
      return {f == "sum" ? s : f == "mean" ? s / static_cast<double>(v.size()) : std::sqrt(s)};
    }
    if (f == "zip") {
      std::vector<Values> parts;
      for (const auto& a : n.args) parts.push_back(eval(a));
      Values out;
      for (std::size_t i = 0; !parts.empty() && i < parts[0].size(); ++i)
        for (const auto& p : parts) {
          if (p.size() != parts[0].size()) throw std::runtime_error("zip(): vectors of different sizes");
          out.push_back(p[i]);
        }
      return out;
    }
    if (f == "count") return {static_cast<double>(eval(n.args.at(0)).size())};
    if (f == "at") {
      if (n.args.size() != 2) throw std::runtime_error("at(v, i)");
      const Values v = eval(n.args[0]);
      const Values i = eval(n.args[1]);
      const long k = std::lround(i.at(0)), m = static_cast<long>(v.size());
      const long idx = k < 0 ? m + k : k;
      if (idx < 0 || idx >= m) throw std::runtime_error("at(): index " + std::to_string(k) + " of " + std::to_string(m));
      return {v[static_cast<std::size_t>(idx)]};
    }
    throw std::runtime_error("unknown function " + f);
  }
  const Context& c_;
  std::map<std::string, Json> json_cache_;
};

// ---------------------------------------------------------------------------------------------
// Tolerances.
//   printed   the command's value rounds to the figure as printed: within half a unit of its
//             last digit (4.3e-4: 0.05e-4); for deterministic computations
//   rel:X     |value / figure - 1| <= X
//   abs:X     |value - figure| <= X
//   upper     value <= figure (the text states a bound: "under", "below", "within")
//   lower     value >= figure
// Every tolerance but `printed` needs its reason in the row's last column.

double half_unit(const std::string& printed) {
  std::string mantissa = printed;
  int exponent = 0;
  if (const auto e = printed.find_first_of("eE"); e != std::string::npos) {
    mantissa = printed.substr(0, e);
    exponent = std::stoi(printed.substr(e + 1));
  }
  int decimals = 0;
  if (const auto dot = mantissa.find('.'); dot != std::string::npos)
    decimals = static_cast<int>(mantissa.size() - dot - 1);
  return 0.5 * std::pow(10.0, exponent - decimals);
}

bool valid_tolerance(const std::string& t) {
  static const std::regex re(R"((printed|upper|lower|(rel|abs):[0-9.]+(e-?[0-9]+)?))");
  return std::regex_match(t, re);
}

// Empty when the figure holds, else what is wrong.
std::string check_one(const std::string& tolerance, double value, const Number& doc) {
  std::ostringstream os;
  os.precision(6);
  const double d = doc.value;
  bool ok = false;
  if (tolerance == "printed") {
    const double h = half_unit(doc.text);
    ok = std::abs(value - d) <= h * (1 + 1e-9) + 1e-12 * std::abs(d);
    os << "within +-" << h << " (half a unit of the last printed digit)";
  } else if (tolerance == "upper") {
    ok = value <= d;
    os << "at most the figure";
  } else if (tolerance == "lower") {
    ok = value >= d;
    os << "at least the figure";
  } else {
    const double x = std::stod(tolerance.substr(4));
    if (tolerance.rfind("rel:", 0) == 0) ok = std::abs(value / d - 1) <= x, os << "within " << x << " relative";
    else ok = std::abs(value - d) <= x, os << "within +-" << x;
  }
  if (ok) return "";
  std::ostringstream msg;
  msg.precision(8);
  msg << "the doc says " << doc.text << ", the command gives " << value << " (" << tolerance << ": " << os.str() << ")";
  return msg.str();
}

// ---------------------------------------------------------------------------------------------
// Running a run.

std::string arm_data_dir() {
  if (const char* env = std::getenv("MRAC_DOUBLE_PENDULUM_DIR"); env && *env) return fs::absolute(env).string();
  return fs::weakly_canonical(testing::source_path("../shared/data/double_pendulum")).string();
}

bool have_arm_data() { return fs::exists(fs::path(arm_data_dir()) / "trajectory_02.csv"); }

// MRAC_FIGURES_VERBOSE=1 prints every figure beside its command's value.
bool verbose() {
  const char* env = std::getenv("MRAC_FIGURES_VERBOSE");
  return env && *env && std::string(env) != "0";
}

bool run_expensive() {
  const char* env = std::getenv("MRAC_FIGURES");
  return env && std::string(env) == "all";
}

// The folder, laid out like the repository root, in which every run of this process runs (so
// that a figure may combine the outputs of several runs, and a run shared by several figures runs
// once). Removed at the end of the process when every test passed.
std::string root_path;

const std::string& root() {
  if (root_path.empty()) {
    const std::string r = testing::temp_dir("figures");
    fs::create_directory_symlink(testing::source_path("data"), r + "/data");
    fs::create_directory_symlink(testing::source_path("scripts"), r + "/scripts");
    fs::create_directory_symlink(testing::source_path("tests"), r + "/tests");
    fs::create_directories(r + "/build/release/tests");
    fs::create_symlink(reliability::mrac_binary(), r + "/build/release/mrac");
    fs::create_symlink(fs::read_symlink("/proc/self/exe"), r + "/build/release/tests/mrac_tests");
    fs::create_directories(r + "/runs");
    fs::create_directories(r + "/.stub");
    testing::write_text(r + "/.stub/gnuplot", "#!/bin/sh\ncat >/dev/null 2>&1\nexit 0\n");
    fs::permissions(r + "/.stub/gnuplot", fs::perms::owner_all);
    root_path = r;
  }
  return root_path;
}

struct RemoveRootWhenAllPassed : ::testing::Environment {
  void TearDown() override {
    std::error_code ignored;
    if (!root_path.empty() && ::testing::UnitTest::GetInstance()->Passed()) fs::remove_all(root_path, ignored);
  }
};
[[maybe_unused]] ::testing::Environment* const kRemoveRoot =
    ::testing::AddGlobalTestEnvironment(new RemoveRootWhenAllPassed);

struct RunResult {
  int status = -1;
  std::string out, err;
};

// Runs a run's command once per process; later calls return the first result.
const RunResult& ensure_run(const RunSpec& run) {
  static std::map<std::string, RunResult> done;
  if (auto it = done.find(run.name); it != done.end()) return it->second;
  const std::string env = "PATH=" + reliability::shell_quote(root() + "/.stub") + ":\"$PATH\"; export PATH; " +
                          "unset MRAC_RUNS; MRAC_DOUBLE_PENDULUM_DIR=" + reliability::shell_quote(arm_data_dir()) +
                          "; export MRAC_DOUBLE_PENDULUM_DIR; ";
  const auto r = reliability::run_shell(env + "set -e; " + run.command, root());
  return done[run.name] = RunResult{r.status, r.out, r.err};
}

// Why a run cannot run here ("" if it can).
std::string cannot_run(const RunSpec& run) {
  if (!run.cheap() && !run_expensive())
    return "run " + run.name + " is expensive (" + run.cost + "): rerun with `bash scripts/figures.sh " + run.name + "`";
  if (run.needs == "double_pendulum" && !have_arm_data())
    return "run " + run.name + " needs the double-pendulum logs, not found in " + arm_data_dir() +
           " (set MRAC_DOUBLE_PENDULUM_DIR to the folder holding trajectory_01/02/12/13.csv)";
  return "";
}

std::vector<std::string> split_runs(const std::string& field) {
  std::vector<std::string> out;
  std::string name;
  std::istringstream in(field);
  while (std::getline(in, name, '+')) out.push_back(name);
  return out;
}

// ---------------------------------------------------------------------------------------------
// The tests.

const Registry& registry() {
  static const Registry reg = load_registry();
  return reg;
}

// The machinery itself: what counts as the number before a tag, and what each tolerance admits.
TEST(DocsFigures, NumbersAndTolerances) {
  auto texts = [](const std::string& line) {
    std::vector<std::string> out;
    for (const auto& n : numbers_in(line, 0, line.size())) out.push_back(n.text);
    return out;
  };
  using V = std::vector<std::string>;
  EXPECT_EQ(texts("| 0.3045 / 0.5196 (-4.8 % / +3.9 %)"), (V{"0.3045", "0.5196", "-4.8", "+3.9"}));
  EXPECT_EQ(texts("off by 24-38 %, 1.8-7.2 %"), (V{"24", "38", "1.8", "7.2"}));  // dashes of ranges
  EXPECT_EQ(texts("theta4, theta5 are 7.4 and trajectory_02's 10^5"), (V{"7.4", "10", "5"}));
  EXPECT_EQ(texts("within 4.3e-4 relative, **-2.4 / -1.7 %**"), (V{"4.3e-4", "-2.4", "-1.7"}));
  // The segment after a tag starts at the tag's end: "-38" there is the end of a range.
  const std::string line = "24<!-- figure: a -->-38";
  EXPECT_EQ(numbers_in(line, line.find("-->") + 3, line.size()).front().text, "38");

  EXPECT_DOUBLE_EQ(half_unit("4.3e-4"), 0.5e-5);
  EXPECT_DOUBLE_EQ(half_unit("2.50"), 0.005);
  EXPECT_DOUBLE_EQ(half_unit("160"), 0.5);
  const auto number = [](const std::string& t) { return Number{std::stod(t), t, 0, t.size()}; };
  EXPECT_EQ(check_one("printed", 0.30453, number("0.3045")), "");
  EXPECT_NE(check_one("printed", 0.30456, number("0.3045")), "");
  EXPECT_EQ(check_one("printed", 0.000433, number("4.3e-4")), "");
  EXPECT_NE(check_one("printed", 0.000433, number("2e-4")), "");
  EXPECT_EQ(check_one("upper", 0.0261, number("0.03")), "");
  EXPECT_NE(check_one("upper", 0.1009, number("0.1")), "");
  EXPECT_EQ(check_one("lower", 1.2, number("1")), "");
  EXPECT_EQ(check_one("rel:0.1", 1.09, number("1")), "");
  EXPECT_NE(check_one("abs:0.1", 1.2, number("1")), "");
  for (const char* t : {"printed", "upper", "lower", "rel:0.05", "abs:1e-15"}) EXPECT_TRUE(valid_tolerance(t)) << t;
  for (const char* t : {"", "print", "rel:", "rel:x", "abs 0.1"}) EXPECT_FALSE(valid_tolerance(t)) << t;

  // Expressions.
  const Context context{testing::source_path("."), "Base parameters: 48 of 77\n"};
  Evaluator ev(context);
  auto eval = [&](const std::string& e) { return ev.eval(Parser(e).parse()); };
  EXPECT_EQ(eval("100 * ([1, 2] / [4, 8] - 0.25)"), (Values{0, 0}));
  EXPECT_EQ(eval("[max(1, [3, 2]), min([4, 5]), at([1, 2, 3], -1), count([1, 2]), sum(zip([1, 2], [3, 4]))]"),
            (Values{3, 4, 3, 2, 10}));
  EXPECT_EQ(eval("zip([1, 2], [3, 4])"), (Values{1, 3, 2, 4}));
  EXPECT_EQ(eval("text(\"-\", \"([0-9]+) of ([0-9]+)\")"), (Values{48, 77}));
  EXPECT_EQ(eval("interp([0, 1, 2], [0, 10, 30], [0.5, 2])"), (Values{5, 30}));
  EXPECT_EQ(eval("json(\"data/paper/mrac.json\", \"/scenario/reference/amplitude\")"), (Values{1}));
  EXPECT_EQ(eval("count(json(\"data/paper/tune.json\", \"/tune/variables/*/lower\"))"), (Values{9}));
  EXPECT_THROW(eval("[1, 2] + [1, 2, 3]"), std::runtime_error);
  EXPECT_THROW(Parser("frobnicate(1)").parse(), std::runtime_error);
  EXPECT_THROW(eval("json(\"data/paper/mrac.json\", \"/no/such\")"), std::runtime_error);
}

TEST(DocsFigures, RegistryIsWellFormed) {
  const Registry& reg = registry();
  for (const auto& e : reg.errors) ADD_FAILURE() << e;
  EXPECT_GT(reg.runs.size(), 0u);
  std::set<std::string> run_names, used;
  for (const auto& r : reg.runs) {
    const std::string where = kRegistry + ":" + std::to_string(r.line) + ": run " + r.name + ": ";
    EXPECT_TRUE(std::regex_match(r.name, std::regex("[a-z0-9_]+"))) << where << "name must be [a-z0-9_]+";
    EXPECT_TRUE(run_names.insert(r.name).second) << where << "defined twice";
    EXPECT_TRUE(r.needs == "-" || r.needs == "double_pendulum") << where << "needs must be - or double_pendulum";
    EXPECT_FALSE(r.command.empty()) << where << "no command";
    if (!r.cheap()) {
      EXPECT_EQ(r.cost.rfind("script:", 0), 0u) << where << "cost must be cheap or script:<name>";
      const std::string script = "scripts/" + r.cost.substr(7);
      EXPECT_TRUE(fs::exists(testing::source_path(script))) << where << script << " does not exist";
    }
  }
  std::set<std::string> ids;
  for (const auto& f : reg.figures) {
    const std::string where = kRegistry + ":" + std::to_string(f.line) + ": figure " + f.id + ": ";
    EXPECT_TRUE(ids.insert(f.id).second) << where << "id used twice";
    for (const auto& name : split_runs(f.run)) {
      EXPECT_TRUE(reg.run(name)) << where << "no run named " << name;
      used.insert(name);
    }
    EXPECT_TRUE(fs::exists(testing::source_path(f.doc))) << where << "no doc " << f.doc;
    EXPECT_TRUE(valid_tolerance(f.tolerance)) << where << "tolerance `" << f.tolerance
                                              << "`: printed, upper, lower, rel:X or abs:X";
    if (f.tolerance != "printed") {
      EXPECT_FALSE(f.reason.empty()) << where << "tolerance " << f.tolerance << " needs a reason";
    }
    try {
      Parser(f.value).parse();
    } catch (const std::exception& e) {
      ADD_FAILURE() << where << e.what();
    }
  }
  for (const auto& r : reg.runs) EXPECT_TRUE(used.count(r.name)) << "run " << r.name << " yields no figure";
}

TEST(DocsFigures, EveryTagHasARowAndEveryRowItsTag) {
  const Registry& reg = registry();
  const DocScan scan = scan_docs();
  for (const auto& e : scan.errors) ADD_FAILURE() << e;
  std::map<std::string, std::vector<const Tag*>> tags;
  for (const auto& t : scan.tags) tags[t.id].push_back(&t);
  std::map<std::string, const Figure*> rows;
  for (const auto& f : reg.figures) rows[f.id] = &f;
  for (const auto& [id, where] : tags) {
    const Tag& t = *where.front();
    if (!rows.count(id)) {
      ADD_FAILURE() << t.doc << ":" << t.line << ": tag " << id << " has no row in " << kRegistry;
      continue;
    }
    EXPECT_EQ(where.size(), 1u) << "tag " << id << " appears " << where.size() << " times (" << t.doc << ":" << t.line
                                << " and " << where.back()->doc << ":" << where.back()->line << ")";
    EXPECT_EQ(t.doc, rows[id]->doc) << t.doc << ":" << t.line << ": tag " << id << " is registered for " << rows[id]->doc;
    EXPECT_FALSE(t.numbers.empty()) << t.doc << ":" << t.line << ": no number before tag " << id << ":\n" << t.line_text;
  }
  for (const auto& f : reg.figures)
    EXPECT_TRUE(tags.count(f.id)) << kRegistry << ":" << f.line << ": figure " << f.id << " has no tag in " << f.doc
                                  << " (write `<!-- figure: " << f.id << " -->` right after the number)";
}

class DocsFiguresRun : public ::testing::TestWithParam<std::string> {};

TEST_P(DocsFiguresRun, QuotedFiguresHold) {
  const Registry& reg = registry();
  const RunSpec* run = reg.run(GetParam());
  ASSERT_TRUE(run);
  if (const std::string why = cannot_run(*run); !why.empty()) GTEST_SKIP() << why;
  std::map<std::string, const Tag*> tags;
  const DocScan scan = scan_docs();
  for (const auto& t : scan.tags) tags[t.id] = &t;

  const RunResult& result = ensure_run(*run);
  ASSERT_EQ(result.status, 0) << kRegistry << ":" << run->line << ": run " << run->name << " failed:\n  " << run->command
                              << "\n--- stdout:\n" << result.out << "--- stderr:\n" << result.err;
  const Context context{root(), result.out};
  Evaluator evaluator(context);
  int checked = 0, skipped = 0;
  for (const auto& f : reg.figures) {
    // A figure is checked with the last run it names; the ones before it run first.
    const auto runs = split_runs(f.run);
    if (runs.empty() || runs.back() != run->name) continue;
    const std::string where = f.doc + ":" + (tags.count(f.id) ? std::to_string(tags[f.id]->line) : "?") + ": figure " +
                              f.id + " (" + kRegistry + ":" + std::to_string(f.line) + ")";
    if (!tags.count(f.id)) {
      ADD_FAILURE() << where << ": no tag in the doc";
      continue;
    }
    bool ready = true;
    for (std::size_t k = 0; k + 1 < runs.size() && ready; ++k) {
      const RunSpec* before = reg.run(runs[k]);
      if (!before) {
        ADD_FAILURE() << where << ": no run " << runs[k];
        ready = false;
      } else if (const std::string why = cannot_run(*before); !why.empty()) {
        std::cout << "  " << f.id << " not checked: " << why << "\n";
        ++skipped;
        ready = false;
      } else if (const RunResult& r = ensure_run(*before); r.status != 0) {
        ADD_FAILURE() << where << ": run " << before->name << " failed:\n  " << before->command << "\n--- stderr:\n"
                      << r.err;
        ready = false;
      }
    }
    if (!ready) continue;
    const Tag& tag = *tags[f.id];
    Values values;
    try {
      values = evaluator.eval(Parser(f.value).parse());
    } catch (const std::exception& e) {
      ADD_FAILURE() << where << ": " << e.what() << "\n  value: " << f.value;
      continue;
    }
    if (values.size() > tag.numbers.size()) {
      ADD_FAILURE() << where << ": the value has " << values.size() << " numbers, the doc only " << tag.numbers.size()
                    << " before the tag:\n  " << tag.line_text;
      continue;
    }
    // The k numbers right before the tag, in order.
    const std::size_t offset = tag.numbers.size() - values.size();
    if (verbose()) {
      std::cout << "  " << f.id << " (" << f.doc << ":" << tag.line << "):";
      for (std::size_t k = 0; k < values.size(); ++k)
        std::cout << " " << tag.numbers[offset + k].text << " <- " << values[k] << ";";
      std::cout << "\n";
    }
    for (std::size_t k = 0; k < values.size(); ++k) {
      const std::string problem = check_one(f.tolerance, values[k], tag.numbers[offset + k]);
      EXPECT_TRUE(problem.empty()) << where << (values.size() > 1 ? ", number " + std::to_string(k + 1) + " of " +
                                                                        std::to_string(values.size())
                                                                  : std::string())
                                   << ": " << problem << "\n  line: " << tag.line_text << "\n  value: " << f.value
                                   << "\n  run: " << run->command << (f.reason.empty() ? "" : "\n  reason: " + f.reason);
      ++checked;
    }
  }
  EXPECT_GT(checked + skipped, 0) << "run " << run->name << " checked no figure";
}

std::vector<std::string> run_names() {
  std::vector<std::string> names;
  for (const auto& r : load_registry().runs) names.push_back(r.name);
  if (names.empty()) names.push_back("none");
  return names;
}

INSTANTIATE_TEST_SUITE_P(Docs, DocsFiguresRun, ::testing::ValuesIn(run_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace mrac
