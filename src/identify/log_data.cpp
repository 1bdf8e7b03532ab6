#include "identify/log_data.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "common/error.h"
#include "identify/signal.h"
#include "io/csv.h"

namespace mrac::identify {

namespace {

// resample_dt may refine a log's own step (a 100 Hz log at 1 kHz is 10x), not invent it.
constexpr double kMaxUpsampling = 100;

std::size_t header_line(const CsvTable& table) { return table.lines.empty() ? 1 : table.lines.front() - 1; }

Eigen::VectorXd column(const CsvTable& table, const std::string& name, const std::string& mapped_by) {
  if (!table.has(name)) {
    std::string list;
    for (const auto& h : table.header) list += (list.empty() ? "" : ", ") + h;
    fail(table.source + ":" + std::to_string(header_line(table)),
         "missing column \"" + name + "\" (named by " + mapped_by + "; the header has: " + list + ")");
  }
  const auto& c = table.column(name);
  return Eigen::Map<const Eigen::VectorXd>(c.data(), static_cast<Eigen::Index>(c.size()));
}

Eigen::MatrixXd columns(const CsvTable& table, const std::vector<std::string>& names, const std::string& mapped_by) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(table.rows()), static_cast<Eigen::Index>(names.size()));
  for (std::size_t j = 0; j < names.size(); ++j)
    m.col(static_cast<Eigen::Index>(j)) = column(table, names[j], mapped_by + "[" + std::to_string(j) + "]");
  return m;
}

Eigen::MatrixXd resample(const Eigen::VectorXd& t, const Eigen::MatrixXd& x, const Eigen::VectorXd& grid) {
  Eigen::MatrixXd out(grid.size(), x.cols());
  for (Eigen::Index j = 0; j < x.cols(); ++j) out.col(j) = interpolate_linear(t, x.col(j), grid);
  return out;
}

Eigen::MatrixXd filter_columns(const std::vector<Biquad>& sos, const Eigen::MatrixXd& x) {
  Eigen::MatrixXd out(x.rows(), x.cols());
  for (Eigen::Index j = 0; j < x.cols(); ++j) out.col(j) = filtfilt(sos, x.col(j));
  return out;
}

Eigen::MatrixXd differentiate(const Eigen::MatrixXd& x, double h) {
  Eigen::MatrixXd out(x.rows(), x.cols());
  for (Eigen::Index j = 0; j < x.cols(); ++j) out.col(j) = central_difference(x.col(j), h);
  return out;
}

Eigen::MatrixXd select_rows(const Eigen::MatrixXd& x, const std::vector<Eigen::Index>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), x.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = x.row(rows[i]);
  return out;
}

// Keeps the first row of each run of repeated q, and the same rows of the other signals and of
// the file's line numbers (for messages).
void drop_stale_rows(const std::string& file, Eigen::VectorXd& t, Eigen::MatrixXd& q, Eigen::MatrixXd& tau,
                     Eigen::MatrixXd& qd, Eigen::MatrixXd& qdd, std::vector<std::size_t>& lines) {
  const auto kept = non_stale_rows(q);
  const std::vector<Eigen::Index> rows(kept.begin(), kept.end());
  if (rows.size() < 3)
    fail(file, "too few samples: " + std::to_string(rows.size()) + " rows remain after dropping stale rows (" +
                   "identify.preprocess.drop_stale)");
  Eigen::VectorXd tk(static_cast<Eigen::Index>(rows.size()));
  std::vector<std::size_t> lk;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    tk[static_cast<Eigen::Index>(i)] = t[rows[i]];
    lk.push_back(lines[kept[i]]);
  }
  t = tk;
  lines = lk;
  q = select_rows(q, rows);
  tau = select_rows(tau, rows);
  if (qd.size() != 0) qd = select_rows(qd, rows);
  if (qdd.size() != 0) qdd = select_rows(qdd, rows);
}

// The data rows that make the log (indices into the table, which holds log.lines' rows only):
// rows with an empty or NaN mapped cell before the first whole row and after the last are
// dropped with a note (inside, refused); of rows that repeat the row before them in every mapped
// column, time included (a logger that wrote a sample twice), the first, with a note; the time
// of the others must increase, or the message says what to do: one row out of place is to be
// deleted, two runs in one file are fitted as two logs, each with its lines.
std::vector<Eigen::Index> log_rows(const CsvTable& table, const LogSpec& spec, const std::vector<std::string>& mapped,
                                   std::vector<std::string>& notes) {
  std::vector<const std::vector<double>*> cols;  // mapped's, in its order (every one is in the file: checked)
  for (const auto& name : mapped) cols.push_back(&table.column(name));
  const auto& t = table.column(spec.t);
  const std::string at_t = ":" + std::to_string(table.index(spec.t) + 1);
  // Cells a logger left empty (or NaN) before its sensors started, or after they stopped: the
  // rows before the first whole one and after the last are dropped; inside, such a row is a
  // dropout the fit cannot bridge, refused.
  const auto missing = [&](std::size_t i) {
    for (std::size_t c = 0; c < cols.size(); ++c)
      if (std::isnan((*cols[c])[i])) return static_cast<int>(c);
    return -1;
  };
  std::size_t begin = 0, end = table.rows();
  while (begin < end && missing(begin) >= 0) ++begin;
  while (end > begin && missing(end - 1) >= 0) --end;
  if (begin == end) {
    std::string empty;
    for (std::size_t c = 0; c < cols.size(); ++c)
      if (std::all_of(cols[c]->begin(), cols[c]->end(), [](double x) { return std::isnan(x); }))
        empty += (empty.empty() ? "" : ", ") + ("\"" + mapped[c] + "\"");
    fail(spec.file, "no row has a value in every mapped column (empty or NaN cells everywhere" +
                        (empty.empty() ? std::string() : "; empty throughout: " + empty) + ")");
  }
  if (begin > 0 || end < table.rows())
    notes.push_back(spec.file + ":" + std::to_string(table.lines[0]) + ": " + std::to_string(begin) + " row" +
                    (begin == 1 ? "" : "s") + " at the start and " + std::to_string(table.rows() - end) +
                    " at the end with empty or NaN cells in a mapped column (sensors not yet, or no longer, "
                    "logging): dropped; the log runs from line " + std::to_string(table.lines[begin]) + " to line " +
                    std::to_string(table.lines[end - 1]));
  for (std::size_t i = begin; i < end; ++i)
    if (const int c = missing(i); c >= 0) {
      std::size_t count = 0;
      for (std::size_t k = i; k < end; ++k) count += missing(k) >= 0;
      fail(spec.file + ":" + std::to_string(table.lines[i]) + ":" + std::to_string(table.index(mapped[static_cast<std::size_t>(c)]) + 1),
           "column \"" + mapped[static_cast<std::size_t>(c)] + "\" is empty or NaN inside the log (" + std::to_string(count) +
               " row" + (count == 1 ? "" : "s") + " from here to line " + std::to_string(table.lines[end - 1]) +
               (count == 1 ? " has" : " have") + " such a cell): a sensor dropout the fit cannot bridge; fit the parts around it as logs of their own, "
               "each with its \"lines\" (the part before it ends on line " +
               std::to_string(table.lines[i > begin ? i - 1 : begin]) + "), or fill the cells");
    }
  std::vector<Eigen::Index> rows;
  std::size_t repeats = 0, first_repeat = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t line = table.lines[i];
    if (!rows.empty()) {
      const auto prev = static_cast<std::size_t>(rows.back());
      const std::size_t prev_line = table.lines[prev];
      if (t[i] == t[prev]) {
        std::size_t differs = 0;
        while (differs < cols.size() && (*cols[differs])[i] == (*cols[differs])[prev]) ++differs;
        if (differs == cols.size()) {
          if (repeats++ == 0) first_repeat = line;
          continue;
        }
        fail(spec.file + ":" + std::to_string(line) + at_t,
             "time " + format_number(t[i]) + " again, as on line " + std::to_string(prev_line) +
                 ", with other values (column \"" + mapped[differs] + "\": " + format_number((*cols[differs])[i]) +
                 " against " + format_number((*cols[differs])[prev]) +
                 "): two samples at one time stamp (a clock coarser than the sampling?); the fit needs each sample's time");
      }
      if (t[i] < t[prev]) {
        // One row out of place, not two runs: the row before this one is ahead (the rows either
        // side of it are in order), or this one is late (the next is past the one before it
        // again, or it is the last).
        const bool has_next = i + 1 < end, has_before = rows.size() >= 2;
        const auto before = has_before ? static_cast<std::size_t>(rows[rows.size() - 2]) : prev;
        if (has_before ? t[i] > t[before] : has_next && t[i + 1] > t[i])
          fail(spec.file + ":" + std::to_string(prev_line) + at_t,
               "time " + format_number(t[prev]) + " is ahead of its place: " +
                   (has_before ? "line " + std::to_string(table.lines[before]) + " has " + format_number(t[before]) + " and " : "") +
                   "line " + std::to_string(line) + " " + format_number(t[i]) +
                   " (a stamp written wrong?); delete this line from the file");
        if (!has_next || t[i + 1] > t[prev])
          fail(spec.file + ":" + std::to_string(line) + at_t,
               "time " + format_number(t[i]) + " is out of order: line " + std::to_string(prev_line) + " has " +
                   format_number(t[prev]) +
                   (has_next ? " and line " + std::to_string(table.lines[i + 1]) + " " + format_number(t[i + 1]) : "") +
                   " (a row written late?); delete this line from the file");
        fail(spec.file + ":" + std::to_string(line) + at_t,
             "time goes back, from " + format_number(t[prev]) + " on line " + std::to_string(prev_line) + " to " +
                 format_number(t[i]) + ": two runs in one file, or a clock reset? Fit each run as a log of its own, "
                 "with \"lines\": [" + std::to_string(table.lines[begin]) + ", " + std::to_string(prev_line) + "] and [" +
                 std::to_string(line) + ", " + std::to_string(table.lines[end - 1]) + "] (" + spec.json_path + ".lines)");
      }
    }
    rows.push_back(static_cast<Eigen::Index>(i));
  }
  if (repeats > 0)
    notes.push_back(spec.file + ":" + std::to_string(first_repeat) + ": " + std::to_string(repeats) + " row" +
                    (repeats == 1 ? "" : "s") + " repeating the row before in every mapped column, time included (a "
                    "sample written twice), from this line on: dropped");
  return rows;
}

// A logger's units row, said with what it holds; where a unit is not SI and the log's scale for
// it is still 1, the scale that converts it (the units are read, never applied: the scales are
// the design's).
std::string units_note(const CsvTable& table, const LogSpec& spec) {
  const auto unit_of = [&](const std::string& column) { return table.units[table.index(column)]; };
  const auto normal = [](std::string u) {
    std::string out;
    for (char c : u)
      if (c != ' ' && c != '[' && c != ']' && c != '(' && c != ')' && c != '*' && c != '.') out += c;
    for (const char* dot : {"\xC2\xB7", "\xE2\x8B\x85"})  // U+00B7 and U+22C5, the middle dots of "N·m"
      for (std::size_t at; (at = out.find(dot)) != std::string::npos;) out.erase(at, std::string(dot).size());
    return out;
  };
  std::string listed, hints;
  for (const auto& name : table.header)
    if (table.read[table.index(name)]) listed += (listed.empty() ? "" : ", ") + name + ": " + unit_of(name);
  const auto hint = [&](const std::string& column, const std::string& key, double scale,
                        std::initializer_list<std::pair<const char*, const char*>> known) {
    if (std::abs(scale) != 1) return;  // converted already, by the design's own choice (-1 flips alone)
    const std::string u = normal(unit_of(column));
    for (const auto& [unit, conversion] : known)
      if (u == unit) {
        hints += std::string(hints.empty() ? "" : "; ") + "\"" + column + "\" in " + unit_of(column) + ": " + key + " " + conversion;
        return;
      }
  };
  hint(spec.t, "log.t_scale", spec.t_scale, {{"ms", "0.001"}, {"us", "1e-6"}, {"\xC2\xB5s", "1e-6"}, {"ns", "1e-9"}});
  for (std::size_t j = 0; j < spec.q.size(); ++j)
    hint(spec.q[j], "log.q_scale", spec.q_scale[static_cast<Eigen::Index>(j)],
         {{"deg", "0.017453292519943295 (pi/180)"}, {"degree", "0.017453292519943295 (pi/180)"},
          {"degrees", "0.017453292519943295 (pi/180)"}, {"\xC2\xB0", "0.017453292519943295 (pi/180)"}});
  for (std::size_t j = 0; j < spec.tau.size(); ++j)
    hint(spec.tau[j], "log.tau_scale", spec.tau_scale[static_cast<Eigen::Index>(j)],
         {{"mNm", "0.001"}, {"Nmm", "0.001"}, {"Ncm", "0.01"}, {"A", "the torque constant times the gear ratio [N m/A]"},
          {"mA", "0.001 x the torque constant times the gear ratio [N m/A]"}});
  return spec.file + ":" + std::to_string(table.units_line) + ": a units row (" + listed + "), not values: skipped" +
         (hints.empty() ? "" : "; not SI: " + hints);
}
}  // namespace

RawLog read_log(const LogSpec& spec, const PreprocessSpec& pre, int joints, int min_samples) {
  // Only the mapped columns are parsed: a logger's other columns (status text, a ROS frame id,
  // NaN where a sensor was off) are none of the fit's business.
  std::vector<std::string> mapped{spec.t};
  for (const auto* names : {&spec.q, &spec.tau, &spec.qdot, &spec.qddot}) mapped.insert(mapped.end(), names->begin(), names->end());
  const CsvTable table = read_csv(spec.file, &mapped,
                                  {.last_line = LastLine::drop_cut, .lines = {spec.first_line, spec.last_line},
                                   .missing_as_nan = true, .units_row = true});
  const std::string cols = spec.json_path + ".columns";
  RawLog log;
  log.file = spec.file;
  log.name = std::filesystem::path(spec.file).stem().string();
  if (spec.first_line > 0) log.name += "_lines" + std::to_string(spec.first_line) + "-" + std::to_string(spec.last_line);
  // Every mapped column is looked up first: a missing one is named with its mapping's path.
  const Eigen::VectorXd t_all = column(table, spec.t, cols + ".t");
  const Eigen::MatrixXd q_all = columns(table, spec.q, cols + ".q"), tau_all = columns(table, spec.tau, cols + ".tau");
  const bool has_qd = !spec.qdot.empty(), has_qdd = !spec.qddot.empty();
  const Eigen::MatrixXd qd_all = has_qd ? columns(table, spec.qdot, cols + ".qdot") : Eigen::MatrixXd();
  const Eigen::MatrixXd qdd_all = has_qdd ? columns(table, spec.qddot, cols + ".qddot") : Eigen::MatrixXd();
  std::vector<std::string> notes = table.warnings;
  if (table.units_line > 0) notes.push_back(units_note(table, spec));
  const std::vector<Eigen::Index> rows_used = log_rows(table, spec, mapped, notes);
  if (rows_used.size() < 3)
    fail(spec.file, "too few samples: " + std::to_string(rows_used.size()) + " data rows" +
                        (spec.first_line > 0 ? " within " + spec.json_path + ".lines [" + std::to_string(spec.first_line) +
                                                   ", " + std::to_string(spec.last_line) + "]"
                                             : "") +
                        " (at least " + std::to_string(std::max(3, min_samples)) + " are needed)");
  log.raw_rows = rows_used.size();
  Eigen::VectorXd t = spec.t_scale * select_rows(t_all, rows_used).col(0);  // [s]
  Eigen::MatrixXd q = select_rows(q_all, rows_used), tau = select_rows(tau_all, rows_used);
  Eigen::MatrixXd qd = has_qd ? select_rows(qd_all, rows_used) : Eigen::MatrixXd();
  Eigen::MatrixXd qdd = has_qdd ? select_rows(qdd_all, rows_used) : Eigen::MatrixXd();
  std::vector<std::size_t> lines;
  for (Eigen::Index i : rows_used) lines.push_back(table.lines[static_cast<std::size_t>(i)]);
  log.diagnostics = diagnose_log(spec.file, spec.q, spec.qdot, t, q, qd, spec.t, &lines);
  log.diagnostics.findings.insert(log.diagnostics.findings.begin(), notes.begin(), notes.end());
  if (pre.drop_stale) drop_stale_rows(spec.file, t, q, tau, qd, qdd, lines);

  // Joint conventions: q_model = sign q_scale q_log + offset; derivatives take sign q_scale, the
  // torque sign tau_scale (degrees, encoder counts, motor currents into SI).
  for (int j = 0; j < joints; ++j) {
    const double qs = spec.q_scale.size() > j ? spec.q_scale[j] : 1.0;  // absent: SI already
    const double ts = spec.tau_scale.size() > j ? spec.tau_scale[j] : 1.0;
    const double kq = spec.sign[j] * qs, ktau = spec.sign[j] * ts;
    q.col(j) = kq * q.col(j).array() + spec.offset[j];
    tau.col(j) *= ktau;
    if (has_qd) qd.col(j) *= kq;
    if (has_qdd) qdd.col(j) *= kq;
  }
  if (pre.despike) {
    const auto replace = [&](Eigen::MatrixXd& x, const std::vector<std::string>& names, const char* unit) {
      for (Eigen::Index j = 0; j < x.cols(); ++j) {
        Eigen::Index first = 0;
        double value = 0, by = 0;
        const std::size_t count = despike(x.col(j), first, value, by);
        if (count > 0)
          log.diagnostics.findings.push_back(spec.file + ":" + std::to_string(lines[static_cast<std::size_t>(first)]) +
                                             ": column \"" + names[static_cast<std::size_t>(j)] + "\": " +
                                             std::to_string(count) + " glitch" + (count == 1 ? "" : "es") +
                                             " replaced by the median of " + std::string(count == 1 ? "its" : "their") + " neighbours (preprocess.despike), the "
                                             "first " + format_number(value) + " by " + format_number(by) + " " + unit);
      }
    };
    replace(q, spec.q, "rad");
    replace(tau, spec.tau, "N m");
    if (has_qd) replace(qd, spec.qdot, "rad/s");
  }
  check_units(spec.file, spec.q, spec.tau, q, tau, lines, log.diagnostics, spec.qdot, qd, pre.despike);

  const Eigen::Index rows = t.size();
  const bool needs_even = pre.filter.enabled || !has_qd || !has_qdd;
  if (pre.resample_dt > 0) {
    const double span = t[rows - 1] - t[0];
    const double count = std::floor(span / pre.resample_dt * (1 + 1e-12)) + 1;
    // Upsampling beyond this makes no sample the log has: the time column's unit is wrong, or
    // resample_dt is (a grid of 1e12 samples would not fit in memory). Checked on the double,
    // before the cast, which a span of 1e30 s would overflow.
    if (count > kMaxUpsampling * static_cast<double>(rows))
      fail(spec.file, "identify.preprocess.resample_dt " + format_number(pre.resample_dt) + " s over the log's span of " +
                          format_number(span) + " s makes " + format_number(count) + " samples from " +
                          std::to_string(rows) + " rows, over " + format_number(kMaxUpsampling) +
                          " times as many: is the time column in seconds? (the log's t_scale converts ms, us or ns)");
    const auto n = static_cast<Eigen::Index>(count);
    if (n < 3) fail(spec.file, "too few samples: the log spans " + format_number(span) + " s, less than 2 resample_dt");
    Eigen::VectorXd grid = t[0] + pre.resample_dt * Eigen::VectorXd::LinSpaced(n, 0, static_cast<double>(n - 1)).array();
    q = resample(t, q, grid);
    tau = resample(t, tau, grid);
    if (has_qd) qd = resample(t, qd, grid);
    if (has_qdd) qdd = resample(t, qdd, grid);
    t = grid;
    log.dt = pre.resample_dt;
  } else {
    const double mean = (t[rows - 1] - t[0]) / static_cast<double>(rows - 1);
    log.dt = mean;
    if (needs_even) {
      // Against the median step, which a few dropped samples do not move (the mean would, and
      // would put the blame on an ordinary step).
      std::vector<double> steps(static_cast<std::size_t>(rows - 1));
      for (Eigen::Index i = 1; i < rows; ++i) steps[static_cast<std::size_t>(i - 1)] = t[i] - t[i - 1];
      const double median_step = median(steps);
      for (Eigen::Index i = 1; i < rows; ++i) {
        const double step = steps[static_cast<std::size_t>(i - 1)];
        if (std::abs(step - median_step) > 0.01 * median_step)
          fail(spec.file + ":" + std::to_string(lines[static_cast<std::size_t>(i)]) + ":" +
                   std::to_string(table.index(spec.t) + 1),
               "uneven time step " + format_number(step) + " s (median " + format_number(median_step) +
                   " s, tolerance 1 %): filtering and differentiation need a uniform grid; set "
                   "identify.preprocess.resample_dt");
      }
    } else {
      log.dt = 0;
    }
  }
  log.t = std::move(t);
  log.q = std::move(q);
  log.tau = std::move(tau);
  log.qd = std::move(qd);
  log.qdd = std::move(qdd);
  return log;
}

ProcessedLog process_log(const RawLog& raw, const PreprocessSpec& pre, int min_samples) {
  ProcessedLog log;
  log.file = raw.file;
  log.name = raw.name;
  log.raw_rows = raw.raw_rows;
  log.dt = raw.dt;
  log.diagnostics = raw.diagnostics;
  const Eigen::VectorXd& t = raw.t;
  const bool has_qd = raw.qd.size() != 0, has_qdd = raw.qdd.size() != 0;
  Eigen::MatrixXd q = raw.q, tau = raw.tau, qd = raw.qd, qdd = raw.qdd;
  if (pre.filter.enabled) {
    const double fs = 1 / log.dt;
    if (!(pre.filter.cutoff < 0.5 * fs))
      fail(raw.file, "the filter cutoff " + format_number(pre.filter.cutoff) + " Hz is not below the Nyquist frequency " +
                         format_number(0.5 * fs) + " Hz of this log" + millisecond_hint(raw.diagnostics));
    const auto sos = butterworth_lowpass(pre.filter.order, pre.filter.cutoff, fs);
    q = filter_columns(sos, q);
    if (pre.filter.torque) tau = filter_columns(sos, tau);
    if (has_qd) qd = filter_columns(sos, qd);
    if (has_qdd) qdd = filter_columns(sos, qdd);
  }
  if (!has_qd) qd = differentiate(q, log.dt);
  if (!has_qdd) qdd = differentiate(qd, log.dt);

  std::vector<Eigen::Index> keep;
  // Times from the first sample: a log stamped in UNIX time (1.7e9 s) trims as one from 0. The
  // tolerance absorbs the rounding of the differences, a few ulps of the absolute times.
  const double span = t[t.size() - 1] - t[0], lo = pre.trim, hi = span - pre.trim;
  const double tol = 1e-9 * std::max(1.0, span) + 4 * std::numeric_limits<double>::epsilon() * std::abs(t[0]);
  int counter = 0;
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    const double since_start = t[i] - t[0];
    if (since_start < lo - tol || since_start > hi + tol) continue;
    if (counter++ % pre.decimate == 0) keep.push_back(i);
  }
  if (static_cast<int>(keep.size()) < min_samples)
    fail(raw.file, "too few samples: " + std::to_string(keep.size()) + " remain after resampling, trimming and decimation (" +
                       std::to_string(raw.raw_rows) + " data rows; at least " + std::to_string(min_samples) +
                       " are needed)");
  Eigen::VectorXd tk(static_cast<Eigen::Index>(keep.size()));
  for (std::size_t i = 0; i < keep.size(); ++i) tk[static_cast<Eigen::Index>(i)] = t[keep[i]];
  log.t = tk;
  log.q = select_rows(q, keep);
  log.qd = select_rows(qd, keep);
  log.qdd = select_rows(qdd, keep);
  log.tau = select_rows(tau, keep);
  return log;
}

ProcessedLog load_log(const LogSpec& spec, const PreprocessSpec& pre, int joints, int min_samples) {
  const RawLog raw = read_log(spec, pre, joints, min_samples);
  if (!pre.filter.enabled || pre.filter.cutoff > 0 || pre.filter.candidates.empty()) return process_log(raw, pre, min_samples);
  PreprocessSpec fixed = pre;
  for (double c : pre.filter.candidates)
    if (c < raw.nyquist()) fixed.filter.cutoff = std::max(fixed.filter.cutoff, c);
  if (!(fixed.filter.cutoff > 0))
    fail(raw.file, "no candidate filter cutoff (identify.preprocess.filter.cutoff) is below the Nyquist frequency " +
                       format_number(raw.nyquist()) + " Hz of this log" + millisecond_hint(raw.diagnostics));
  return process_log(raw, fixed, min_samples);
}

}  // namespace mrac::identify
