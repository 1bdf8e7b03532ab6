// Reading one log for identification: the CSV, its column mapping, the joint conventions, and
// the pre-processing chain (resample, zero-phase low-pass, differentiate, trim, decimate).
#pragma once

#include <Eigen/Core>
#include <string>

#include "identify/identify_spec.h"
#include "identify/log_checks.h"

namespace mrac::identify {

struct ProcessedLog {
  std::string file;              // as resolved
  std::string name;              // file stem, for tables and plot names
  std::size_t raw_rows = 0;      // data rows in the file
  double dt = 0;                 // grid step after resampling [s] (0: as logged, uneven)
  Eigen::VectorXd t;             // [s], N
  Eigen::MatrixXd q, qd, qdd, tau;  // N x n, model convention
  LogDiagnostics diagnostics;    // of the log as read, before pre-processing
};

// A log as read, in the model's conventions, resampled (or checked to be even when it must be),
// before filtering: what every cutoff's pre-processing starts from, so that trying several
// cutoffs reads the file once.
struct RawLog {
  std::string file, name;
  std::size_t raw_rows = 0;      // data rows in the file
  double dt = 0;                 // grid step [s] (0: as logged, uneven, and no filter needed)
  Eigen::VectorXd t;
  Eigen::MatrixXd q, tau, qd, qdd;  // qd, qdd: empty when not logged
  LogDiagnostics diagnostics;
  double nyquist() const { return dt > 0 ? 0.5 / dt : 0.0; }  // [Hz]
};

// Reads a log: the CSV, its column mapping, the checks (log_checks.h), stale rows, conventions,
// resampling. InputErrors name the file, line and column of a bad cell, or the JSON path of a bad
// mapping. min_samples: the fewest samples acceptable (for the message on a tiny file).
RawLog read_log(const LogSpec& spec, const PreprocessSpec& pre, int joints, int min_samples);

// The rest of the chain on a log read: low-pass at pre.filter.cutoff (an InputError naming the
// file when it is not below the Nyquist frequency), differentiation, trim, decimation (an
// InputError when fewer than min_samples remain). The samples kept depend on trim and decimate
// only, not on the cutoff: every cutoff gives the same time grid.
ProcessedLog process_log(const RawLog& raw, const PreprocessSpec& pre, int min_samples);

// read_log then process_log. A cutoff still to be chosen (pre.filter.candidates given, cutoff 0:
// callers that do not choose it, such as mrac excite) is the highest candidate below this log's
// Nyquist frequency.
ProcessedLog load_log(const LogSpec& spec, const PreprocessSpec& pre, int joints, int min_samples);

}  // namespace mrac::identify
