// Strict reading of JSON documents: every value is read through a path, so that a wrong type,
// a missing value, a non-finite number or an unknown key is reported as "<path>: <rule>".
// Internal to the config stage (nlohmann-json stays out of the public design header).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace mrac::config {

using Json = nlohmann::json;

// Parses text as JSON; a syntax error is reported as "<source>:<line>:<column>: <rule>".
Json parse_json_text(const std::string& text, const std::string& source);
// Reads and parses a file; a missing or unreadable file is an InputError naming it.
Json read_json_file(const std::string& path);

// One JSON value and the path that led to it ("controller.observer.L1[0]").
class Node {
 public:
  // twin, when given, is the same value in a copy of the document into which readers write
  // the defaults they apply: the "effective" design.
  Node(const Json& value, std::string path, Json* twin = nullptr)
      : value_(&value), path_(std::move(path)), twin_(twin) {}
  const Json& json() const { return *value_; }
  Json* twin() const { return twin_; }
  const std::string& path() const { return path_; }
  std::string type_name() const;

  double number() const;                       // a finite JSON number
  int integer() const;                         // a whole number, |x| < 1e9
  unsigned long long seed() const;             // a random generator's seed: whole, in [0, 1e9)
  bool boolean() const;
  std::string string() const;
  std::vector<Node> elements() const;          // an array (any length)
  Eigen::VectorXd vector() const;              // a non-empty array of finite numbers
  Eigen::VectorXd vector(int n) const;         // exactly n finite numbers
  Eigen::VectorXd vector_or_scalar(int n) const;  // n numbers, or one number for all n
  Node element(std::size_t i) const;

 private:
  const Json* value_;
  std::string path_;
  Json* twin_ = nullptr;
};

// Reads the members of one object. Keys asked for (or declared with allow) are known;
// finish() refuses any other key, suggesting the nearest known one.
class ObjectReader {
 public:
  explicit ObjectReader(const Node& node);
  ~ObjectReader() = default;
  ObjectReader(const ObjectReader&) = delete;
  ObjectReader& operator=(const ObjectReader&) = delete;

  const std::string& path() const { return node_.path(); }
  std::string child_path(const std::string& key) const;
  bool has(const std::string& key);
  Node at(const std::string& key);                  // required member
  std::optional<Node> find(const std::string& key);  // optional member
  double number(const std::string& key, double fallback);  // records the fallback in the twin
  // Records a value this reader derived (e.g. a default vector) in the effective document.
  void record(const std::string& key, const Json& value);
  double number(const std::string& key);
  std::string string(const std::string& key, const std::string& fallback);
  std::string string(const std::string& key);
  void allow(std::initializer_list<const char*> keys);
  void finish() const;

 private:
  Node node_;
  std::vector<std::string> known_;
};

// A JSON array of the vector's values (for outputs).
Json to_json(const Eigen::VectorXd& v);
// The number at node, refused unless > 0 (positive) or >= 0 (non_negative).
double positive(const Node& node);
double non_negative(const Node& node);

// Throws unless cond; names the path and the rule.
void require(bool cond, const std::string& path, const std::string& rule);
// text with each ${NAME} (or ${NAME:-default}) replaced by the environment variable; a relative
// value at the start is made absolute from the current directory. Unset without default: error.
std::string expand_environment(const std::string& text, const std::string& json_path);
// A file named in a design: ${VAR} expanded, relative to directory, normalized lexically (so
// that "a/../b" means b even when a is a symbolic link, as users read it). Empty: InputError.
std::string resolve_path(const std::string& given, const std::string& json_path, const std::string& directory);
// The candidate closest to word in edit distance, or "" when none is plausibly meant.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace mrac::config
