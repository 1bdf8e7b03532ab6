// The one error type for bad user input, and the helper that raises it.
//
// Every message the toolkit prints for a bad input has the same form:
//   "<where>: <rule>"
// where <where> is a JSON path ("controller.observer.L1[1]"), or "file:line:column" for logs,
// optionally preceded by the file name. The command line maps InputError to exit status 2.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace mrac {

class InputError : public std::runtime_error {
 public:
  InputError(std::string where, std::string rule);
  const std::string& where() const { return where_; }
  const std::string& rule() const { return rule_; }

 private:
  std::string where_;
  std::string rule_;
};

// Throws InputError(where, rule). The single place messages are formed, so they cannot drift.
[[noreturn]] void fail(const std::string& where, const std::string& rule);

// A warning for the user: the input is valid but probably not what was meant. Printed on stderr
// as "mrac: warning: <text>" by default, once per process for a given text (thread-safe); tests
// may install their own sink (nullptr restores), which receives every call.
void warn(const std::string& text);
using WarningSink = void (*)(const std::string& text);
void set_warning_sink(WarningSink sink);

// Keeps, besides their printing, the warnings issued on this thread while it lives, each text
// once, in order (nested recorders each keep them): so that an output can list the warnings of
// what made it (metrics.json's "warnings"), which a log of stderr would otherwise hold alone.
class WarningRecorder {
 public:
  WarningRecorder();
  ~WarningRecorder();
  WarningRecorder(const WarningRecorder&) = delete;
  WarningRecorder& operator=(const WarningRecorder&) = delete;
  const std::vector<std::string>& texts() const { return texts_; }

 private:
  friend void warn(const std::string& text);
  std::vector<std::string> texts_;
  WarningRecorder* outer_;
};

// Formats a double for messages: shortest round-trip representation ("0.1", "1e-06", "nan").
std::string format_number(double value);

}  // namespace mrac
