// Diagnostics of a log as read, before any pre-processing: the defects real arm logs have
// (uneven stamps and gaps, stamps in milliseconds, stale samples, quantized values, logged
// velocities that lag the positions), measured and turned into sentences with a remedy.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace mrac::identify {

struct LogDiagnostics {
  double median_dt = 0, max_dt = 0;  // [s], of the time steps
  double dt_jitter = 0;              // MAD of the steps / median_dt: relative, dimensionless
  std::size_t gaps = 0;              // steps > 3 x median
  std::size_t stale_rows = 0;        // rows whose every q equals the previous row's while t advanced
  std::vector<double> q_quantum;     // per joint: resolution of the logged values (printed digits or encoder counts), 0 when none found
  std::vector<double> qdot_lag;      // per joint [s]: lag of the logged velocity behind dq/dt (empty when qdot not logged)
  std::vector<std::string> findings;  // one readable sentence each, naming the file and the column, with the remedy
};

// Examines a log as read (before any pre-processing): t, q (N x n), optional qdot (N x n, empty
// when not logged). t_column names the time column in the findings; lines, when given, the file
// line of each row (a long gap's finding then says the log.lines of the two parts). Sizes that
// disagree are an InputError naming the file.
LogDiagnostics diagnose_log(const std::string& file, const std::vector<std::string>& q_columns,
                            const std::vector<std::string>& qdot_columns, const Eigen::VectorXd& t,
                            const Eigen::MatrixXd& q, const Eigen::MatrixXd& qdot,
                            const std::string& t_column = "t", const std::vector<std::size_t>* lines = nullptr);

// Findings on a log's values once in SI units (after sign, q_scale, offset, tau_scale): glitches
// (spikes() in any q, tau or logged qdot column, with the first's line), a joint spanning more
// than kMaxJointSpan (degrees or counts taken as rad; glitches left out), jumps of about 2 pi
// between samples (angles wrapped to +-pi; the steps to and from a glitch left out), a torque
// column that never changes (nothing logged there). qdot: N x n, or empty when not logged.
// lines: the file line of each row, for the messages. despiked: preprocess.despike ran (a glitch
// left is said as one it could not replace). Appended to d.findings.
void check_units(const std::string& file, const std::vector<std::string>& q_columns,
                 const std::vector<std::string>& tau_columns, const Eigen::MatrixXd& q, const Eigen::MatrixXd& tau,
                 const std::vector<std::size_t>& lines, LogDiagnostics& d,
                 const std::vector<std::string>& qdot_columns = {}, const Eigen::MatrixXd& qdot = Eigen::MatrixXd(),
                 bool despiked = false);

// The samples of x far off their neighbours (logging glitches): farther from the median of the
// 5 samples around them than 10 x the local step, the median of the 10 steps between the 11
// samples around them (windows shifted inward at the ends), or than 10 x x's resolution
// (value_quantum) when larger; none when x has fewer than 11 samples. Up to two in a row are
// found. medians (sized as x), when given, receives the neighbours' median at each one found.
std::vector<Eigen::Index> spikes(const Eigen::VectorXd& x, Eigen::VectorXd* medians = nullptr);

// Replaces those samples by their neighbours' median (preprocess.despike), pass after pass until
// none is left (at most 3); returns how many, and for the first its index, its value and the
// median that replaced it.
std::size_t despike(Eigen::Ref<Eigen::VectorXd> x, Eigen::Index& first, double& first_value, double& replaced_by);

// Indices of the rows to keep when stale rows are dropped (the first of each run of repeated q
// is kept).
std::vector<std::size_t> non_stale_rows(const Eigen::MatrixXd& q);

// The median of v (0 when empty).
double median(std::vector<double> v);

// For an error about the log's rate: "" or " (its median time step is 10 s: ...milliseconds?)"
// when the steps are as long as kMillisecondStep, the mark of times logged in milliseconds.
std::string millisecond_hint(const LogDiagnostics& d);

// The resolution of one column's values: the step d such that most values are x0 + k d for whole
// k (x0 the smallest value), or 0 when the values are not on such a lattice.
double value_quantum(const Eigen::VectorXd& x);

// Lag [samples] of v behind the central-difference derivative of x over time t (positive: v is
// late), from the peak of their normalized cross-correlation over +-max_lag samples, refined by a
// parabola through the peak and its neighbours. NaN when v does not follow dx/dt.
double velocity_lag_samples(const Eigen::VectorXd& t, const Eigen::VectorXd& x, const Eigen::VectorXd& v,
                            int max_lag = 20);

}  // namespace mrac::identify
