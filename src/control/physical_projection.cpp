#include "control/physical_projection.h"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "robot/pseudo_inertia.h"

namespace mrac {

namespace {

// The multipliers' problem is solved to this violation, relative to what a unit normal sees of
// the unconstrained update (|n . d0| <= sqrt(n^T Gamma_pi n) sqrt(d^T Gamma d)): well below the
// integrator's tolerances, far above rounding.
constexpr double kQpTolerance = 1e-10;

struct FiberBasis {
  Eigen::MatrixXd pinv;  // K+ (11 n x p)
  Eigen::MatrixXd null;  // N (11 n x (11 n - p)), orthonormal
};

FiberBasis fiber_basis(const Eigen::MatrixXd& K) {
  const Eigen::Index p = K.rows(), m = K.cols();
  if (p > m) throw std::logic_error("ChainPhysicalProjection: K has more rows than columns");
  FiberBasis f;
  Eigen::LLT<Eigen::MatrixXd> llt(K * K.transpose());
  if (llt.info() != Eigen::Success) throw std::logic_error("ChainPhysicalProjection: K is not of full row rank");
  f.pinv = K.transpose() * llt.solve(Eigen::MatrixXd::Identity(p, p));
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(K.transpose());
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(m, m);
  f.null = Q.rightCols(m - p);
  return f;
}

// Per body, then per armature, from the nominal model: a body's constraint is on the soft
// minimum of its pseudo-inertia's eigenvalues (robot/pseudo_inertia.h) with tau = kSoftness x
// the nominal smallest eigenvalue, so that it implies lambda_min >= floor; a body whose nominal
// pseudo-inertia is not positive definite (a massless link) is not constrained (scale 0). A
// large tau flattens the constraint's curvature where two eigenvalues are small (a slender link:
// 0.05 took ten times the right-hand sides on theory.md's stiff case); the layer then starts
// halfway from the floor to the soft minimum's lowest value at the nominal, v (1 - tau/v log 4).
constexpr double kSoftness = 0.5;

void floors(const Eigen::VectorXd& nominal, const Eigen::VectorXd* initial, int n, double margin,
            Eigen::VectorXd& floor, Eigen::VectorXd& start, Eigen::VectorXd& scale) {
  floor.resize(2 * n);
  start.resize(2 * n);
  scale.resize(2 * n);
  const auto value = [n](const Eigen::VectorXd& pi, int c) {
    return c < n ? pseudo_inertia_min_eigenvalue(pi.data() + 10 * c) : pi[10 * n + (c - n)];
  };
  for (int c = 0; c < 2 * n; ++c) {
    double v = value(nominal, c);
    if (initial && v > 0) v = std::min(v, std::max(value(*initial, c), 0.0));  // an estimate below the nominal
    floor[c] = margin * std::max(v, 0.0);
    start[c] = 0.5 * (floor[c] + std::max(v, 0.0) * (c < n ? 1 - kSoftness * std::log(4.0) : 1.0));  // above
    scale[c] = v > 0 ? v : c < n ? 0.0 : 1.0;  // an armature of 0 is held at >= 0
  }
}

// True when J(pi_i) - level I is positive definite, so that lambda_min > level: a 4 x 4 Cholesky
// factorization, cheaper than the eigenvalues, for the bodies far from their floors.
bool clear_of(const double* pi_i, double level) {
  Eigen::Matrix4d J = pseudo_inertia(pi_i);
  J.diagonal().array() -= level;
  return Eigen::LLT<Eigen::Matrix4d>(J).info() == Eigen::Success;
}

// The constrained value of constraint c of pi: a body's soft minimum eigenvalue, an armature.
double level(const double* pi, int n, int c, const Eigen::VectorXd& scale, double* gradient = nullptr) {
  if (c < n) return pseudo_inertia_soft_min(pi + 10 * c, kSoftness * scale[c], gradient);
  return pi[10 * n + (c - n)];
}

// The smallest (value - floor) / scale over the constraints, its index, and the supergradient
// of that constraint in pi; a body's value is its smallest pseudo-inertia eigenvalue (the lift
// asks for physical bodies, not for the projection's soft margin).
double worst(const Eigen::VectorXd& pi, int n, const Eigen::VectorXd& floor, const Eigen::VectorXd& scale, int& which,
             Eigen::VectorXd& gradient) {
  const auto value = [&](int c, double* g) {
    return c < n ? pseudo_inertia_min_eigenvalue(pi.data() + 10 * c, g) : pi[10 * n + (c - n)];
  };
  double best = std::numeric_limits<double>::infinity();
  for (int c = 0; c < 2 * n; ++c) {
    if (!(scale[c] > 0)) continue;
    const double s = (value(c, nullptr) - floor[c]) / scale[c];
    if (s < best) best = s, which = c;
  }
  gradient.setZero(pi.size());
  if (best == std::numeric_limits<double>::infinity()) return best;  // nothing is constrained
  if (which < n) {
    double g[10];
    value(which, g);
    for (int k = 0; k < 10; ++k) gradient[10 * which + k] = g[k] / scale[which];
  } else {
    gradient[10 * n + (which - n)] = 1.0 / scale[which];
  }
  return best;
}

}  // namespace

void BoundQp::reserve(int capacity) {
  M.setZero(capacity, capacity);
  L.setZero(capacity, capacity);
  for (auto* v : {&b, &l, &s, &rhs}) v->setZero(capacity);
  passive.assign(static_cast<std::size_t>(capacity), 0);
  index.assign(static_cast<std::size_t>(capacity), 0);
}

// s on the passive set P (zero elsewhere) from M_PP s_P = -b_P: Cholesky in place, with a tiny
// ridge for normals that are dependent (a body's and a box's can be).
void BoundQp::solve_passive(int k) {
  int m = 0;
  for (int a = 0; a < k; ++a)
    if (passive[static_cast<std::size_t>(a)]) index[static_cast<std::size_t>(m++)] = a;
  for (int a = 0; a < k; ++a) s[a] = 0;
  for (int i = 0; i < m; ++i) {
    const int ai = index[static_cast<std::size_t>(i)];
    for (int j = 0; j <= i; ++j) {
      double v = M(ai, index[static_cast<std::size_t>(j)]) + (i == j ? 1e-12 : 0.0);
      for (int c = 0; c < j; ++c) v -= L(i, c) * L(j, c);
      L(i, j) = i == j ? std::sqrt(std::max(v, 1e-300)) : v / L(j, j);
    }
    rhs[i] = -b[ai];
  }
  for (int i = 0; i < m; ++i) {  // L y = rhs, then L^T s = y
    for (int c = 0; c < i; ++c) rhs[i] -= L(i, c) * rhs[c];
    rhs[i] /= L(i, i);
  }
  for (int i = m - 1; i >= 0; --i) {
    for (int c = i + 1; c < m; ++c) rhs[i] -= L(c, i) * rhs[c];
    rhs[i] /= L(i, i);
    s[index[static_cast<std::size_t>(i)]] = rhs[i];
  }
}

void BoundQp::solve(int k, double tol) {
  // Started with every initially violated constraint free (Lawson and Hanson add one at a
  // time): for the mostly orthogonal normals here that is the answer after one factorization.
  for (int a = 0; a < k; ++a) l[a] = 0, passive[static_cast<std::size_t>(a)] = b[a] < -tol;
  for (int outer = 0; outer < 3 * k + 3; ++outer) {
    if (outer > 0) {  // free the most violated constraint
      int best = -1;
      double most = tol;
      for (int a = 0; a < k; ++a) {
        if (passive[static_cast<std::size_t>(a)]) continue;
        double g = b[a];
        for (int c = 0; c < k; ++c) g += M(a, c) * l[c];
        if (-g > most) most = -g, best = a;  // violated: n_a . out < t_a
      }
      if (best < 0) return;
      passive[static_cast<std::size_t>(best)] = 1;
    }
    for (int inner = 0; inner < k + 1; ++inner) {
      solve_passive(k);
      double alpha = 1;
      int blocking = -1;
      for (int a = 0; a < k; ++a)
        if (passive[static_cast<std::size_t>(a)] && s[a] <= 0) {
          const double t = l[a] / (l[a] - s[a]);
          if (t < alpha) alpha = t, blocking = a;
        }
      for (int a = 0; a < k; ++a) l[a] += alpha * (s[a] - l[a]);
      if (blocking < 0) break;
      for (int a = 0; a < k; ++a)
        if (passive[static_cast<std::size_t>(a)] && l[a] <= 0) passive[static_cast<std::size_t>(a)] = 0, l[a] = 0;
    }
  }
}

ChainPhysicalProjection::ChainPhysicalProjection(const Eigen::MatrixXd& K, const Eigen::VectorXd& nominal_pi,
                                                 const Eigen::VectorXd& initial_pi, const Eigen::VectorXd& gamma,
                                                 const ProjectionSpec& box, double margin)
    : K_(K), lower_(box.lower), upper_(box.upper), delta_(box.delta), gamma_(gamma) {
  const Eigen::Index p = K.rows(), m = K.cols();
  n_ = static_cast<int>(m / 11);
  if (m != 11 * n_ || nominal_pi.size() != m || gamma.size() != p || box.lower.size() != p)
    throw std::logic_error("ChainPhysicalProjection: sizes do not match");
  const FiberBasis f = fiber_basis(K);
  G_ = f.pinv * gamma.asDiagonal();
  const Eigen::MatrixXd range = G_ * f.pinv.transpose();
  const double c = p > 0 ? range.trace() / static_cast<double>(p) : 0.0;
  gamma_pi_ = range + c * f.null * f.null.transpose();
  if (initial_pi.size() != m) throw std::logic_error("ChainPhysicalProjection: sizes do not match");
  floors(nominal_pi, &initial_pi, n_, margin, floor_, start_, scale_);
  const Eigen::Index most = p + 2 * n_;
  normal_.setZero(m, most);
  gnormal_.setZero(m, most);
  target_.setZero(most);
  metric_.setZero(most);
  rate0_.setZero(most);
  support_.assign(static_cast<std::size_t>(most), -1);
  width_.assign(static_cast<std::size_t>(most), 0);
  qp_.reserve(static_cast<int>(most));
  d0_.setZero(m);
  theta_.setZero(p);
}

double ChainPhysicalProjection::body_softness(int i) const { return kSoftness * scale_[i]; }

void ChainPhysicalProjection::base(const double* pi, Eigen::VectorXd& theta) const {
  theta.noalias() = K_ * Eigen::Map<const Eigen::VectorXd>(pi, K_.cols());
}

void ChainPhysicalProjection::rate(const double* pi, const Eigen::VectorXd& theta, const Eigen::VectorXd& d,
                                   double* dpi) {
  const Eigen::Index m = K_.cols();
  Eigen::Map<Eigen::VectorXd> out(dpi, m);
  d0_.noalias() = G_ * d;  // the unconstrained update: K d0 = Gamma d
  out = d0_;
  active_ = 0;
  // eq. (16)'s box: the outward rate of theta_j scaled by 1 - overshoot / delta (the normal is
  // -+k_j, Gamma_pi times it -+G's column j, its metric Gamma_jj).
  for (Eigen::Index j = 0; j < K_.rows(); ++j) {
    if (!(gamma_[j] > 0)) continue;  // not adapted: its rate is 0 whatever else acts
    const double rate0 = gamma_[j] * d[j];
    const bool up = theta[j] >= upper_[j], down = theta[j] <= lower_[j];
    if (!up && !down) continue;
    const double sign = up ? -1.0 : 1.0;  // the inward normal is sign k_j

    const double f = up ? (theta[j] - upper_[j]) / delta_[j] : (lower_[j] - theta[j]) / delta_[j];
    const double target = (1 - f) * (up ? std::max(rate0, 0.0) : std::min(rate0, 0.0));
    gnormal_.col(active_) = sign * G_.col(j);
    target_[active_] = sign * target;
    metric_[active_] = gamma_[j];
    rate0_[active_] = sign * rate0;  // n . d0 = sign k_j^T K+ Gamma d
    support_[active_] = -1;          // dense, and Gamma_pi-orthogonal to every other box's
    ++active_;
  }
  double g[10];
  for (int c = 0; c < 2 * n_; ++c) {
    if (!(scale_[c] > 0)) continue;
    if (c < n_ && clear_of(pi + 10 * c, start_[c] + kSoftness * scale_[c] * std::log(4.0))) continue;
    const double value = level(pi, n_, c, scale_, g);  // value and gradient from one eigensolve
    if (start_[c] > floor_[c] ? value >= start_[c] : value > floor_[c]) continue;
    auto normal = normal_.col(active_);
    normal.setZero();
    if (c < n_) {
      for (int k = 0; k < 10; ++k) normal[10 * c + k] = g[k];
    } else {
      normal[10 * n_ + (c - n_)] = 1.0;
    }
    auto gn = gnormal_.col(active_);
    if (c < n_) gn.noalias() = gamma_pi_.middleCols<10>(10 * c) * normal.segment<10>(10 * c);
    else gn = gamma_pi_.col(10 * n_ + (c - n_));
    const double metric = normal.dot(gn);
    if (!(metric > 0)) continue;  // not adapted in any direction that changes it
    const double f = value <= floor_[c] ? 1.0 : (start_[c] - value) / (start_[c] - floor_[c]);
    rate0_[active_] = normal.dot(d0_);
    target_[active_] = (1 - f) * std::min(rate0_[active_], 0.0);
    metric_[active_] = metric;
    support_[active_] = c < n_ ? 10 * c : 10 * n_ + (c - n_);
    width_[active_] = c < n_ ? 10 : 1;
    ++active_;
  }
  if (active_ == 0) return;
  const double reference = std::sqrt(d.dot(gamma_.cwiseProduct(d)));
  if (!(reference > 0)) return;
  // The projection in the Gamma_pi^-1 metric onto {n_a . out >= t_a}: out = d0 + sum l_a gn_a
  // with multipliers l >= 0 from the bound-constrained dual, each constraint scaled to a unit
  // metric and the update's size.
  const int k = active_;
  for (int a = 0; a < k; ++a) {
    const double sa = std::sqrt(metric_[a]);
    for (int b = 0; b <= a; ++b) {
      double v = a == b ? metric_[a] : 0.0;  // two boxes: Gamma_pi-orthogonal
      const int sparse = support_[a] >= 0 ? a : support_[b] >= 0 ? b : -1, other = sparse == a ? b : a;
      if (sparse >= 0)  // a body's or an armature's normal has 10 or 1 entries
        v = normal_.col(sparse).segment(support_[sparse], width_[sparse])
                .dot(gnormal_.col(other).segment(support_[sparse], width_[sparse]));
      qp_.M(a, b) = qp_.M(b, a) = v / (sa * std::sqrt(metric_[b]));
    }
    qp_.b[a] = (rate0_[a] - target_[a]) / (sa * reference);
  }
  qp_.solve(k, kQpTolerance);
  for (int a = 0; a < k; ++a)
    if (qp_.l[a] > 0) out += (qp_.l[a] * reference / std::sqrt(metric_[a])) * gnormal_.col(a);
}

bool ChainPhysicalProjection::admissible(const double* pi, double tol) {
  for (int c = 0; c < 2 * n_; ++c)
    if (scale_[c] > 0 && level(pi, n_, c, scale_) < floor_[c] - tol * scale_[c]) return false;
  Eigen::VectorXd& theta = theta_;  // scratch: called per sample by the discrete controller
  theta.noalias() = K_ * Eigen::Map<const Eigen::VectorXd>(pi, K_.cols());
  for (Eigen::Index j = 0; j < theta.size(); ++j)
    if (theta[j] < lower_[j] - delta_[j] * (1 + tol) || theta[j] > upper_[j] + delta_[j] * (1 + tol)) return false;
  return true;
}

PhysicalLift lift_to_physical(const Eigen::MatrixXd& K, const Eigen::VectorXd& nominal_pi, const Eigen::VectorXd& theta,
                              double margin) {
  const int n = static_cast<int>(K.cols() / 11);
  const FiberBasis f = fiber_basis(K);
  const Eigen::VectorXd theta_n = K * nominal_pi;
  const double s = theta_n.squaredNorm() > 0 ? theta.dot(theta_n) / theta_n.squaredNorm() : 1.0;
  PhysicalLift lift;
  const Eigen::VectorXd start_pi = s * nominal_pi + f.pinv * (theta - s * theta_n);
  Eigen::VectorXd floor, start, scale, gradient;
  floors(nominal_pi, nullptr, n, 0.0, floor, start, scale);  // floors 0: margins relative to the nominal
  for (int j = 0; j < n; ++j)
    if (!(nominal_pi[10 * n + j] > 0)) scale[n + j] = 0;  // a nominal armature of 0: only >= 0, checked below
  // Projected supergradient ascent of the worst relative margin along the fiber (concave: each
  // is a soft minimum eigenvalue of a matrix linear in pi, or an armature), until every body is
  // at twice the margin's share of its nominal value; the best point is kept.
  Eigen::VectorXd pi = start_pi;
  int which = 0;
  double value = worst(pi, n, floor, scale, which, gradient), best = value;
  lift.pi = pi;
  for (int it = 0; it < 2000 && value < 2 * margin; ++it) {
    const Eigen::VectorXd step = f.null * (f.null.transpose() * gradient);
    if (step.squaredNorm() == 0) break;  // the worst constraint cannot move along the fiber
    const double length = (2 * margin - value) / step.squaredNorm();  // Polyak's step
    pi += std::min(length, 0.5 / std::sqrt(step.squaredNorm())) * step;
    value = worst(pi, n, floor, scale, which, gradient);
    if (value > best) best = value, lift.pi = pi;
  }
  // (K+'s rounding leaves an armature of 0 at about -1e-17 of the parameters' size.)
  const double rounding = 1e-12 * std::max(1.0, nominal_pi.cwiseAbs().maxCoeff());
  for (int j = 0; j < n && best > 0; ++j)
    if (!(nominal_pi[10 * n + j] > 0) && lift.pi[10 * n + j] < -rounding) {
      lift.armature = j, lift.value = start_pi[10 * n + j], lift.pi = start_pi;
      return lift;
    }
  if (!(best > 0)) {  // report the starting point's worst
    worst(start_pi, n, floor, scale, which, gradient);
    lift.value = which < n ? pseudo_inertia_min_eigenvalue(start_pi.data() + 10 * which) : start_pi[10 * n + which - n];
    (which < n ? lift.body : lift.armature) = which < n ? which : which - n;
    lift.pi = start_pi;
  }
  return lift;
}

}  // namespace mrac
