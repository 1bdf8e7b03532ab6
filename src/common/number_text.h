// A number in text, as C's strtod writes it and every reader here takes it: the whole text, a
// leading '+' allowed (printf's %+e), the decimal point whatever the process's locale
// (std::from_chars). The one parser of the CSV, URDF and runtime-file readers.
#pragma once

#include <charconv>
#include <string_view>
#include <system_error>

namespace mrac {

// True when text is one number (inf and nan included: the caller decides on finiteness).
inline bool parse_number(std::string_view text, double& value) {
  if (text.size() > 1 && text.front() == '+' && text[1] != '-' && text[1] != '+') text.remove_prefix(1);
  const auto r = std::from_chars(text.data(), text.data() + text.size(), value);
  return !text.empty() && r.ec == std::errc() && r.ptr == text.data() + text.size();
}

}  // namespace mrac
