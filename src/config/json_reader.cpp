#include "config/json_reader.h"

#include <cstdlib>
#include <filesystem>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "common/error.h"

namespace mrac::config {

namespace {

std::string line_column(const std::string& text, std::size_t byte) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return std::to_string(line) + ":" + std::to_string(column);
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t above = row[j];
      const bool same = std::tolower(a[i - 1]) == std::tolower(b[j - 1]);
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

namespace {

// nlohmann keeps the last of two equal keys in an object; JSON (RFC 8259) leaves it undefined,
// and a design with "gamma" twice is a mistake, not a choice. Scans a text that parsed: a string
// in an object where a key is expected is a key. Keys are compared as written (escapes not
// decoded).
void refuse_duplicate_keys(const std::string& text, const std::string& source) {
  struct Frame {
    bool object = false, expecting_key = false;
    std::set<std::string> keys;
  };
  std::vector<Frame> stack;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      const std::size_t start = i;
      for (++i; i < text.size() && text[i] != '"'; ++i)
        if (text[i] == '\\') ++i;
      if (!stack.empty() && stack.back().object && stack.back().expecting_key) {
        const std::string key = text.substr(start + 1, i - start - 1);
        if (!stack.back().keys.insert(key).second)
          fail(source + ":" + line_column(text, start),
               "duplicate key \"" + key + "\" in one object (only one value can hold; remove the other)");
        stack.back().expecting_key = false;
      }
    } else if (c == '{') {
      stack.push_back({true, true, {}});
    } else if (c == '[') {
      stack.push_back({false, false, {}});
    } else if (c == '}' || c == ']') {
      if (!stack.empty()) stack.pop_back();
    } else if (c == ',' && !stack.empty() && stack.back().object) {
      stack.back().expecting_key = true;
    }
  }
}

}  // namespace

Json parse_json_text(const std::string& text, const std::string& source) {
  // Documents are copied and destroyed recursively: refuse absurd nesting up front, so a
  // hostile file cannot overflow the stack. Brackets inside strings do not count.
  constexpr int kMaxDepth = 100;
  int depth = 0;
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxDepth)
        fail(source + ":" + line_column(text, i), "nesting deeper than " + std::to_string(kMaxDepth) + " levels");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  try {
    Json document = Json::parse(text);
    refuse_duplicate_keys(text, source);
    return document;
  } catch (const Json::parse_error& error) {
    std::string what = error.what();
    // nlohmann's text is "[json.exception.parse_error.101] parse error at line 1, column 2: ..."
    const auto colon = what.find(": ", what.find("parse error"));
    const std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
    const std::size_t byte = error.byte == 0 ? 0 : error.byte - 1;
    fail(source + ":" + line_column(text, byte), "invalid JSON: " + detail);
  } catch (const Json::exception& error) {
    // e.g. out_of_range.406 "number overflow parsing '1e999'": not a finite double. nlohmann
    // gives no position for it: locate the quoted token in the text.
    std::string what = error.what();
    const auto bracket = what.find("] ");
    const std::string detail = bracket == std::string::npos ? what : what.substr(bracket + 2);
    std::string where = source;
    const auto open = detail.find('\''), close = detail.rfind('\'');
    if (open != std::string::npos && close > open + 1) {
      const auto at = text.find(detail.substr(open + 1, close - open - 1));
      if (at != std::string::npos) where += ":" + line_column(text, at);
    }
    fail(where, "invalid JSON: " + detail + " (not representable as a finite double)");
  }
}

Json read_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_json_text(buffer.str(), path);
}

std::string Node::type_name() const {
  const Json& j = *value_;
  if (j.is_number()) return "number";
  return j.type_name();
}

double Node::number() const {
  if (!value_->is_number()) {
    std::string shown = value_->is_string() ? " \"" + value_->get<std::string>() + "\"" : "";
    fail(path_, "must be a number (got " + type_name() + shown + ")");
  }
  const double x = value_->get<double>();
  require(std::isfinite(x), path_, "must be a finite number (got " + format_number(x) + ")");
  return x;
}

int Node::integer() const {
  const double x = number();
  require(x == std::floor(x), path_, "must be a whole number (got " + format_number(x) + ")");
  require(std::abs(x) < 1e9, path_, "must be a whole number below 1e9 in magnitude (got " + format_number(x) + ")");
  return static_cast<int>(x);
}

// A negative seed would wrap to a huge unsigned one; [0, 1e9) is also what every reader of an
// effective design stores exactly.
unsigned long long Node::seed() const {
  const double x = number();
  require(x == std::floor(x) && x >= 0 && x < 1e9, path_,
          "must be a whole number in [0, 1e9) (got " + format_number(x) + ")");
  return static_cast<unsigned long long>(x);
}

bool Node::boolean() const {
  require(value_->is_boolean(), path_, "must be true or false (got " + type_name() + ")");
  return value_->get<bool>();
}

std::string Node::string() const {
  require(value_->is_string(), path_, "must be a string (got " + type_name() + ")");
  return value_->get<std::string>();
}

std::vector<Node> Node::elements() const {
  require(value_->is_array(), path_, "must be an array (got " + type_name() + ")");
  std::vector<Node> out;
  out.reserve(value_->size());
  for (std::size_t i = 0; i < value_->size(); ++i) out.push_back(element(i));
  return out;
}

Node Node::element(std::size_t i) const {
  return Node((*value_)[i], path_ + "[" + std::to_string(i) + "]", twin_ ? &(*twin_)[i] : nullptr);
}

Eigen::VectorXd Node::vector() const {
  const auto items = elements();
  require(!items.empty(), path_, "must be a non-empty array of numbers");
  Eigen::VectorXd out(static_cast<Eigen::Index>(items.size()));
  for (std::size_t i = 0; i < items.size(); ++i) out[static_cast<Eigen::Index>(i)] = items[i].number();
  return out;
}

Eigen::VectorXd Node::vector(int n) const {
  require(value_->is_array(), path_,
          "must be an array of " + std::to_string(n) + " numbers (got " + type_name() + ")");
  require(static_cast<int>(value_->size()) == n, path_,
          "must have " + std::to_string(n) + " elements, one per " + (n == 1 ? "entry" : "entry") +
              " (got " + std::to_string(value_->size()) + ")");
  return vector();
}

Eigen::VectorXd Node::vector_or_scalar(int n) const {
  if (value_->is_number()) return Eigen::VectorXd::Constant(n, number());
  require(value_->is_array(), path_,
          "must be a number or an array of " + std::to_string(n) + " numbers (got " + type_name() + ")");
  return vector(n);
}

ObjectReader::ObjectReader(const Node& node) : node_(node) {
  require(node.json().is_object(), node.path().empty() ? "(document)" : node.path(),
          "must be a JSON object (got " + node.type_name() + ")");
}

std::string ObjectReader::child_path(const std::string& key) const {
  return node_.path().empty() ? key : node_.path() + "." + key;
}

bool ObjectReader::has(const std::string& key) {
  known_.push_back(key);
  return node_.json().contains(key);
}

Node ObjectReader::at(const std::string& key) {
  if (!has(key)) {
    // A mistyped required key: name the unknown key first, as finish() would.
    for (auto it = node_.json().begin(); it != node_.json().end(); ++it)
      if (std::find(known_.begin(), known_.end(), it.key()) == known_.end() && nearest(it.key(), {key}) == key)
        fail(child_path(it.key()), "unknown key (did you mean \"" + key + "\"?); \"" + key + "\" is required here");
    fail(child_path(key), "is required but missing");
  }
  return Node(node_.json().at(key), child_path(key), node_.twin() ? &(*node_.twin())[key] : nullptr);
}

std::optional<Node> ObjectReader::find(const std::string& key) {
  if (!has(key)) return std::nullopt;
  return Node(node_.json().at(key), child_path(key), node_.twin() ? &(*node_.twin())[key] : nullptr);
}

double ObjectReader::number(const std::string& key, double fallback) {
  auto node = find(key);
  if (node) return node->number();
  record(key, fallback);
  return fallback;
}

void ObjectReader::record(const std::string& key, const Json& value) {
  if (node_.twin() && !node_.json().contains(key)) (*node_.twin())[key] = value;
}

double ObjectReader::number(const std::string& key) { return at(key).number(); }

std::string ObjectReader::string(const std::string& key, const std::string& fallback) {
  auto node = find(key);
  if (node) return node->string();
  record(key, fallback);
  return fallback;
}

std::string ObjectReader::string(const std::string& key) { return at(key).string(); }

void ObjectReader::allow(std::initializer_list<const char*> keys) {
  for (const char* key : keys) known_.emplace_back(key);
}

void ObjectReader::finish() const {
  for (auto it = node_.json().begin(); it != node_.json().end(); ++it) {
    if (std::find(known_.begin(), known_.end(), it.key()) != known_.end()) continue;
    std::vector<std::string> sorted = known_;
    std::sort(sorted.begin(), sorted.end());
    sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
    const std::string guess = nearest(it.key(), sorted);
    std::string rule = "unknown key";
    if (!guess.empty()) rule += " (did you mean \"" + guess + "\"?)";
    std::string list;
    for (const auto& k : sorted) list += (list.empty() ? "" : ", ") + k;
    rule += "; valid keys here: " + list;
    fail(child_path(it.key()), rule);
  }
}

Json to_json(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

double positive(const Node& node) {
  const double x = node.number();
  require(x > 0, node.path(), "must be > 0 (got " + format_number(x) + ")");
  return x;
}

double non_negative(const Node& node) {
  const double x = node.number();
  require(x >= 0, node.path(), "must be >= 0 (got " + format_number(x) + ")");
  return x;
}

void require(bool cond, const std::string& path, const std::string& rule) {
  if (!cond) fail(path, rule);
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& candidate : candidates) {
    const std::size_t d = edit_distance(word, candidate);
    if (d < best_distance) {
      best_distance = d;
      best = candidate;
    }
  }
  return best;
}

std::string expand_environment(const std::string& text, const std::string& json_path) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    const auto start = text.find("${", i);
    if (start == std::string::npos) {
      out += text.substr(i);
      break;
    }
    out += text.substr(i, start - i);
    const auto end = text.find('}', start);
    require(end != std::string::npos, json_path, "unterminated \"${\" in \"" + text + "\"");
    const std::string inner = text.substr(start + 2, end - start - 2);
    const auto dash = inner.find(":-");
    const std::string name = inner.substr(0, dash);
    require(!name.empty(), json_path, "empty variable name in \"" + text + "\"");
    const char* value = std::getenv(name.c_str());
    if (value && *value) {
      // A relative value is taken relative to the current directory, not the design file.
      std::string v = value;
      if (start == 0 && std::filesystem::path(v).is_relative()) v = std::filesystem::absolute(v).string();
      out += v;
    } else {
      require(dash != std::string::npos, json_path,
              "environment variable " + name + " is not set (and \"${" + name + ":-default}\" gives no default)");
      out += inner.substr(dash + 2);
    }
    i = end + 1;
  }
  return out;
}

std::string resolve_path(const std::string& given, const std::string& json_path, const std::string& directory) {
  require(!given.empty(), json_path, "must be a non-empty file name");
  const std::filesystem::path p(expand_environment(given, json_path));
  if (p.is_absolute()) return p.lexically_normal().string();
  return (std::filesystem::path(directory) / p).lexically_normal().string();
}

}  // namespace mrac::config
