#include "control/physical_projection.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "control/controller.h"
#include "robot/chain_model.h"
#include "robot/pseudo_inertia.h"

namespace mrac {

namespace {

// The multipliers' problem is solved to this violation, relative to what a unit normal sees of
// the unconstrained update (|n . d0| <= sqrt(n^T Gamma_pi n) sqrt(d^T Gamma d)): well below the
// integrator's tolerances, far above rounding.
constexpr double kQpTolerance = 1e-10;

// project(): rounds of cuts, and the cuts' targets above their floors, relative to the nominal
// scale. A cut along a body's eigenvector misses by the second order of the rotation the
// projection causes; aimed a millionth above the floor, the rounds crept onto it from outside
// (5.6 a sample and 37 fallbacks in 5000 on the open-loop ramp of test
// Runtime.ASevenJointEstimateIsPhysicalAfterEverySampleOfAnOpenLoopRampWithoutFallingBack), so a
// body's cut aims a thousandth above (2.5 rounds, none): the floor moves by 1 % of itself at the
// default margin, and the result is in the set and no farther than the nearest point of the set
// with that raised floor (docs/theory.md, "A body's cuts aim a thousandth"). Bodies shrunk to
// 2-9 % of their size take up to 3 rounds (test
// ChainPhysicalProjection.ProjectsOntoTheNearestPhysicalPoint prints it). An armature's cut is
// exact (linear), a millionth above its floor; a box's cut is as far inside its reach, a
// millionth of delta: on the plane itself, the multipliers' tolerance (relative to the largest
// violation) could leave it unmet by more than the box's trigger.
constexpr int kCutRounds = 12;
constexpr double kBodySlack = 1e-3;
constexpr double kCutSlack = 1e-6;
// The bound on one project()'s QP work: solves with the passive set, each refactoring from its
// first change. The UR5 slow ramp of `bench --benchmark_filter=runtime_worst` stays within it
// (no fallback: test Runtime.AChainsEstimateIsPhysicalAfterEverySampleOfASlowRamp).
constexpr int kFactorizations = 96;
// A body below its floor is cut along every eigenvector whose eigenvalue is within this fraction
// of its scale above the floor, not only those below it: of two nearly equal eigenvalues the
// eigenvectors turn within their plane at the next point, and a cut along one alone misses the
// other by the square of that turn (rounds that gained a factor of 4 each).
constexpr double kNearFloor = 0.1;
// A constraint's normal is dependent on the passive ones when its pivot in M_PP's Cholesky
// factor (the squared sine of its angle to their span, M having a unit diagonal) is below this:
// an angle of 1e-4 rad, where a solve would amplify rounding by 1e8.
constexpr double kDependent = 1e-8;
// The bisection's steps: the segment's 2^-30.
constexpr int kBisections = 30;
// An armature's cut is triggered below its floor by more than this fraction of its scale: an
// armature of 0 that rounding leaves at -1e-17 must not restart the integration.
constexpr double kTrigger = 1e-12;
// A box cut's trigger beyond [a - delta, b + delta], relative to delta: above rounding, so that a
// box met by an earlier cut is not cut again.
constexpr double kBoxTolerance = 1e-9;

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

// Per body, then per armature, from the nominal model: floor = margin x v, v the smaller of the
// nominal and the initial value (a body's lambda_min, an armature), scale = v. A body whose
// nominal pseudo-inertia is not positive definite (a massless link) is not constrained (scale 0);
// an armature of 0 is held at >= 0 (scale 1).
void floors(const Eigen::VectorXd& nominal, const Eigen::VectorXd* initial, int n, double margin,
            Eigen::VectorXd& floor, Eigen::VectorXd& scale) {
  floor.resize(2 * n);
  scale.resize(2 * n);
  const auto value = [n](const Eigen::VectorXd& pi, int c) {
    return c < n ? pseudo_inertia_min_eigenvalue(pi.data() + 10 * c) : pi[10 * n + (c - n)];
  };
  for (int c = 0; c < 2 * n; ++c) {
    double v = value(nominal, c);
    if (initial && v > 0) v = std::min(v, std::max(value(*initial, c), 0.0));  // an estimate below the nominal
    floor[c] = margin * std::max(v, 0.0);
    scale[c] = v > 0 ? v : c < n ? 0.0 : 1.0;
  }
}

// True when J(pi_i) - level I is positive definite, so that lambda_min > level: a 4 x 4 Cholesky
// factorization, cheaper than the eigenvalues, for the bodies far from their floors.
bool clear_of(const double* pi_i, double level) {
  Eigen::Matrix4d J = pseudo_inertia(pi_i);
  J.diagonal().array() -= level;
  return Eigen::LLT<Eigen::Matrix4d>(J).info() == Eigen::Success;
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
  np_ = valid_ = used_ = 0;  // no factor to keep for a warm solve
  M.setZero(capacity, capacity);
  L.setZero(capacity, capacity);
  for (auto* v : {&b, &l, &s, &rhs, &g, &inverse_}) v->setZero(capacity);
  passive.assign(static_cast<std::size_t>(capacity), 0);
  excluded.assign(static_cast<std::size_t>(capacity), 0);
  index.assign(static_cast<std::size_t>(capacity), 0);
}

// The passive set P is kept as index[0, np_) in the order of its Cholesky factor L of M_PP, whose
// rows [0, valid_) are current: a constraint that enters is appended, one that leaves takes the
// rows after it with it, so a solve refactors only from the first change (a factorization from
// scratch each time was a third of a 7-joint sample).
void BoundQp::remove(int a) {
  passive[static_cast<std::size_t>(a)] = 0;
  int j = 0;
  while (j < np_ && index[static_cast<std::size_t>(j)] != a) ++j;
  if (j == np_) return;
  for (int i = j; i + 1 < np_; ++i) index[static_cast<std::size_t>(i)] = index[static_cast<std::size_t>(i + 1)];
  --np_;
  valid_ = std::min(valid_, j);
}

void BoundQp::append(int a) {
  passive[static_cast<std::size_t>(a)] = 1;
  index[static_cast<std::size_t>(np_++)] = a;
}

// Rows [valid_, np_) of L. A row dependent on the rows before it (pivot below kDependent of its
// diagonal) with l = 0, as the cold start's rows, leaves P: admit() brings it back if it must act.
// One admitted as independent but dependent here by rounding keeps a pivot of that size.
void BoundQp::factor() {
  int m = valid_;
  for (int i = valid_; i < np_; ++i) {
    const int a = index[static_cast<std::size_t>(i)];
    double pivot = M(a, a);
    for (int j = 0; j < m; ++j) {
      double v = M(a, index[static_cast<std::size_t>(j)]);
      for (int c = 0; c < j; ++c) v -= L(m, c) * L(j, c);
      L(m, j) = v * inverse_[j];
      pivot -= L(m, j) * L(m, j);
    }
    if (!(pivot > kDependent * M(a, a))) {
      if (l[a] == 0) {
        passive[static_cast<std::size_t>(a)] = 0;
        continue;
      }
      pivot = kDependent * M(a, a);
    }
    L(m, m) = std::sqrt(pivot);
    inverse_[m] = 1 / L(m, m);
    index[static_cast<std::size_t>(m++)] = a;
  }
  np_ = valid_ = m;
}

// s on P (zero elsewhere) from M_PP s_P = -b_P.
void BoundQp::solve_passive(int k) {
  ++used_;
  factor();
  const int m = np_;
  for (int a = 0; a < k; ++a) s[a] = 0;
  for (int i = 0; i < m; ++i) {  // L y = -b_P, then L^T s = y
    rhs[i] = -b[index[static_cast<std::size_t>(i)]];
    for (int c = 0; c < i; ++c) rhs[i] -= L(i, c) * rhs[c];
    rhs[i] *= inverse_[i];
  }
  for (int i = m - 1; i >= 0; --i) {
    for (int c = i + 1; c < m; ++c) rhs[i] -= L(c, i) * rhs[c];
    rhs[i] *= inverse_[i];
    s[index[static_cast<std::size_t>(i)]] = rhs[i];
  }
}

// Frees constraint t. When its normal is a combination of the passive ones' (n_t = sum alpha_i
// n_i, from L), M_PP with t is singular, but the objective falls linearly along l_t = tau,
// l_P -= tau alpha until the first l_i with alpha_i > 0 reaches 0: that one leaves. Without such
// an i the cuts exclude each other, which only rounding can make: t stays out.
bool BoundQp::admit(int t) {
  factor();
  const int m = np_;
  double pivot = M(t, t);
  for (int i = 0; i < m; ++i) {  // y = L^-1 M_Pt: the new row of L if t is independent
    double v = M(t, index[static_cast<std::size_t>(i)]);
    for (int c = 0; c < i; ++c) v -= L(m, c) * L(i, c);
    L(m, i) = v * inverse_[i];
    pivot -= L(m, i) * L(m, i);
  }
  if (pivot > kDependent * M(t, t)) {
    L(m, m) = std::sqrt(pivot);
    inverse_[m] = 1 / L(m, m);
    append(t);
    valid_ = np_;
    return true;
  }
  for (int i = m - 1; i >= 0; --i) {  // alpha = L^-T y
    rhs[i] = L(m, i);
    for (int c = i + 1; c < m; ++c) rhs[i] -= L(c, i) * rhs[c];
    rhs[i] *= inverse_[i];
  }
  double tau = std::numeric_limits<double>::infinity();
  int leaving = -1;
  for (int i = 0; i < m; ++i) {
    const double li = l[index[static_cast<std::size_t>(i)]];
    if (rhs[i] > 0 && li / rhs[i] < tau) tau = li / rhs[i], leaving = index[static_cast<std::size_t>(i)];
  }
  if (leaving < 0) {
    excluded[static_cast<std::size_t>(t)] = 1;
    return false;
  }
  for (int i = 0; i < m; ++i) {
    double& li = l[index[static_cast<std::size_t>(i)]];
    li = std::max(0.0, li - tau * rhs[i]);
  }
  l[t] = tau;
  l[leaving] = 0;
  remove(leaving);
  append(t);
  return true;
}

int BoundQp::solve(int k, double tol, bool warm, int budget) {
  // Every constraint violated at the start starts free with the multipliers already positive
  // (Lawson and Hanson add one at a time): for the mostly orthogonal normals here that is the
  // answer after one factorization. Those at 0 whose solve is negative leave at the first step.
  // A warm start keeps the last solve's passive set in L's order, less those now at 0: L's rows
  // before the first one dropped stay current (M's rows of those constraints are unchanged).
  int kept = 0, valid = warm ? std::min(valid_, np_) : 0;
  for (int a = 0; a < k; ++a) {
    if (!warm) l[a] = 0;
    excluded[static_cast<std::size_t>(a)] = 0;
    passive[static_cast<std::size_t>(a)] = 0;
  }
  for (int i = 0; warm && i < np_; ++i) {
    const int a = index[static_cast<std::size_t>(i)];
    if (a < k && l[a] > 0) index[static_cast<std::size_t>(kept++)] = a, passive[static_cast<std::size_t>(a)] = 1;
    else valid = std::min(valid, i);
  }
  np_ = kept;
  valid_ = std::min(valid, kept);
  for (int a = 0; a < k; ++a)
    if (!passive[static_cast<std::size_t>(a)] && (warm ? l[a] > 0 : b[a] < -tol)) append(a);
  if (warm) {  // a round's new cuts (at 0), violated at the last round's multipliers
    g.head(k).noalias() = M.topLeftCorner(k, k) * l.head(k);
    g.head(k) += b.head(k);
    for (int a = 0; a < k; ++a)
      if (!passive[static_cast<std::size_t>(a)] && g[a] < -tol) append(a);
  }
  used_ = 0;
  double objective = std::numeric_limits<double>::infinity();
  for (int outer = 0; outer < 3 * k + 3 && used_ < budget; ++outer) {
    if (outer > 0) {  // free the most violated constraint
      g.head(k).noalias() = M.topLeftCorner(k, k) * l.head(k);
      g.head(k) += b.head(k);
      const double f = 0.5 * l.head(k).dot(g.head(k) + b.head(k));
      if (!(f < objective)) break;  // no progress: a degenerate cycle, or rounding
      objective = f;
      int best = -1;
      double most = tol;
      for (int a = 0; a < k; ++a)
        if (!passive[static_cast<std::size_t>(a)] && !excluded[static_cast<std::size_t>(a)] && -g[a] > most)
          most = -g[a], best = a;  // violated: n_a . out < t_a
      if (best < 0) break;
      if (!admit(best)) {  // l unchanged: the next pass must not read that as a stall
        objective = std::numeric_limits<double>::infinity();
        continue;
      }
    }
    for (int inner = 0; inner < k + 1 && used_ < budget; ++inner) {
      solve_passive(k);
      bool finite = true;
      for (int a = 0; a < k; ++a) finite = finite && std::isfinite(s[a]);
      if (!finite) {  // never expected with the dependence test: no cut acts rather than NaN
        for (int a = 0; a < k; ++a) l[a] = 0;
        return used_;
      }
      double alpha = 1;
      int blocking = -1;
      for (int a = 0; a < k; ++a)
        if (passive[static_cast<std::size_t>(a)] && s[a] <= 0) {
          const double t = l[a] / (l[a] - s[a]);
          if (t < alpha) alpha = t, blocking = a;
        }
      for (int a = 0; a < k; ++a) l[a] += alpha * (s[a] - l[a]);
      if (blocking < 0) break;
      // Out go the multipliers the step brought to 0 (the blocking one exactly: rounding must not
      // keep it), not those at 0 that the solve raises: a step of 0 from a start at 0 is no block
      // for them (dropping them too cost a passive-set solve each to take them back).
      l[blocking] = 0;
      for (int a = 0; a < k; ++a)
        if (passive[static_cast<std::size_t>(a)] && l[a] <= 0 && s[a] <= 0) l[a] = 0, remove(a);
    }
  }
  return used_;
}

ChainPhysicalProjection::ChainPhysicalProjection(const Eigen::MatrixXd& K, const Eigen::VectorXd& nominal_pi,
                                                 const Eigen::VectorXd& initial_pi, const Eigen::VectorXd& gamma,
                                                 const ProjectionSpec& box, double margin)
    : K_(K.sparseView()), lower_(box.lower), upper_(box.upper), delta_(box.delta), gamma_(gamma), max_rounds_(kCutRounds),
      max_factorizations_(kFactorizations) {
  const Eigen::Index p = K.rows(), m = K.cols();
  n_ = static_cast<int>(m / 11);
  if (m != 11 * n_ || nominal_pi.size() != m || gamma.size() != p || box.lower.size() != p)
    throw std::logic_error("ChainPhysicalProjection: sizes do not match");
  const FiberBasis f = fiber_basis(K);
  G_ = f.pinv * gamma.asDiagonal();
  G_sparse_ = G_.sparseView();
  gamma_pinv_t_ = gamma.asDiagonal() * f.pinv.transpose();
  const Eigen::MatrixXd range = G_ * f.pinv.transpose();
  const double c = p > 0 ? range.trace() / static_cast<double>(p) : 0.0;
  gamma_pi_ = range + c * f.null * f.null.transpose();
  if (initial_pi.size() != m) throw std::logic_error("ChainPhysicalProjection: sizes do not match");
  floors(nominal_pi, &initial_pi, n_, margin, floor_, scale_);
  const Eigen::Index cuts = p + n_ + kCutRounds * 2 * n_;  // mostly one or two eigenvectors a body
  cut_normal_.setZero(m, cuts);
  cut_gnormal_.setZero(m, cuts);
  cut_target_.setZero(cuts);
  cut_metric_.setZero(cuts);
  cut_root_.setZero(cuts);
  cut_level_.setZero(cuts);
  cut_theta_.setZero(p, cuts);
  theta_origin_.setZero(p);
  origin_.setZero(m);
  trial_.setZero(m);
  theta_.setZero(K_.rows());  // sized here: the first projection must not allocate (step() in the runtime)
  cut_support_.assign(static_cast<std::size_t>(cuts), -1);
  cut_width_.assign(static_cast<std::size_t>(cuts), 0);
  cut_box_.assign(static_cast<std::size_t>(cuts), -1);
  cut_qp_.reserve(static_cast<int>(cuts));
}

void ChainPhysicalProjection::base(const double* pi, Eigen::VectorXd& theta) const {
  theta.noalias() = K_ * Eigen::Map<const Eigen::VectorXd>(pi, K_.cols());
}

void ChainPhysicalProjection::rate(const Eigen::VectorXd& theta, const Eigen::VectorXd& d,
                                   double* dpi) const {
  Eigen::Map<Eigen::VectorXd> out(dpi, K_.cols());
  out.noalias() = G_sparse_ * d;  // the unconstrained update: K out = Gamma d
  // eq. (16)'s box: the outward rate of theta_j scaled by 1 - overshoot / delta. The normals
  // -+k_j are Gamma_pi-orthogonal (k_i^T Gamma_pi k_j = Gamma_ij), so each acting box's
  // correction is its own: along Gamma_pi k_j = G's column j, changing theta_j alone.
  for (Eigen::Index j = 0; j < K_.rows(); ++j) {
    if (!(gamma_[j] > 0)) continue;  // not adapted
    const double rate0 = gamma_[j] * d[j];
    const bool up = theta[j] >= upper_[j], down = theta[j] <= lower_[j];
    if ((!up || rate0 <= 0) && (!down || rate0 >= 0)) continue;
    const double f = up ? (theta[j] - upper_[j]) / delta_[j] : (lower_[j] - theta[j]) / delta_[j];
    out += (-f * d[j]) * G_.col(j);  // theta_j' = (1 - f) gamma_j d_j, as eq. (16)
  }
}

bool ChainPhysicalProjection::admissible(const double* pi, double tol) {
  for (int c = 0; c < n_; ++c)
    if (scale_[c] > 0 && !clear_of(pi + 10 * c, floor_[c] - tol * scale_[c]) &&
        pseudo_inertia_min_eigenvalue(pi + 10 * c) < floor_[c] - tol * scale_[c])
      return false;
  for (int j = 0; j < n_; ++j)
    if (scale_[n_ + j] > 0 && pi[10 * n_ + j] < floor_[n_ + j] - tol * scale_[n_ + j]) return false;
  theta_.noalias() = K_ * Eigen::Map<const Eigen::VectorXd>(pi, K_.cols());
  for (Eigen::Index j = 0; j < theta_.size(); ++j)
    if (theta_[j] < lower_[j] - delta_[j] * (1 + tol) || theta_[j] > upper_[j] + delta_[j] * (1 + tol)) return false;
  return true;
}

// Appends, from slot k on, a cut for every constraint pi violates: a body's eigenvectors below
// its floor, an armature, then (with box, or once anything is cut) the box's reach (normal
// -+k_j, Gamma_pi times it -+G's column j). Returns the new count (k when pi is in the set;
// capped at the storage).
// Writes slot k's cut from its normal's support (a body's 10 parameters, or one armature):
// Gamma_pi times it, its metric and target; false (nothing written) for a normal no adapted
// direction changes.
bool ChainPhysicalProjection::push_cut(int k, int support, int width, double target) {
  auto gn = cut_gnormal_.col(k);
  if (width == 10) gn.noalias() = gamma_pi_.middleCols<10>(support) * cut_normal_.col(k).segment<10>(support);
  else gn = gamma_pi_.col(support);
  const double metric = cut_normal_.col(k).segment(support, width).dot(gn.segment(support, width));
  if (!(metric > 0)) return false;
  // K gn = K Gamma_pi n = Gamma K+^T n (K K+ = I, K N = 0): from the normal's support alone.
  if (width == 10) cut_theta_.col(k).noalias() = gamma_pinv_t_.middleCols<10>(support) * cut_normal_.col(k).segment<10>(support);
  else cut_theta_.col(k) = gamma_pinv_t_.col(support);
  cut_target_[k] = target, cut_metric_[k] = metric, cut_root_[k] = std::sqrt(metric);
  cut_support_[static_cast<std::size_t>(k)] = support;
  cut_width_[static_cast<std::size_t>(k)] = width;
  cut_box_[static_cast<std::size_t>(k)] = -1;
  return true;
}

// Body c's cut v^T J_c v >= floor + slack (v a unit 4-vector) in slot k.
bool ChainPhysicalProjection::push_body_cut(int k, int c, const Eigen::Vector4d& v) {
  double g[10];
  pseudo_inertia_form_gradient(v, g);
  for (int i = 0; i < 10; ++i) cut_normal_(10 * c + i, k) = g[i];  // the rest of the column is never read
  return push_cut(k, 10 * c, 10, floor_[c] + kBodySlack * scale_[c]);
}

int ChainPhysicalProjection::add_cuts(const double* pi, int k, bool box, bool theta_known) {
  const int capacity = static_cast<int>(cut_target_.size()), entry = k;
  bodies_clear_ = true;
  for (int c = 0; c < n_; ++c) {
    if (!(scale_[c] > 0) || clear_of(pi + 10 * c, floor_[c])) continue;
    bodies_clear_ = false;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(pseudo_inertia(pi + 10 * c));
    const double near = floor_[c] + kNearFloor * scale_[c];
    for (int e = 0; e < 4 && k < capacity && eig.eigenvalues()[e] < (e == 0 ? floor_[c] : near); ++e)
      k += push_body_cut(k, c, eig.eigenvectors().col(e));
  }
  for (int j = 0; j < n_; ++j) {
    const int c = n_ + j, at = 10 * n_ + j;
    if (!(scale_[c] > 0) || pi[at] >= floor_[c] - kTrigger * scale_[c]) continue;
    bodies_clear_ = false;
    if (k == capacity) break;
    cut_normal_(at, k) = 1.0;
    k += push_cut(k, at, 1, floor_[c] + kCutSlack * scale_[c]);
  }
  // The box only after a cut or with one: eq. (16) in the right-hand side keeps it, to the
  // integrator's rounding, which alone must not restart the integration at every step.
  if (!box && k == entry) return k;
  if (!theta_known) theta_.noalias() = K_ * Eigen::Map<const Eigen::VectorXd>(pi, K_.cols());
  for (Eigen::Index j = 0; j < theta_.size() && k < capacity; ++j) {
    const double reach = kBoxTolerance * delta_[j];
    const bool up = theta_[j] > upper_[j] + delta_[j] + reach, down = theta_[j] < lower_[j] - delta_[j] - reach;
    if (!(gamma_[j] > 0) || (!up && !down)) continue;
    // A box already cut, still outside by the QP's tolerance: a second copy of its plane would
    // make the multipliers' matrix singular (and a real arm's run went to NaN so).
    const int code = 2 * static_cast<int>(j) + (up ? 1 : 0);
    if (std::find(cut_box_.begin(), cut_box_.begin() + k, code) != cut_box_.begin() + k) continue;
    push_box_cut(k++, code);
  }
  return k;
}

// The box's plane code = 2 j + (1 for the upper bound) in slot k: normal -+k_j (inward), Gamma_pi
// times it -+G's column j. The normal is not stored: a box cut is read through theta (its level)
// and through its Gamma_pi n (its products with the other cuts' normals).
void ChainPhysicalProjection::push_box_cut(int k, int code) {
  const int j = code / 2;
  const bool up = code % 2 == 1;
  const double sign = up ? -1.0 : 1.0;
  cut_gnormal_.col(k) = sign * G_.col(j);
  // Inside by the cuts' slack, not on the plane: the QP leaves a cut unmet by up to its tolerance
  // times sqrt(gamma_j) x the largest violation, within this slack unless that violation is 1e4
  // times delta_j / sqrt(gamma_j) or more (then the rounds may end outside, and the fallback acts).
  const double reach = delta_[j] * (1 - kCutSlack);
  cut_target_[k] = up ? -(upper_[j] + reach) : lower_[j] - reach;
  cut_metric_[k] = gamma_[j];
  cut_root_[k] = std::sqrt(gamma_[j]);
  cut_theta_.col(k).setZero();
  cut_theta_(j, k) = sign * gamma_[j];  // K G = Gamma
  cut_support_[static_cast<std::size_t>(k)] = -1;  // no sparse support: read through theta
  cut_box_[static_cast<std::size_t>(k)] = code;
}

bool ChainPhysicalProjection::project(double* pi, bool box, const double* inside) {
  if (!project_once(pi, box, inside)) return false;
  ++work_.projections;
  work_.rounds += rounds_, work_.solves += factorizations_, work_.fallbacks += fallback_;
  work_.most_rounds = std::max(work_.most_rounds, rounds_);
  return true;
}

bool ChainPhysicalProjection::project_once(double* pi_ptr, bool box, const double* inside) {
  const Eigen::Index m = K_.cols();
  Eigen::Map<Eigen::VectorXd> pi(pi_ptr, m);
  rounds_ = factorizations_ = 0;
  fallback_ = in_set_ = false;
  int k = add_cuts(pi_ptr, 0, box);
  if (k == 0) return false;
  origin_ = pi;
  theta_origin_ = theta_;  // add_cuts() computed K pi: a cut was made
  bool done = false;
  double previous = 0;  // the last round's reference
  for (int first = 0; rounds_ < max_rounds_ && factorizations_ < max_factorizations_;) {
    // The projection of the origin onto {n_a . x >= t_a}: x = origin + sum l_a gn_a, l >= 0 from
    // the dual, each cut scaled to a unit metric and the largest violation's size.
    for (int a = first; a < k; ++a) {  // n_a . origin - t_a, once per cut
      const int at = cut_support_[static_cast<std::size_t>(a)];
      cut_level_[a] = (at >= 0 ? cut_normal_.col(a).segment(at, cut_width_[static_cast<std::size_t>(a)])
                                     .dot(origin_.segment(at, cut_width_[static_cast<std::size_t>(a)]))
                               : (cut_box_[static_cast<std::size_t>(a)] % 2 ? -1.0 : 1.0) *
                                     theta_origin_[cut_box_[static_cast<std::size_t>(a)] / 2]) -
                      cut_target_[a];
    }
    double reference = 0;
    for (int a = 0; a < k; ++a) reference = std::max(reference, -cut_level_[a] / cut_root_[a]);
    if (!(reference > 0)) break;
    for (int a = 0; a < k; ++a) {
      const double sa = cut_root_[a];
      cut_qp_.b[a] = cut_level_[a] / (sa * reference);
      if (a < first) continue;  // the metric of earlier cuts is unchanged: only the new rows
      for (int b = 0; b <= a; ++b) {
        // Two boxes: k_i^T Gamma_pi k_j = Gamma_ij, so planes of different parameters are
        // orthogonal and the lower and upper planes of one are opposite.
        const int box_a = cut_box_[static_cast<std::size_t>(a)], box_b = cut_box_[static_cast<std::size_t>(b)];
        double v = a == b ? cut_metric_[a]
                   : box_a >= 0 && box_b >= 0 && box_a / 2 == box_b / 2 ? -cut_metric_[a]
                                                                         : 0.0;
        const int sb = cut_support_[static_cast<std::size_t>(b)], sa_ = cut_support_[static_cast<std::size_t>(a)];
        const int sparse = sa_ >= 0 ? a : sb >= 0 ? b : -1, other = sparse == a ? b : a;
        if (sparse >= 0) {
          const int at = cut_support_[static_cast<std::size_t>(sparse)], w = cut_width_[static_cast<std::size_t>(sparse)];
          v = cut_normal_.col(sparse).segment(at, w).dot(cut_gnormal_.col(other).segment(at, w));
        }
        cut_qp_.M(a, b) = cut_qp_.M(b, a) = v / (sa * cut_root_[b]);
      }
    }
    // From the second round on the last multipliers (rescaled with the reference: l scales as
    // 1 / reference) start the solve, the new cuts at 0.
    for (int a = 0; a < k; ++a) cut_qp_.l[a] = a < first ? cut_qp_.l[a] * previous / reference : 0.0;
    factorizations_ += cut_qp_.solve(k, kQpTolerance, first > 0, max_factorizations_ - factorizations_);
    previous = reference;
    ++rounds_;
    pi = origin_;
    theta_ = theta_origin_;  // K pi, from each cut's K gn
    for (int a = 0; a < k; ++a)
      if (cut_qp_.l[a] > 0) {
        const double step = cut_qp_.l[a] * reference / cut_root_[a];
        pi += step * cut_gnormal_.col(a);
        theta_ += step * cut_theta_.col(a);
      }
    if (!std::isfinite(pi.sum())) {  // never expected: the last estimate in the set is kept
      if (inside) pi = Eigen::Map<const Eigen::VectorXd>(inside, m), fallback_ = true;
      else pi = origin_;
      return inside != nullptr;
    }
    first = k;
    k = add_cuts(pi_ptr, k, true, true);
    if (k == first) {  // in the set; or out of storage, or a cut already listed is still missed
      if ((done = bodies_clear_ && box_in_set(pi_ptr))) break;
      // The round's K pi came from the cuts' K Gamma_pi n, to rounding: a box that the exact K pi
      // (in_set's, in theta_) finds beyond its trigger gets its cut now.
      k = add_cuts(pi_ptr, k, true, true);
      if (k == first) break;
    }
  }
  in_set_ = done || (inside && bisect(pi_ptr, inside));
  return true;
}

void ChainPhysicalProjection::set_budget(int rounds, int factorizations) {
  max_rounds_ = std::clamp(rounds, 1, kCutRounds);  // the cuts' storage holds kCutRounds rounds
  max_factorizations_ = std::max(factorizations, 1);
}

// In the set as add_cuts() sees it: no body below its floor, no armature below it by more than
// its trigger, theta within the box's reach and its tolerance.
bool ChainPhysicalProjection::in_set(const double* pi) {
  for (int c = 0; c < n_; ++c)
    if (scale_[c] > 0 && !clear_of(pi + 10 * c, floor_[c])) return false;
  for (int j = 0; j < n_; ++j)
    if (scale_[n_ + j] > 0 && pi[10 * n_ + j] < floor_[n_ + j] - kTrigger * scale_[n_ + j]) return false;
  return box_in_set(pi);
}

bool ChainPhysicalProjection::box_in_set(const double* pi) {
  theta_.noalias() = K_ * Eigen::Map<const Eigen::VectorXd>(pi, K_.cols());
  for (Eigen::Index j = 0; j < theta_.size(); ++j) {
    const double reach = delta_[j] * (1 + kBoxTolerance);
    if (gamma_[j] > 0 && (theta_[j] > upper_[j] + reach || theta_[j] < lower_[j] - reach)) return false;
  }
  return true;
}

// The set is convex and holds inside: the points of the segment inside -> pi in it form an
// interval from inside, whose end bisection finds.
bool ChainPhysicalProjection::bisect(double* pi_ptr, const double* inside_ptr) {
  const Eigen::Index m = K_.cols();
  Eigen::Map<Eigen::VectorXd> pi(pi_ptr, m);
  const Eigen::Map<const Eigen::VectorXd> inside(inside_ptr, m);
  if (in_set(pi_ptr)) return true;
  if (!in_set(inside_ptr)) return false;  // no point of the set to fall back to
  fallback_ = true;
  origin_ = pi;  // the segment's far end (origin_ is free once the rounds are over)
  pi = inside;
  double in = 0, out = 1;
  for (int it = 0; it < kBisections; ++it) {
    const double mid = 0.5 * (in + out);
    trial_ = inside + mid * (origin_ - inside);
    if (in_set(trial_.data())) in = mid, pi = trial_;  // the very point that passed
    else out = mid;
  }
  return true;  // pi: inside, or a point that passed
}

PhysicalLift lift_to_physical(const Eigen::MatrixXd& K, const Eigen::VectorXd& nominal_pi, const Eigen::VectorXd& theta,
                              double margin) {
  const int n = static_cast<int>(K.cols() / 11);
  const FiberBasis f = fiber_basis(K);
  const Eigen::VectorXd theta_n = K * nominal_pi;
  const double s = theta_n.squaredNorm() > 0 ? theta.dot(theta_n) / theta_n.squaredNorm() : 1.0;
  PhysicalLift lift;
  const Eigen::VectorXd start_pi = s * nominal_pi + f.pinv * (theta - s * theta_n);
  Eigen::VectorXd floor, scale, gradient;
  floors(nominal_pi, nullptr, n, 0.0, floor, scale);  // floors 0: margins relative to the nominal
  for (int j = 0; j < n; ++j)
    if (!(nominal_pi[10 * n + j] > 0)) scale[n + j] = 0;  // a nominal armature of 0: only >= 0, checked below
  // Projected supergradient ascent of the worst relative margin along the fiber (concave: each
  // is the smallest eigenvalue of a matrix linear in pi, or an armature), until every body is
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

PhysicalEstimate physical_estimate(const RobotModel& model, const MracSpec& spec, const Eigen::VectorXd& theta_hat0,
                                   const Eigen::VectorXd& pi_hat0) {
  const auto* chain = dynamic_cast<const ChainRobotModel*>(&model);
  if (!chain) throw std::logic_error("physically consistent estimates need a serial chain");
  const Eigen::VectorXd nominal = chain->chain().standard_parameters();
  const double margin = spec.projection.consistency_margin;
  PhysicalEstimate e;
  if (pi_hat0.size() > 0) {
    e.pi_hat0 = pi_hat0;
  } else {
    PhysicalLift lift = lift_to_physical(chain->base().K, nominal, theta_hat0, margin);
    if (lift.body >= 0 || lift.armature >= 0) throw std::logic_error("theta_hat0 has no physically consistent lift");
    e.pi_hat0 = std::move(lift.pi);
  }
  e.projection = std::make_shared<const ChainPhysicalProjection>(chain->base().K, nominal, e.pi_hat0, spec.gamma,
                                                                 spec.projection, margin);
  return e;
}

}  // namespace mrac
