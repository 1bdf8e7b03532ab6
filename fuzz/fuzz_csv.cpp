// libFuzzer target: CSV log parsing on arbitrary bytes (parse_csv, then the time-column check
// that every log reader applies), strictly and with a log's rules (a cut last line dropped, a
// line range, empty or NaN cells, a units row: CsvRules), chosen by the first byte. Bad input is
// an mrac::InputError; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "io/csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  mrac::CsvRules rules;
  if (mode & 1) rules.last_line = mrac::LastLine::drop_cut;
  if (mode & 2) rules.missing_as_nan = true;
  if (mode & 4) rules.units_row = true;
  if (mode & 8) rules.lines = {static_cast<std::size_t>(1 + (mode >> 4)), static_cast<std::size_t>(3 + 2 * (mode >> 4))};
  try {
    const mrac::CsvTable table = mrac::parse_csv(text, "fuzz.csv", nullptr, rules);
    // NaN cells are the log loader's to judge (its test covers them); strictly, every cell is finite.
    if (!table.header.empty() && !rules.missing_as_nan) mrac::require_strictly_increasing(table, table.header.front());
    if (table.units_line > 0 && table.units.size() != table.header.size()) __builtin_trap();
  } catch (const mrac::InputError&) {
  }
  return 0;
}
