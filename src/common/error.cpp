#include "common/error.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iostream>
#include <mutex>
#include <set>

namespace mrac {

InputError::InputError(std::string where, std::string rule)
    : std::runtime_error(where.empty() ? rule : where + ": " + rule),
      where_(std::move(where)),
      rule_(std::move(rule)) {}

void fail(const std::string& where, const std::string& rule) { throw InputError(where, rule); }

namespace {
WarningSink g_warning_sink = nullptr;
std::mutex g_warning_mutex;
std::set<std::string> g_warned;  // texts already printed by the default sink
}  // namespace

namespace {
thread_local WarningRecorder* t_recorder = nullptr;
}  // namespace

WarningRecorder::WarningRecorder() : outer_(t_recorder) { t_recorder = this; }
WarningRecorder::~WarningRecorder() { t_recorder = outer_; }

void warn(const std::string& text) {
  for (WarningRecorder* r = t_recorder; r; r = r->outer_)
    if (std::find(r->texts_.begin(), r->texts_.end(), text) == r->texts_.end()) r->texts_.push_back(text);
  if (g_warning_sink) {
    g_warning_sink(text);
    return;
  }
  // Once per process and text: the tuner parses its design once per candidate and scenario, on
  // several threads; a design's warning is news the first time only.
  const std::lock_guard<std::mutex> lock(g_warning_mutex);
  if (g_warned.insert(text).second) std::cerr << "mrac: warning: " << text << "\n";
}

void set_warning_sink(WarningSink sink) { g_warning_sink = sink; }

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

}  // namespace mrac
