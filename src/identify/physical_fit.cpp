#include "identify/physical_fit.h"

#include "robot/pseudo_inertia.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>

namespace mrac::identify {

namespace {

using Vector10d = Eigen::Matrix<double, 10, 1>;

// pi_i = [m, h, Ixx, Ixy, Ixz, Iyy, Iyz, Izz] (inertia about the body origin) from the log-
// Cholesky parameters x = [alpha, d1, d2, d3, s12, s23, s13, t1, t2, t3]:
//   U = e^alpha [[e^d1, s12, s13, t1], [0, e^d2, s23, t2], [0, 0, e^d3, t3], [0, 0, 0, 1]],
//   J = U U^T = [[S, h], [h^T, m]],  I = tr(S) 1 - S.
template <typename T>
void log_cholesky_to_pi(const T* x, T* pi) {
  using std::exp;
  const T a = exp(x[0]);
  T U[4][4] = {{exp(x[1]), x[4], x[6], x[7]}, {T(0), exp(x[2]), x[5], x[8]}, {T(0), T(0), exp(x[3]), x[9]},
               {T(0), T(0), T(0), T(1)}};
  for (auto& row : U)
    for (T& u : row) u *= a;
  T J[4][4];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      J[i][j] = T(0);
      for (int k = std::max(i, j); k < 4; ++k) J[i][j] += U[i][k] * U[j][k];
    }
  const T tr = J[0][0] + J[1][1] + J[2][2];
  pi[0] = J[3][3];
  pi[1] = J[0][3], pi[2] = J[1][3], pi[3] = J[2][3];
  pi[4] = tr - J[0][0], pi[5] = -J[0][1], pi[6] = -J[0][2];
  pi[7] = tr - J[1][1], pi[8] = -J[1][2], pi[9] = tr - J[2][2];
}

// Residuals R phi(x) - c of the compressed regression, and the prior.
struct CompressedResidual {
  const Eigen::MatrixXd* R;    // m x m upper triangular
  const Eigen::VectorXd* c;    // m
  const Eigen::MatrixXd* K;    // r x 11 n
  const Eigen::VectorXd* x0;   // nominal log-Cholesky parameters (10 n)
  int n, r, friction;
  double prior;

  template <typename T>
  bool operator()(T const* const* blocks, T* out) const {
    const int p = 11 * n, m = r + friction;
    std::vector<T> pi(static_cast<std::size_t>(p)), phi(static_cast<std::size_t>(m));
    for (int i = 0; i < n; ++i) log_cholesky_to_pi(blocks[i], &pi[10 * i]);
    for (int i = 0; i < n; ++i) pi[10 * n + i] = blocks[n][i];  // armature, bounded below by 0
    for (int k = 0; k < r; ++k) {
      T s(0);
      for (int c2 = 0; c2 < p; ++c2)
        if ((*K)(k, c2) != 0) s += (*K)(k, c2) * pi[c2];
      phi[k] = s;
    }
    for (int k = 0; k < friction; ++k) phi[r + k] = blocks[n + 1][k];
    for (int i = 0; i < m; ++i) {
      T s = -T((*c)[i]);
      for (int k = i; k < m; ++k) s += (*R)(i, k) * phi[k];
      out[i] = s;
    }
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 10; ++k) out[m + 10 * i + k] = prior * (blocks[i][k] - (*x0)[10 * i + k]);
    // A trial step whose exponentials overflow: failed (Ceres shrinks the step), not inf, which
    // Ceres would report on stderr.
    for (int i = 0; i < m + 10 * n; ++i)
      if (!finite(out[i])) return false;
    return true;
  }

 private:
  template <typename T>
  static bool finite(const T& x) {
    using std::isfinite;  // ceres::isfinite for Jets, by argument-dependent lookup
    return isfinite(x);
  }
};

Vector10d default_body(const Vector10d& nominal) {
  // A small physical body where the description's is not one: the description's mass if
  // positive (or 0.1 kg), at the origin, with a gyration radius of 5 cm.
  const double m = nominal[0] > 0 ? nominal[0] : 0.1, k2 = 0.05 * 0.05 * m;
  Vector10d p = Vector10d::Zero();
  p[0] = m;
  p[4] = p[7] = p[9] = k2;
  return p;
}

}  // namespace

double pseudo_inertia_min_eigenvalue(const Vector10d& pi_i) {
  return mrac::pseudo_inertia_min_eigenvalue(pi_i.data());
}

Vector10d to_log_cholesky(const Vector10d& pi_i) {
  // J = U U^T with U upper triangular: the lower Cholesky factor of J with rows and columns
  // reversed, reversed back.
  const Eigen::Matrix4d J = mrac::pseudo_inertia(pi_i.data());
  const Eigen::Matrix4d P = Eigen::Matrix4d::Identity().rowwise().reverse();
  const Eigen::Matrix4d L = Eigen::LLT<Eigen::Matrix4d>(P * J * P).matrixL();
  Eigen::Matrix4d U = P * L * P;
  const double a = U(3, 3);
  U /= a;
  Vector10d x;
  x << std::log(a), std::log(U(0, 0)), std::log(U(1, 1)), std::log(U(2, 2)), U(0, 1), U(1, 2), U(0, 2), U(0, 3),
      U(1, 3), U(2, 3);
  return x;
}

Vector10d from_log_cholesky(const Vector10d& x) {
  Vector10d pi;
  log_cholesky_to_pi(x.data(), pi.data());
  return pi;
}

PhysicalFit fit_physically_consistent(const SerialChain& chain, const BaseParameters& base, const Regression& reg,
                                      const ParameterLayout& layout, const Eigen::VectorXd& nominal,
                                      const PhysicalFitOptions& options) {
  const int n = chain.dof(), r = base.rank, m = layout.size, friction = m - r;
  // Compress the regression: ||W phi - y||^2 = ||R phi - Q^T y||^2 + const, so Ceres sees m
  // residuals instead of one per sample.
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Eigen::MatrixXd(reg.W));
  const Eigen::MatrixXd R = qr.matrixQR().topRows(m).triangularView<Eigen::Upper>();
  const Eigen::VectorXd c = (qr.householderQ().adjoint() * reg.y).head(m);

  Eigen::VectorXd x0(10 * n);
  std::vector<Eigen::VectorXd> blocks;
  for (int i = 0; i < n; ++i) {
    Vector10d p = nominal.segment<10>(10 * i);
    if (!(p[0] > 0) || pseudo_inertia_min_eigenvalue(p) <= 1e-12 * std::max(1.0, p[0])) p = default_body(p);
    x0.segment<10>(10 * i) = to_log_cholesky(p);
    blocks.emplace_back(x0.segment<10>(10 * i));
  }
  Eigen::VectorXd arm(n);
  for (int i = 0; i < n; ++i) arm[i] = std::max(nominal[10 * n + i], 0.0);
  blocks.push_back(arm);
  Eigen::VectorXd fr = Eigen::VectorXd::Zero(std::max(friction, 1));
  blocks.push_back(fr);

  CompressedResidual functor{&R, &c, &base.K, &x0, n, r, friction, 0.0};
  functor.prior = options.prior_weight * std::max(R.norm() / std::sqrt(double(m)), 1e-12);
  auto* cost = new ceres::DynamicAutoDiffCostFunction<CompressedResidual, 10>(new CompressedResidual(functor));
  for (int i = 0; i < n; ++i) cost->AddParameterBlock(10);
  cost->AddParameterBlock(n);
  cost->AddParameterBlock(std::max(friction, 1));
  cost->SetNumResiduals(m + 10 * n);
  ceres::Problem problem;
  std::vector<double*> pointers;
  for (auto& b : blocks) pointers.push_back(b.data());
  problem.AddResidualBlock(cost, nullptr, pointers);
  if (friction == 0) problem.SetParameterBlockConstant(blocks.back().data());
  // A bound rather than a square: a true armature of 0 is a common optimum, where a squared
  // parametrization converges only sublinearly.
  for (int i = 0; i < n; ++i) problem.SetParameterLowerBound(blocks[static_cast<std::size_t>(n)].data(), i, 0.0);

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  // A relative decrease of the cost below 1e-6 per iteration: the torque errors are settled to
  // far more digits than they are reported with (a bound's projected steps converge slowly).
  so.function_tolerance = 1e-6;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-8;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  PhysicalFit fit;
  fit.termination = ceres::TerminationTypeToString(summary.termination_type);
  fit.iterations = static_cast<int>(summary.iterations.size()) - 1;
  fit.initial_cost = summary.initial_cost;
  fit.final_cost = summary.final_cost;
  fit.time_seconds = summary.total_time_in_seconds;
  fit.pi.resize(11 * n);
  fit.min_pseudo_inertia_eigenvalue = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const Vector10d p = from_log_cholesky(blocks[static_cast<std::size_t>(i)]);
    fit.pi.segment<10>(10 * i) = p;
    fit.min_pseudo_inertia_eigenvalue =
        std::min(fit.min_pseudo_inertia_eigenvalue, pseudo_inertia_min_eigenvalue(p) / mrac::pseudo_inertia(p.data()).trace());
    fit.bodies.push_back(body_from_parameters(p));
  }
  const Eigen::VectorXd& arm_fit = blocks[static_cast<std::size_t>(n)];
  const Eigen::VectorXd& friction_fit = blocks[static_cast<std::size_t>(n) + 1];
  for (int i = 0; i < n; ++i) fit.pi[10 * n + i] = arm_fit[i];
  fit.phi.resize(m);
  fit.phi.head(r) = base.K * fit.pi;
  for (int k = 0; k < friction; ++k) fit.phi[r + k] = friction_fit[k];
  return fit;
}

}  // namespace mrac::identify
