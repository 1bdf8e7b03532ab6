// The estimation core: the stacked linear regression tau = W phi (rigid body, friction,
// armature), its excitation analysis (column-scaled SVD), ordinary least squares, and the
// Ceres fit with robust loss, physical constraints and covariance. Ceres stays in the .cpp.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "identify/identify_spec.h"
#include "identify/log_data.h"

namespace mrac {
class RobotModel;
}

namespace mrac::identify {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Where each physical parameter sits in phi = [theta, viscous..., coulomb..., armature...].
struct ParameterLayout {
  int joints = 0, theta_count = 0, size = 0;
  std::vector<int> viscous, coulomb, armature, offset;  // per joint: index in phi, or -1 when off
  std::vector<std::string> names;               // "theta1", "viscous[0]", "armature[1]", ...
};
ParameterLayout make_layout(int joints, int theta_count, const IdentifySpec& spec);
// phi from physical values (only the enabled entries of the per-joint vectors are used).
Eigen::VectorXd make_phi(const ParameterLayout& layout, const Eigen::VectorXd& theta, const Eigen::VectorXd& viscous,
                         const Eigen::VectorXd& coulomb, const Eigen::VectorXd& armature);

// Rows sample-major: row i n + j is joint j of sample i.
//   W row = [Y(q, qd, qdd)_j, qd_j (viscous), s(qd_j) (Coulomb), qdd_j (armature), 1 (offset)],
//   y = tau_j.
struct Regression {
  RowMatrix W;
  Eigen::VectorXd y;
};
Regression build_regression(const RobotModel& model, const ParameterLayout& layout, const FrictionModel& friction,
                            const ProcessedLog& log);
// The n rows of W for one sample (the same rows build_regression writes); Y is n x theta_count
// scratch. Used by mrac excite, so that the motion it designs excites exactly these columns.
void regression_rows(const RobotModel& model, const ParameterLayout& layout, const FrictionModel& friction,
                     const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd, Eigen::MatrixXd& Y,
                     Eigen::Ref<RowMatrix> rows);
Regression stack(const std::vector<Regression>& parts);
Regression stack(const std::vector<const Regression*>& parts);  // the same, without copying the parts first
// The parts as one regression: a single part itself (a long log's W is not copied), else their
// stack, held in storage. The result lives as long as parts (one part) or storage.
const Regression& stacked(const std::vector<Regression>& parts, Regression& storage);
const Regression& stacked(const std::vector<const Regression*>& parts, Regression& storage);

// The least-squares problem of a regression reduced once: W S^-1 = Q R with S the column norms
// (m x m R), and Q^T y. Everything below that needs a factorization of W takes it from here, so a
// long log's W is factorized once.
struct LeastSquares {
  Eigen::Index rows = 0;
  Eigen::VectorXd scales;   // column norms of W (1 for a zero column)
  Eigen::MatrixXd R;        // m x m upper triangular, of the column-scaled W
  Eigen::VectorXd qty;      // first m entries of Q^T y
  double y_squared = 0;     // ||y||^2
};
// Row blocks of kQrBlockRows are folded into R one after the other (R and Q^T y updated by a QR
// of [R; block]), so that no copy of a long log's W is made; a W of at most that many rows is
// one QR, as before.
constexpr Eigen::Index kQrBlockRows = 65536;
LeastSquares least_squares(const Regression& r);
// The same for the first rows[k] rows of each parts[k], stacked in order (nothing copied; the
// column scales over those rows): the logs' heads, as the held-out check fits them.
// std::logic_error unless there is one row count per part.
LeastSquares least_squares(const std::vector<const Regression*>& parts, const std::vector<Eigen::Index>& rows);

// How well the stacked regressor excites phi: SVD of W with unit-norm columns.
struct Excitation {
  Eigen::VectorXd singular_values;  // descending
  Eigen::MatrixXd right_vectors;    // V, columns match singular_values
  double condition_number = 0;      // sigma_max / sigma_min (inf when rank deficient)
  int rank = 0;                     // sigma_i > rank_tolerance sigma_max
  std::vector<bool> identifiable;   // per parameter: false when it lies in the numerical null space
  std::vector<std::string> warnings;
};
inline constexpr double kRankTolerance = 1e-9;        // relative singular value below: null space
inline constexpr double kConditionWarning = 1e3;      // above: "poorly exciting" warning
Excitation analyze_excitation(const LeastSquares& ls, const std::vector<std::string>& names);

// Ordinary least squares (column-scaled, truncated SVD: minimum-norm in the null space).
Eigen::VectorXd ordinary_least_squares(const LeastSquares& ls);

struct EstimationOptions {
  std::string loss = "none";   // "none", "huber", "cauchy"
  double loss_scale = 1;       // [N m]
  bool constrain_two_link = false;  // theta1, theta2 > 0, theta1 theta2 > theta3^2 via Cholesky factors
  int max_iterations = 100;
  bool covariance = true;      // false: phi only (phi_std NaN, covariance_ok false), for refits
};

struct Estimate {
  Eigen::VectorXd phi, phi_initial, phi_std;  // std NaN when not identifiable or unavailable
  Eigen::MatrixXd covariance;                 // of phi, scaled by the residual variance
  bool covariance_ok = false;
  double residual_sigma = 0;                  // [N m] sqrt(rss / (rows - params))
  std::string termination, message;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0, time_seconds = 0, covariance_seconds = 0;
  bool initial_projected = false;             // the initial guess violated the constraints
};
// least: least_squares(r), factorized once by the caller.
Estimate estimate_parameters(const Regression& r, const ParameterLayout& layout, const Eigen::VectorXd& initial,
                             const EstimationOptions& options, const std::vector<bool>& identifiable,
                             const LeastSquares& least);

// Errors of phi on one log's regression.
struct Metrics {
  std::size_t samples = 0;
  Eigen::VectorXd torque_rms;      // per joint, of the residual [N m]
  Eigen::VectorXd measured_rms;    // per joint, of the measured (filtered) torque [N m]
  double relative_error = 0;       // ||residual|| / ||tau|| over all joints
};
Metrics evaluate(const Regression& r, int joints, const Eigen::VectorXd& phi);

// Variance inflation for correlated residuals: 1 + 2 sum_k rho_k, the autocorrelation of each
// log's per-joint residual summed over lags k = 1, 2, ... up to its first non-positive value (at
// most 1000), averaged over logs and joints weighted by samples; >= 1. White residuals give ~1;
// low-pass filtered residuals about the number of samples per filter time constant.
double correlation_factor(const std::vector<Regression>& parts, int joints, const Eigen::VectorXd& phi);
double correlation_factor(const std::vector<const Regression*>& parts, int joints, const Eigen::VectorXd& phi);

// The m x m triangular factor R of W = QR and the first m entries of Q^T y: the same least-
// squares problem as r, up to a constant in the cost.
Regression compress(const LeastSquares& ls);

// Makes a two-link theta strictly satisfy the constraints (used for infeasible initial guesses).
Eigen::VectorXd project_two_link(const Eigen::VectorXd& theta);

}  // namespace mrac::identify
