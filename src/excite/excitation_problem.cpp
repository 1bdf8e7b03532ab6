#include "excite/excitation_problem.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <random>
#include <cstdlib>

#include "common/error.h"
#include "config/design.h"
#include "identify/log_data.h"
#include "robot/robot_model.h"

namespace mrac::excite {

namespace {

// The grid is cut into this many chunks whatever the thread count, and their information
// matrices are summed in chunk order: the objective, and so the optimizer's path, does not
// depend on how many threads computed it.
constexpr int kChunks = 8;
// Below this relative eigenvalue the column-scaled information matrix counts as singular: its
// condition number is then reported as infinite and the objective sees 1e8 (sqrt of 1e16).
constexpr double kSingularEigenvalue = 1e-16;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Bisections of the common amplitude factor that makes a candidate torque-feasible: 2^-10, a
// tenth of a per cent of amplitude, is far below what changes the criterion's ranking.
constexpr int kAmplitudeBisections = 10;

// The largest alpha in [0, 1] with ok(alpha), by bisection, for an ok that holds at 0 (at rest
// at q0: checked at construction) and not at 1. Feasible: the lower end is returned.
template <typename F>
double largest_feasible_amplitude(F&& ok, int bisections) {
  double lo = 0, hi = 1;
  for (int k = 0; k < bisections; ++k) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? lo : hi) = mid;
  }
  return lo;
}

std::unique_ptr<RobotModel> model_of(const Design& d) {
  try {
    return make_robot_model(d.robot);
  } catch (const InputError& e) {
    throw InputError(d.source + ": " + e.where(), e.rule());
  }
}

// Grid over one period: t_i = i T / M, i < M (t = T is t = 0 again).
Eigen::VectorXd period_grid(double period, int points) {
  Eigen::VectorXd t(points);
  for (int i = 0; i < points; ++i) t[i] = period * i / points;
  return t;
}

}  // namespace

// W rows of one sample go to the block of their joint, so that the information matrix is
// accumulated per joint (G_j = W_j^T W_j): the unweighted sum serves the condition number, the
// sum weighted by 1 / torque_noise_j^2 the D-optimal criterion, at the cost of one of them.
struct ExcitationWorkspace::Chunk {
  std::unique_ptr<RobotModel> model;
  Eigen::Index begin = 0, end = 0;  // grid rows
  identify::RowMatrix rows;         // n x m, one sample
  std::vector<identify::RowMatrix> W;  // per joint: (end - begin) x m
  std::vector<Eigen::MatrixXd> G;      // per joint: m x m (lower triangle)
  Eigen::MatrixXd Y;
  Eigen::VectorXd q, qd, qdd, tau, tau_max;
  std::vector<double> spacer;
};

ExcitationWorkspace::ExcitationWorkspace(const ExcitationProblem& p) {
  const Eigen::Index M = p.grid_.size();
  const int n = p.n_, m = p.layout_.size;
  for (int c = 0; c < kChunks; ++c) {
    auto chunk = std::make_unique<Chunk>();
    chunk->model = make_robot_model(p.design_.robot);
    chunk->begin = M * c / kChunks;
    chunk->end = M * (c + 1) / kChunks;
    chunk->rows.resize(n, m);
    for (int j = 0; j < n; ++j) {
      const auto k = static_cast<Eigen::Index>(p.active_[static_cast<std::size_t>(j)].size());
      chunk->W.emplace_back(chunk->end - chunk->begin, k);
      chunk->G.emplace_back(k, k);
    }
    chunk->Y.resize(n, p.layout_.theta_count);
    for (auto* v : {&chunk->q, &chunk->qd, &chunk->qdd, &chunk->tau, &chunk->tau_max}) v->resize(n);
    // 4 KiB allocated last keeps the next chunk's small buffers off this chunk's cache lines.
    chunk->spacer.resize(512);
    chunks_.push_back(std::move(chunk));
  }
  G_.resize(m, m);
  Gw_.resize(m, m);
  for (const auto& cols : p.active_) Gj_.emplace_back(cols.size(), cols.size());
}

ExcitationWorkspace::~ExcitationWorkspace() = default;

ExcitationProblem::ExcitationProblem(const Design& design, const ExciteSpec& spec, const identify::IdentifySpec& identify)
    : design_(design), spec_(spec), identify_(identify), series_(spec.harmonics, spec.period) {
  model_ = model_of(design);
  n_ = model_->dof();
  const int p = model_->num_parameters();
  if (design.robot.chain)
    for (int j = 0; j < n_; ++j)
      if (identify.armature[static_cast<std::size_t>(j)])
        fail(design.source + ": identify.armature",
             "a serial chain's armatures are among its base parameters already; leave identify.armature off");
  layout_ = identify::make_layout(n_, p, identify);
  theta_ = design.robot.theta;
  if (theta_.size() != p)
    fail(design.source + ": robot.theta",
         "is needed by mrac excite to predict the torque along the trajectory (give theta or physical)");
  threads_ = spec.threads > 0 ? spec.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads_ = std::min(threads_, kChunks);
  // Below about 1e5 multiply-adds of regressor rows per evaluation a second thread costs more
  // (its start, ~60 us here) than it saves (the real two-link arm: 4e4).
  if (static_cast<double>(n_) * layout_.size * spec.grid_points < 1e5) threads_ = 1;
  find_active_columns();
  grid_ = period_grid(spec.period, spec.grid_points);
  series_.matrices(grid_, Pq_, Pqd_, Pqdd_);
  torque_limited_ = (spec.limits.torque.array() < kInf).any();
  // At rest at q0 the torque is g(q0) (plus nothing: friction vanishes at zero velocity).
  SampledTrajectory rest;
  rest.t = Eigen::VectorXd::Zero(1);
  rest.q = spec.q0.transpose();
  rest.qd = Eigen::MatrixXd::Zero(1, n_);
  rest.qdd = Eigen::MatrixXd::Zero(1, n_);
  const Eigen::MatrixXd hold = torque(rest);
  for (int j = 0; j < n_; ++j)
    if (std::abs(hold(0, j)) >= spec.limits.torque[j])
      fail(design.source + ": excite.q0[" + std::to_string(j) + "]",
           "holding the arm at rest at q0 already needs |tau| = " + format_number(std::abs(hold(0, j))) +
               " N m on joint " + std::to_string(j + 1) + ", at or beyond its torque limit " +
               format_number(spec.limits.torque[j]) + " N m (" + spec.limits.torque_source +
               "): no trajectory from q0 is feasible");
}

ExcitationProblem::~ExcitationProblem() = default;

void ExcitationProblem::find_active_columns() {
  // A serial chain's joint j feels only the bodies beyond it, and friction columns belong to one
  // joint: most of each joint's row is structurally zero (exactly 0.0, never computed). Columns
  // that are zero at 16 random states inside the limits are zero everywhere; the information
  // matrix is accumulated on the others only (a fourth of the flops for a 7-joint arm). The
  // oracle test compares the result with identify's full regression.
  const int m = layout_.size;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::vector<bool>> used(static_cast<std::size_t>(n_), std::vector<bool>(static_cast<std::size_t>(m), false));
  identify::RowMatrix rows(n_, m);
  Eigen::MatrixXd Y(n_, layout_.theta_count);
  Eigen::VectorXd q(n_), qd(n_), qdd(n_);
  const ExciteLimits& l = spec_.limits;
  for (int k = 0; k < 16; ++k) {
    for (int j = 0; j < n_; ++j) {
      q[j] = l.q_min[j] + u(rng) * (l.q_max[j] - l.q_min[j]);
      qd[j] = (2 * u(rng) - 1) * l.qdot[j];
      qdd[j] = (2 * u(rng) - 1) * l.qddot[j];
    }
    identify::regression_rows(*model_, layout_, identify_.friction, q, qd, qdd, Y, rows);
    for (int j = 0; j < n_; ++j)
      for (int c = 0; c < m; ++c)
        if (rows(j, c) != 0) used[static_cast<std::size_t>(j)][static_cast<std::size_t>(c)] = true;
  }
  active_.assign(static_cast<std::size_t>(n_), {});
  for (int j = 0; j < n_; ++j)
    for (int c = 0; c < m; ++c)
      if (used[static_cast<std::size_t>(j)][static_cast<std::size_t>(c)]) active_[static_cast<std::size_t>(j)].push_back(c);
}

Eigen::MatrixXd ExcitationProblem::coefficients(const Eigen::VectorXd& z) const {
  const int F = series_.free_variables();
  Eigen::MatrixXd C(series_.coefficients(), n_);
  for (int j = 0; j < n_; ++j) C.col(j) = series_.null_basis() * z.segment(j * F, F);
  return C;
}

namespace {

// The largest factor <= 1 that keeps one joint's motion (q - q0, qdot, qddot: columns of the
// joint over the samples) within its limits.
double kinematic_factor(const ExciteLimits& l, const Eigen::VectorXd& q0, int j, const Eigen::Ref<const Eigen::VectorXd>& dq,
                        const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& qdd) {
  double s = 1;
  const double up = dq.maxCoeff(), down = -dq.minCoeff();
  if (up > 0) s = std::min(s, (l.q_max[j] - q0[j]) / up);
  if (down > 0) s = std::min(s, (q0[j] - l.q_min[j]) / down);
  const double v = qd.cwiseAbs().maxCoeff(), a = qdd.cwiseAbs().maxCoeff();
  if (v > 0) s = std::min(s, l.qdot[j] / v);
  if (a > 0) s = std::min(s, l.qddot[j] / a);
  // A relative 1e-12 inside: the rounding of s times the extreme value never crosses the limit.
  return s * (1 - 1e-12);
}

}  // namespace

Eigen::MatrixXd ExcitationProblem::kinematic_scaled(const Eigen::MatrixXd& coefficients, const Eigen::VectorXd& times) const {
  Eigen::MatrixXd Pq, Pqd, Pqdd;
  series_.matrices(times, Pq, Pqd, Pqdd);
  const Eigen::MatrixXd dQ = Pq * coefficients, Qd = Pqd * coefficients, Qdd = Pqdd * coefficients;
  Eigen::MatrixXd C = coefficients;
  for (int j = 0; j < n_; ++j) C.col(j) *= kinematic_factor(spec_.limits, spec_.q0, j, dQ.col(j), Qd.col(j), Qdd.col(j));
  return C;
}

CandidateValue ExcitationProblem::evaluate(const Eigen::VectorXd& z, ExcitationWorkspace& ws) const {
  return evaluate_coefficients(coefficients(z), ws);
}

CandidateValue ExcitationProblem::evaluate_coefficients(const Eigen::MatrixXd& C0, ExcitationWorkspace& ws) const {
  ws.Q_.noalias() = Pq_ * C0;
  ws.Qd_.noalias() = Pqd_ * C0;
  ws.Qdd_.noalias() = Pqdd_ * C0;
  for (int j = 0; j < n_; ++j) {
    const double s = kinematic_factor(spec_.limits, spec_.q0, j, ws.Q_.col(j), ws.Qd_.col(j), ws.Qdd_.col(j));
    ws.Q_.col(j) *= s;
    ws.Qd_.col(j) *= s;
    ws.Qdd_.col(j) *= s;
  }
  auto run_chunk = [&](ExcitationWorkspace::Chunk& c) {
    c.tau_max.setZero();
    for (Eigen::Index i = c.begin; i < c.end; ++i) {
      c.q = spec_.q0 + ws.Q_.row(i).transpose();
      c.qd = ws.Qd_.row(i).transpose();
      c.qdd = ws.Qdd_.row(i).transpose();
      identify::regression_rows(*c.model, layout_, identify_.friction, c.q, c.qd, c.qdd, c.Y, c.rows);
      for (int j = 0; j < n_; ++j) {
        const std::vector<int>& cols = active_[static_cast<std::size_t>(j)];
        auto out = c.W[static_cast<std::size_t>(j)].row(i - c.begin);
        for (std::size_t a = 0; a < cols.size(); ++a) out[static_cast<Eigen::Index>(a)] = c.rows(j, cols[a]);
      }
      if (torque_limited_) {
        c.tau.noalias() = c.Y * theta_;
        for (int j = 0; j < n_; ++j) {
          c.tau_max[j] = std::max(c.tau_max[j], std::abs(c.tau[j] + plant_friction(design_.robot, j, c.qd[j])));
        }
      }
    }
    for (int j = 0; j < n_; ++j) {
      Eigen::MatrixXd& G = c.G[static_cast<std::size_t>(j)];
      G.setZero();
      G.selfadjointView<Eigen::Lower>().rankUpdate(c.W[static_cast<std::size_t>(j)].transpose());
    }
  };
  for_chunks(ws, run_chunk);
  // Torque scaling: only a candidate that exceeds a limit at full amplitude pays for the
  // bisection and a second pass (most do not when the kinematic limits bind first).
  double alpha = 1;
  if (torque_limited_ && spec_.torque_scaling) {
    double worst = 0;
    for (const auto& c : ws.chunks_) worst = std::max(worst, c->tau_max.cwiseQuotient(spec_.limits.torque).maxCoeff());
    if (worst > 1) {
      alpha = torque_feasible_amplitude(ws);
      ws.Q_ *= alpha;
      ws.Qd_ *= alpha;
      ws.Qdd_ *= alpha;
      for_chunks(ws, run_chunk);
    }
  }
  ws.G_.setZero();
  ws.Gw_.setZero();
  Eigen::VectorXd tau_max = Eigen::VectorXd::Zero(n_);
  for (const auto& c : ws.chunks_) tau_max = tau_max.cwiseMax(c->tau_max);
  for (int j = 0; j < n_; ++j) {
    // The joint's compact block, summed over chunks in their order, then scattered: the
    // columns are ascending, so the lower triangle lands in the lower triangle.
    const std::vector<int>& cols = active_[static_cast<std::size_t>(j)];
    Eigen::MatrixXd& Gj = ws.Gj_[static_cast<std::size_t>(j)];
    Gj.setZero();
    for (const auto& c : ws.chunks_) Gj += c->G[static_cast<std::size_t>(j)];
    const double w = 1 / (spec_.torque_noise[j] * spec_.torque_noise[j]);
    for (std::size_t b = 0; b < cols.size(); ++b)
      for (std::size_t a = b; a < cols.size(); ++a) {
        const double g = Gj(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
        ws.G_(cols[a], cols[b]) += g;
        ws.Gw_(cols[a], cols[b]) += w * g;
      }
  }
  ws.G_ = ws.G_.selfadjointView<Eigen::Lower>();
  ws.Gw_ = ws.Gw_.selfadjointView<Eigen::Lower>();
  const int m = layout_.size;

  CandidateValue v;
  v.torque_ratio = Eigen::VectorXd::Zero(n_);
  double penalty = 0;
  v.feasible = true;
  for (int j = 0; j < n_; ++j) {
    if (spec_.limits.torque[j] < kInf) v.torque_ratio[j] = tau_max[j] / spec_.limits.torque[j];
    const double excess = std::max(0.0, v.torque_ratio[j] - 1);
    if (excess > 0) v.feasible = false;
    penalty += excess * excess;
  }
  double log_condition = 0.5 * std::log(1 / kSingularEigenvalue);
  v.condition_number = kInf;
  const Eigen::VectorXd d = ws.G_.diagonal();
  if ((d.array() > 0).all()) {
    const Eigen::VectorXd s = d.cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd Gs = s.asDiagonal() * ws.G_ * s.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Gs, Eigen::EigenvaluesOnly);
    const double top = eig.eigenvalues().maxCoeff(), bottom = eig.eigenvalues().minCoeff();
    if (bottom > kSingularEigenvalue * top) v.condition_number = std::sqrt(top / bottom);
    log_condition = 0.5 * std::log(top / std::max(bottom, kSingularEigenvalue * top));
    if (spec_.smoothing > 0) {
      // 0.5 log of (power mean of order p of lambda) / (power mean of order -p): tends to
      // 0.5 log(lambda_max / lambda_min) as p grows, smooth for finite p (docs/excitation.md).
      const double p = spec_.smoothing;
      const Eigen::ArrayXd l = eig.eigenvalues().array().max(kSingularEigenvalue * top) / top;
      log_condition = 0.5 * (std::log(l.pow(p).mean()) / p + std::log(l.pow(-p).mean()) / p);
    }
  }
  Eigen::LLT<Eigen::MatrixXd> llt(ws.Gw_);
  v.log_det = llt.info() == Eigen::Success ? 2 * llt.matrixLLT().diagonal().array().log().sum() : -kInf;
  if (spec_.criterion == "d_optimal")
    v.criterion = std::isfinite(v.log_det) ? -v.log_det / m : 1e3;  // far above any regular candidate's
  else
    v.criterion = log_condition;
  v.objective = v.criterion + spec_.torque_penalty * penalty;
  v.amplitude = alpha;
  return v;
}

template <typename F>
void ExcitationProblem::for_chunks(ExcitationWorkspace& ws, F&& run_chunk) const {
  // Thread t takes a contiguous range of chunks: their scratch was allocated one after the other,
  // and interleaved chunks on two threads share cache lines (false sharing halves the speed).
  auto range = [&](int t) {
    for (int c = kChunks * t / threads_; c < kChunks * (t + 1) / threads_; ++c) run_chunk(*ws.chunks_[static_cast<std::size_t>(c)]);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads_; ++t) pool.emplace_back(range, t);
  range(0);
  for (auto& th : pool) th.join();
}

double ExcitationProblem::torque_ratio(ExcitationWorkspace& ws, double alpha) const {
  for_chunks(ws, [&](ExcitationWorkspace::Chunk& c) {
    c.tau_max.setZero();
    for (Eigen::Index i = c.begin; i < c.end; ++i) {
      c.q = spec_.q0 + alpha * ws.Q_.row(i).transpose();
      c.qd = alpha * ws.Qd_.row(i).transpose();
      c.qdd = alpha * ws.Qdd_.row(i).transpose();
      c.model->regressor(c.q, c.qd, c.qdd, c.Y);
      c.tau.noalias() = c.Y * theta_;
      for (int j = 0; j < n_; ++j) {
        const double t = c.tau[j] + plant_friction(design_.robot, j, c.qd[j]);
        c.tau_max[j] = std::max(c.tau_max[j], std::abs(t) / spec_.limits.torque[j]);
      }
    }
  });
  double worst = 0;
  for (const auto& c : ws.chunks_) worst = std::max(worst, c->tau_max.maxCoeff());
  return worst;
}

double ExcitationProblem::torque_feasible_amplitude(ExcitationWorkspace& ws) const {
  return largest_feasible_amplitude([&](double alpha) { return torque_ratio(ws, alpha) <= 1; }, kAmplitudeBisections);
}

Eigen::MatrixXd ExcitationProblem::torque(const SampledTrajectory& s) const {
  const Eigen::Index N = s.t.size();
  Eigen::MatrixXd tau(N, n_), Y(n_, model_->num_parameters());
  Eigen::VectorXd q(n_), qd(n_), qdd(n_);
  for (Eigen::Index i = 0; i < N; ++i) {
    q = s.q.row(i).transpose();
    qd = s.qd.row(i).transpose();
    qdd = s.qdd.row(i).transpose();
    model_->regressor(q, qd, qdd, Y);
    tau.row(i) = (Y * theta_).transpose();
    for (int j = 0; j < n_; ++j) tau(i, j) += plant_friction(design_.robot, j, qd[j]);
  }
  return tau;
}

LimitReport ExcitationProblem::limits(const SampledTrajectory& s, const Eigen::MatrixXd& tau) const {
  const ExciteLimits& l = spec_.limits;
  LimitReport r;
  r.q_min = s.q.colwise().minCoeff().transpose();
  r.q_max = s.q.colwise().maxCoeff().transpose();
  r.qdot = s.qd.cwiseAbs().colwise().maxCoeff().transpose();
  r.qddot = s.qdd.cwiseAbs().colwise().maxCoeff().transpose();
  r.torque = tau.cwiseAbs().colwise().maxCoeff().transpose();
  r.margin_q_min = r.q_min - l.q_min;
  r.margin_q_max = l.q_max - r.q_max;
  r.margin_qdot = l.qdot - r.qdot;
  r.margin_qddot = l.qddot - r.qddot;
  r.margin_torque = l.torque - r.torque;
  for (const Eigen::VectorXd* m : {&r.margin_q_min, &r.margin_q_max, &r.margin_qdot, &r.margin_qddot, &r.margin_torque})
    if ((m->array() < 0).any()) r.feasible = false;
  return r;
}

Eigen::MatrixXd ExcitationProblem::finalize(const Eigen::MatrixXd& coefficients, const Eigen::VectorXd& times) const {
  const Eigen::MatrixXd C = kinematic_scaled(coefficients, times);
  auto torque_ok = [&](double alpha) {
    const Eigen::MatrixXd tau = torque(sample(series_, spec_.q0, alpha * C, times));
    for (int j = 0; j < n_; ++j)
      if (tau.col(j).cwiseAbs().maxCoeff() > spec_.limits.torque[j]) return false;
    return true;
  };
  if (!torque_limited_ || torque_ok(1)) return C;
  return largest_feasible_amplitude(torque_ok, 30) * C;  // 1e-9 relative in amplitude
}

Information ExcitationProblem::information(const SampledTrajectory& s, double samples) const {
  identify::ProcessedLog log;
  log.t = s.t;
  log.q = s.q;
  log.qd = s.qd;
  log.qdd = s.qdd;
  log.tau = Eigen::MatrixXd::Zero(s.t.size(), n_);
  identify::Regression r = identify::build_regression(*model_, layout_, identify_.friction, log);
  Information info;
  info.samples = samples;
  const identify::Excitation e = identify::analyze_excitation(identify::least_squares(r), layout_.names);
  info.condition_number = e.condition_number;
  // Weighted by the torque noise: rows of joint j divided by its std.
  for (Eigen::Index i = 0; i < r.W.rows(); ++i) r.W.row(i) /= spec_.torque_noise[i % n_];
  const identify::LeastSquares ls = identify::least_squares(r);
  const double scale = samples / static_cast<double>(s.t.size());  // rows stand for this many samples each
  const int m = layout_.size;
  const Eigen::VectorXd diag = ls.R.diagonal().cwiseAbs();
  if ((diag.array() <= 1e-12 * diag.maxCoeff()).any()) {
    info.log_det = -kInf;
    info.predicted_std = Eigen::VectorXd::Constant(m, kInf);
    return info;
  }
  // F = scale S R^T R S (R of the column-scaled weighted W): std_k = |row k of R^-1| / S_k / sqrt(scale).
  const Eigen::MatrixXd Rinv = ls.R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(m, m));
  info.predicted_std = Rinv.rowwise().norm().cwiseQuotient(ls.scales) / std::sqrt(scale);
  info.log_det = 2 * diag.array().log().sum() + 2 * ls.scales.array().log().sum() + m * std::log(scale);
  return info;
}

Eigen::VectorXd ExcitationProblem::viscous_std_floor(double samples) const {
  Eigen::VectorXd floor = Eigen::VectorXd::Constant(n_, std::numeric_limits<double>::quiet_NaN());
  for (int j = 0; j < n_; ++j) {
    if (layout_.viscous[static_cast<std::size_t>(j)] < 0) continue;
    const double V = spec_.limits.qdot[j];
    // The viscous column's residual against the others is at most its distance to (V/2) times
    // the Coulomb column, which is at most B per sample for |qdot| <= V.
    const double B = layout_.coulomb[static_cast<std::size_t>(j)] >= 0 ? V * (1 - identify_.friction.sign(V) / 2) : V;
    floor[j] = spec_.torque_noise[j] / (std::sqrt(samples) * B);
  }
  return floor;
}

}  // namespace mrac::excite
