#include "identify/estimator.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "common/error.h"
#include "robot/robot_model.h"

namespace mrac::identify {

namespace {

// The two-link constraint as a change of variables: P = [[t1, t3], [t3, t2]] = L L^T with
// L = [[e^u0, 0], [u1, e^u2]], so t1 = e^{2 u0}, t3 = e^{u0} u1, t2 = u1^2 + e^{2 u2}. Every u gives
// t1 > 0, t2 > 0 and t1 t2 - t3^2 = e^{2 u0 + 2 u2} > 0; every strictly feasible theta has one u.
struct Cholesky2 {
  static void forward(const double* u, double* t) {
    const double a = std::exp(u[0]), c = std::exp(u[2]);
    t[0] = a * a;
    t[2] = a * u[1];
    t[1] = u[1] * u[1] + c * c;
  }
  // G(l, k) = d t_l / d u_k for l, k < 3 (t ordered theta1, theta2, theta3).
  static void jacobian(const double* u, double G[3][3]) {
    const double a = std::exp(u[0]), c = std::exp(u[2]);
    G[0][0] = 2 * a * a, G[0][1] = 0, G[0][2] = 0;
    G[1][0] = 0, G[1][1] = 2 * u[1], G[1][2] = 2 * c * c;
    G[2][0] = a * u[1], G[2][1] = a, G[2][2] = 0;
  }
  static void inverse(const double* t, double* u) {
    u[0] = 0.5 * std::log(t[0]);
    u[1] = t[2] / std::sqrt(t[0]);
    u[2] = 0.5 * std::log(t[1] - t[2] * t[2] / t[0]);
  }
};

// One scalar residual y - w . phi(u) (a row of the stacked regression).
class RowResidual final : public ceres::CostFunction {
 public:
  RowResidual(const double* w, double y, int m, bool constrained) : w_(w), y_(y), m_(m), constrained_(constrained) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(m);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* u = parameters[0];
    double r = y_;
    int start = 0;
    double t[3];
    if (constrained_) {
      Cholesky2::forward(u, t);
      r -= w_[0] * t[0] + w_[1] * t[1] + w_[2] * t[2];
      start = 3;
    }
    for (int k = start; k < m_; ++k) r -= w_[k] * u[k];
    // A trial step far out in log space (e^u overflows): failed, not inf, so that Ceres shrinks
    // the step without printing a warning of its own.
    if (!std::isfinite(r)) return false;
    residuals[0] = r;
    if (jacobians && jacobians[0]) {
      double* J = jacobians[0];
      if (constrained_) {
        double G[3][3];
        Cholesky2::jacobian(u, G);
        for (int k = 0; k < 3; ++k) J[k] = -(w_[0] * G[0][k] + w_[1] * G[1][k] + w_[2] * G[2][k]);
      }
      for (int k = start; k < m_; ++k) J[k] = -w_[k];
      for (int k = 0; k < m_; ++k)
        if (!std::isfinite(J[k])) return false;
    }
    return true;
  }

 private:
  const double* w_;
  double y_;
  int m_;
  bool constrained_;
};

Eigen::VectorXd column_scales(const RowMatrix& W) {
  Eigen::VectorXd s = W.colwise().norm().transpose();
  for (Eigen::Index k = 0; k < s.size(); ++k)
    if (!(s[k] > 0)) s[k] = 1;  // an all-zero column: left unscaled (it is in the null space)
  return s;
}

}  // namespace

ParameterLayout make_layout(int joints, int theta_count, const IdentifySpec& spec) {
  ParameterLayout l;
  l.joints = joints;
  l.theta_count = theta_count;
  for (int i = 0; i < theta_count; ++i) l.names.push_back("theta" + std::to_string(i + 1));
  int next = theta_count;
  auto add = [&](const std::vector<bool>& on, std::vector<int>& index, const std::string& what) {
    index.assign(joints, -1);
    for (int j = 0; j < joints; ++j)
      if (static_cast<std::size_t>(j) < on.size() && on[static_cast<std::size_t>(j)]) {  // absent: off
        index[j] = next++;
        l.names.push_back(what + "[" + std::to_string(j) + "]");
      }
  };
  add(spec.friction.viscous, l.viscous, "viscous");
  add(spec.friction.coulomb, l.coulomb, "coulomb");
  add(spec.armature, l.armature, "armature");
  add(spec.offset, l.offset, "offset");
  l.size = next;
  return l;
}

Eigen::VectorXd make_phi(const ParameterLayout& l, const Eigen::VectorXd& theta, const Eigen::VectorXd& viscous,
                         const Eigen::VectorXd& coulomb, const Eigen::VectorXd& armature) {
  Eigen::VectorXd phi = Eigen::VectorXd::Zero(l.size);
  phi.head(l.theta_count) = theta;
  for (int j = 0; j < l.joints; ++j) {
    if (l.viscous[j] >= 0 && viscous.size() > j) phi[l.viscous[j]] = viscous[j];
    if (l.coulomb[j] >= 0 && coulomb.size() > j) phi[l.coulomb[j]] = coulomb[j];
    if (l.armature[j] >= 0 && armature.size() > j) phi[l.armature[j]] = armature[j];
  }
  return phi;
}

void regression_rows(const RobotModel& model, const ParameterLayout& l, const FrictionModel& friction,
                     const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd, Eigen::MatrixXd& Y,
                     Eigen::Ref<RowMatrix> rows) {
  model.regressor(q, qd, qdd, Y);
  rows.setZero();
  for (int j = 0; j < l.joints; ++j) {
    rows.row(j).head(l.theta_count) = Y.row(j);
    if (l.viscous[j] >= 0) rows(j, l.viscous[j]) = qd[j];
    if (l.coulomb[j] >= 0) rows(j, l.coulomb[j]) = friction.sign(qd[j]);
    if (l.armature[j] >= 0) rows(j, l.armature[j]) = qdd[j];
    if (l.offset[j] >= 0) rows(j, l.offset[j]) = 1;  // sensor bias, asymmetric friction
  }
}

Regression build_regression(const RobotModel& model, const ParameterLayout& l, const FrictionModel& friction,
                            const ProcessedLog& log) {
  const int n = l.joints;
  const Eigen::Index N = log.t.size();
  Regression r;
  r.W = RowMatrix::Zero(N * n, l.size);
  r.y.resize(N * n);
  Eigen::MatrixXd Y(n, l.theta_count);
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (Eigen::Index i = 0; i < N; ++i) {
    q = log.q.row(i).transpose();
    qd = log.qd.row(i).transpose();
    qdd = log.qdd.row(i).transpose();
    regression_rows(model, l, friction, q, qd, qdd, Y, r.W.middleRows(i * n, n));
    for (int j = 0; j < n; ++j) r.y[i * n + j] = log.tau(i, j);
  }
  return r;
}

Regression stack(const std::vector<const Regression*>& parts) {
  Eigen::Index rows = 0, cols = parts.empty() ? 0 : parts.front()->W.cols();
  for (const auto* p : parts) rows += p->W.rows();
  Regression r;
  r.W.resize(rows, cols);
  r.y.resize(rows);
  Eigen::Index at = 0;
  for (const auto* p : parts) {
    r.W.middleRows(at, p->W.rows()) = p->W;
    r.y.segment(at, p->y.size()) = p->y;
    at += p->W.rows();
  }
  return r;
}

Regression stack(const std::vector<Regression>& parts) {
  std::vector<const Regression*> pointers;
  for (const auto& p : parts) pointers.push_back(&p);
  return stack(pointers);
}

const Regression& stacked(const std::vector<Regression>& parts, Regression& storage) {
  if (parts.size() == 1) return parts.front();
  return storage = stack(parts);
}

const Regression& stacked(const std::vector<const Regression*>& parts, Regression& storage) {
  if (parts.size() == 1) return *parts.front();
  return storage = stack(parts);
}

namespace {

// Folds rows [first, first + count) of r into ls (R and Q^T y), kQrBlockRows at a time: each block
// under the R so far, [R; W_b S^-1] = Q' R', and Q'^T [Q^T y; y_b] gives the new Q^T y. Householder
// QR of the column-scaled rows throughout. m: the rows of R in use (< cols while few rows).
void fold_rows(LeastSquares& ls, const Eigen::VectorXd& inverse, const Regression& r, Eigen::Index first,
               Eigen::Index count, Eigen::Index& m, Eigen::MatrixXd& block, Eigen::VectorXd& rhs) {
  const Eigen::Index cols = r.W.cols();
  for (Eigen::Index done = 0; done < count;) {
    const Eigen::Index take = std::min(kQrBlockRows, count - done);
    block.resize(m + take, cols);
    rhs.resize(m + take);
    block.topRows(m) = ls.R.topRows(m);
    rhs.head(m) = ls.qty.head(m);
    block.bottomRows(take) = r.W.middleRows(first + done, take) * inverse.asDiagonal();
    rhs.tail(take) = r.y.segment(first + done, take);
    Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(block);
    m = std::min(cols, m + take);
    ls.R.setZero();
    ls.R.topRows(m) = qr.matrixQR().topRows(m).triangularView<Eigen::Upper>();
    ls.qty.setZero();
    ls.qty.head(m) = (qr.householderQ().transpose() * rhs).head(m);
    done += take;
  }
}

}  // namespace

LeastSquares least_squares(const Regression& r) {
  LeastSquares ls;
  ls.rows = r.W.rows();
  ls.scales = column_scales(r.W);
  ls.y_squared = r.y.squaredNorm();
  const Eigen::Index cols = r.W.cols();
  ls.R = Eigen::MatrixXd::Zero(cols, cols);
  ls.qty = Eigen::VectorXd::Zero(cols);
  Eigen::Index m = 0;
  Eigen::MatrixXd block;
  Eigen::VectorXd rhs;
  fold_rows(ls, ls.scales.cwiseInverse(), r, 0, r.W.rows(), m, block, rhs);
  return ls;
}

LeastSquares least_squares(const std::vector<const Regression*>& parts, const std::vector<Eigen::Index>& rows) {
  if (parts.empty() || parts.size() != rows.size()) throw std::logic_error("least_squares: one row count per part");
  const Eigen::Index cols = parts.front()->W.cols();
  LeastSquares ls;
  Eigen::VectorXd squares = Eigen::VectorXd::Zero(cols);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    ls.rows += rows[k];
    squares += parts[k]->W.topRows(rows[k]).colwise().squaredNorm().transpose();
    ls.y_squared += parts[k]->y.head(rows[k]).squaredNorm();
  }
  ls.scales = squares.cwiseSqrt();
  for (auto& x : ls.scales) x = x > 0 ? x : 1.0;  // as column_scales: a zero column left unscaled
  ls.R = Eigen::MatrixXd::Zero(cols, cols);
  ls.qty = Eigen::VectorXd::Zero(cols);
  const Eigen::VectorXd inverse = ls.scales.cwiseInverse();
  Eigen::Index m = 0;
  Eigen::MatrixXd block;
  Eigen::VectorXd rhs;
  for (std::size_t k = 0; k < parts.size(); ++k) fold_rows(ls, inverse, *parts[k], 0, rows[k], m, block, rhs);
  return ls;
}

Excitation analyze_excitation(const LeastSquares& ls, const std::vector<std::string>& names) {
  Excitation e;
  const Eigen::Index m = ls.R.cols();
  // The singular values of the column-scaled W are those of its triangular factor.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(ls.R, Eigen::ComputeFullV);
  e.singular_values = svd.singularValues();
  e.right_vectors = svd.matrixV();
  const double top = e.singular_values.size() ? e.singular_values[0] : 0;
  e.rank = 0;
  for (Eigen::Index i = 0; i < m; ++i)
    if (e.singular_values[i] > kRankTolerance * top) ++e.rank;
  const double bottom = m ? e.singular_values[m - 1] : 0;
  e.condition_number = e.rank < m ? std::numeric_limits<double>::infinity() : top / bottom;
  e.identifiable.assign(static_cast<std::size_t>(m), true);
  auto involved = [&](Eigen::Index i, double threshold) {
    std::vector<Eigen::Index> out;
    for (Eigen::Index k = 0; k < m; ++k)
      if (std::abs(e.right_vectors(k, i)) > threshold) out.push_back(k);
    return out;
  };
  auto list = [&](const std::vector<Eigen::Index>& ks) {
    std::string text;
    for (auto k : ks) text += (text.empty() ? "" : ", ") + names[static_cast<std::size_t>(k)];
    return text;
  };
  for (Eigen::Index i = e.rank; i < m; ++i) {
    const auto ks = involved(i, 0.1);
    for (auto k : ks) e.identifiable[static_cast<std::size_t>(k)] = false;
    e.warnings.push_back("not identifiable from these logs: " + list(ks) +
                         " (their regressor columns are linearly dependent; only a combination is determined; "
                         "relative singular value " + format_number(e.singular_values[i] / top) + ")");
  }
  if (e.rank == m && e.condition_number > kConditionWarning) {
    std::vector<Eigen::Index> all;
    for (Eigen::Index i = 0; i < m; ++i)
      if (e.singular_values[i] < top / kConditionWarning)
        for (auto k : involved(i, 0.3))
          if (std::find(all.begin(), all.end(), k) == all.end()) all.push_back(k);
    e.warnings.push_back("poorly exciting logs: the column-scaled regressor has condition number " +
                         format_number(e.condition_number) + " (> " + format_number(kConditionWarning) +
                         "); weakly determined: " + list(all));
  }
  return e;
}

Eigen::VectorXd ordinary_least_squares(const LeastSquares& ls) {
  const Eigen::Index m = ls.R.cols();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(ls.R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  Eigen::VectorXd coeff = svd.matrixU().transpose() * ls.qty;
  for (Eigen::Index i = 0; i < m; ++i) coeff[i] = sv[i] > kRankTolerance * sv[0] ? coeff[i] / sv[i] : 0.0;
  return (svd.matrixV() * coeff).cwiseQuotient(ls.scales);
}

Regression compress(const LeastSquares& ls) {
  // W S^-1 = Q R, so W = Q (R S).
  Regression c;
  c.W = ls.R * ls.scales.asDiagonal();
  c.y = ls.qty;
  return c;
}

Eigen::VectorXd project_two_link(const Eigen::VectorXd& theta) {
  Eigen::VectorXd t = theta;
  const double floor = 1e-6 * std::max(1.0, theta.head(3).cwiseAbs().maxCoeff());
  t[0] = std::max(t[0], floor);
  t[1] = std::max(t[1], floor);
  const double limit = 0.99 * std::sqrt(t[0] * t[1]);
  if (std::abs(t[2]) > limit) t[2] = std::copysign(limit, t[2]);
  return t;
}

Estimate estimate_parameters(const Regression& r, const ParameterLayout& layout, const Eigen::VectorXd& initial,
                             const EstimationOptions& options, const std::vector<bool>& identifiable,
                             const LeastSquares& least) {
  const int m = layout.size;
  const bool constrained = options.constrain_two_link && layout.theta_count >= 3;
  Estimate est;
  est.phi_initial = initial;
  Eigen::VectorXd u = initial;
  if (constrained) {
    Eigen::VectorXd t = initial.head(3);
    const bool feasible = t[0] > 0 && t[1] > 0 && t[0] * t[1] > t[2] * t[2] * (1 + 1e-12);
    if (!feasible) {
      Eigen::VectorXd full = initial.head(layout.theta_count);
      full = project_two_link(full);
      t = full.head(3);
      est.initial_projected = true;
    }
    Cholesky2::inverse(t.data(), u.data());
  }

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  std::unique_ptr<ceres::LossFunction> loss;
  if (options.loss == "huber") loss = std::make_unique<ceres::HuberLoss>(options.loss_scale);
  else if (options.loss == "cauchy") loss = std::make_unique<ceres::CauchyLoss>(options.loss_scale);
  // Without a robust loss the cost is ||W phi - y||^2 = ||R phi - Q^T y||^2 + const (W = QR):
  // Ceres then sees m rows instead of one per sample, with the same minimum and the same J^T J
  // (so the same covariance), at a fraction of the time and memory on long logs: a log of 10^6
  // rows took 2 GB, mostly Ceres' copies of the per-sample Jacobian for the covariance. The two-link
  // constrained fit too: its rows are y_i - w_i . phi(u), and so are the compressed ones.
  const bool compressing = options.loss == "none";
  const Regression compressed = compressing ? compress(least) : Regression{};
  const Regression& fit = compressing ? compressed : r;
  std::vector<std::unique_ptr<RowResidual>> rows;
  rows.reserve(static_cast<std::size_t>(fit.W.rows()));
  for (Eigen::Index i = 0; i < fit.W.rows(); ++i) {
    rows.push_back(std::make_unique<RowResidual>(fit.W.row(i).data(), fit.y[i], m, constrained));
    problem.AddResidualBlock(rows.back().get(), loss.get(), u.data());
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-15;
  so.gradient_tolerance = 1e-15;
  so.parameter_tolerance = 1e-13;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  est.termination = ceres::TerminationTypeToString(summary.termination_type);
  est.message = summary.message;
  est.iterations = static_cast<int>(summary.iterations.size()) - 1;
  // The full-data cost: what the compression dropped is the same constant for every u.
  const double dropped = compressing ? 0.5 * (r.y.squaredNorm() - compressed.y.squaredNorm()) : 0.0;
  est.initial_cost = summary.initial_cost + dropped;
  est.final_cost = summary.final_cost + dropped;

  est.phi = u;
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(m, m);
  if (constrained) {
    double t[3], J[3][3];
    Cholesky2::forward(u.data(), t);
    Cholesky2::jacobian(u.data(), J);
    for (int l = 0; l < 3; ++l) {
      est.phi[l] = t[l];
      for (int k = 0; k < 3; ++k) G(l, k) = J[l][k];
    }
  }

  // Covariance of u from Ceres ((J^T J)^-1, pseudo-inverse when rank deficient), mapped to phi
  // by the Jacobian of the change of variables and scaled by the residual variance.
  const Eigen::VectorXd residual = r.y - r.W * est.phi;
  const double dof = std::max<double>(1.0, static_cast<double>(r.W.rows() - m));
  const double rss = options.loss == "none" ? residual.squaredNorm() : 2 * est.final_cost;
  est.residual_sigma = std::sqrt(rss / dof);
  const auto covariance_start = std::chrono::steady_clock::now();
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;
  co.min_reciprocal_condition_number = 1e-14;
  co.num_threads = 1;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> blocks{{u.data(), u.data()}};
  est.phi_std = Eigen::VectorXd::Constant(m, std::numeric_limits<double>::quiet_NaN());
  est.covariance = Eigen::MatrixXd::Constant(m, m, std::numeric_limits<double>::quiet_NaN());
  if (options.covariance && covariance.Compute(blocks, &problem)) {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cu(m, m);
    covariance.GetCovarianceBlock(u.data(), u.data(), cu.data());
    est.covariance = est.residual_sigma * est.residual_sigma * (G * cu * G.transpose());
    est.covariance_ok = true;
    for (int k = 0; k < m; ++k)
      if (identifiable.empty() || identifiable[static_cast<std::size_t>(k)])
        est.phi_std[k] = std::sqrt(std::max(0.0, est.covariance(k, k)));
  }
  est.time_seconds = summary.total_time_in_seconds;
  est.covariance_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - covariance_start).count();
  return est;
}

double correlation_factor(const std::vector<Regression>& parts, int joints, const Eigen::VectorXd& phi) {
  std::vector<const Regression*> pointers;
  for (const auto& p : parts) pointers.push_back(&p);
  return correlation_factor(pointers, joints, phi);
}

double correlation_factor(const std::vector<const Regression*>& parts, int joints, const Eigen::VectorXd& phi) {
  double weighted = 0, weight = 0;
  for (const auto* p : parts) {
    const Regression& part = *p;
    const Eigen::VectorXd residual = part.y - part.W * phi;
    const Eigen::Index N = residual.size() / joints;
    for (int j = 0; j < joints; ++j) {
      Eigen::VectorXd r(N);
      for (Eigen::Index i = 0; i < N; ++i) r[i] = residual[i * joints + j];
      r.array() -= r.mean();
      const double c0 = r.squaredNorm();
      double sum = 0;
      if (c0 > 0) {
        const Eigen::Index lags = std::min<Eigen::Index>(1000, N / 4);
        for (Eigen::Index k = 1; k <= lags; ++k) {
          const double rho = r.head(N - k).dot(r.tail(N - k)) / c0;
          if (rho <= 0) break;
          sum += rho;
        }
      }
      weighted += static_cast<double>(N) * (1 + 2 * sum);
      weight += static_cast<double>(N);
    }
  }
  return weight > 0 ? std::max(1.0, weighted / weight) : 1.0;
}

Metrics evaluate(const Regression& r, int joints, const Eigen::VectorXd& phi) {
  Metrics m;
  const Eigen::VectorXd residual = r.y - r.W * phi;
  const Eigen::Index N = r.y.size() / joints;
  m.samples = static_cast<std::size_t>(N);
  m.torque_rms.resize(joints);
  m.measured_rms.resize(joints);
  for (int j = 0; j < joints; ++j) {
    double a = 0, b = 0;
    for (Eigen::Index i = 0; i < N; ++i) {
      a += residual[i * joints + j] * residual[i * joints + j];
      b += r.y[i * joints + j] * r.y[i * joints + j];
    }
    m.torque_rms[j] = std::sqrt(a / static_cast<double>(N));
    m.measured_rms[j] = std::sqrt(b / static_cast<double>(N));
  }
  const double yn = r.y.norm();
  m.relative_error = yn > 0 ? residual.norm() / yn : std::numeric_limits<double>::infinity();
  return m;
}

}  // namespace mrac::identify
