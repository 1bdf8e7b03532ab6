// libFuzzer target: CSV log parsing on arbitrary bytes (parse_csv, then the time-column check
// that every log reader applies). Bad input is an mrac::InputError; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "io/csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const mrac::CsvTable table = mrac::parse_csv(text, "fuzz.csv");
    if (!table.header.empty()) mrac::require_strictly_increasing(table, table.header.front());
  } catch (const mrac::InputError&) {
  }
  return 0;
}
