// A serial chain's MRAC estimate kept physically consistent (docs/theory.md, "Physical estimates
// of a chain"). The base parameters theta = K pi that the MRAC adapts belong to real bodies iff
// some pi in their fiber {pi : K pi = theta} has every body's pseudo-inertia positive
// semidefinite and every armature >= 0 (robot/pseudo_inertia.h): a test on theta alone would be
// a semidefinite program per step. So the estimate is carried as standard parameters pi_hat
// (11 n: robot/serial_chain.h's layout) with the gain
//   Gamma_pi = K+ Gamma K+^T + c N N^T,   K+ = K^T (K K^T)^-1,  N an orthonormal basis of null(K),
// for which K Gamma_pi K^T = Gamma: theta_hat = K pi_hat follows the base-parameter law exactly
// while no constraint acts, and the null-space part lets pi_hat slide along its fiber (changing no
// torque) to stay physical. c = tr(K+ Gamma K+^T) / p puts both parts on one scale.
// Constraints:
//   eq. (16)'s box on theta_j = k_j^T pi, in the rate (exactly eq. (16): the box normals are
//     Gamma_pi-orthogonal);
//   per body lambda_min(J_i(pi_hat)) >= floor_i and per joint armature_i >= floor, floor = margin
//     x the smaller of the nominal and the initial value, by project() after each integration
//     step (or sample): in the Gamma_pi^-1 metric, the projection onto a convex set between
//     this one and C_s, the same with each body's floor raised by a thousandth of its scale, so
//     that the Lyapunov function's parameter term never grows for true parameters in C_s
//     (theory.md derives it). In the rate, these
//     constraints made the ODE stiff for slender links (a smallest eigenvalue 1e-5 of the others).
// Nothing allocates after construction; one object per controller (it holds scratch).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <vector>

#include "config/design.h"

namespace mrac {

// What a controller's physically consistent projection did over a run (or since a runtime's
// construction): the project() calls that moved the estimate, their cutting-plane rounds and
// QP passive-set solves in all, the most rounds of one, and those that ran out of the work bound
// and ended by bisection (in the set, not at the projection onto the cuts).
struct ProjectionWork {
  long projections = 0, rounds = 0, solves = 0, fallbacks = 0;
  int most_rounds = 0;
};

// min 1/2 l^T M l + b^T l over l >= 0 (M symmetric positive semidefinite, k x k, in the first
// k rows and columns of preallocated storage) by Lawson and Hanson's active-set method
// ("Solving Least Squares Problems", 1974, chapter 23): l >= 0, r = b + M l >= -tol, l_a r_a = 0.
// M may be singular (cuts whose normals are dependent): a constraint dependent on the passive
// set enters by a step along M's null space that frees one of them, and a round that does not
// lower the objective ends the solve (degenerate cycling). warm: start from l (>= 0; the passive
// set where l > 0 and the constraints violated there), keeping the factor of the last solve's
// passive set, whose rows of M must be unchanged since (project()'s rounds only add cuts); else
// from 0 (the constraints violated at 0). Stops after `budget` factorizations; returns how many
// it used.
struct BoundQp {
  Eigen::MatrixXd M, L;
  Eigen::VectorXd b, l, s, rhs, g;
  std::vector<char> passive, excluded;
  std::vector<int> index;
  void reserve(int capacity);
  int solve(int k, double tol, bool warm = false, int budget = 1 << 30);

 private:
  int np_ = 0, valid_ = 0;  // the passive set index[0, np_), in L's order; L's current rows
  int used_ = 0;
  // 1 / L's diagonal: the solves' divisions, each on the path of every later entry, become
  // products.
  Eigen::VectorXd inverse_;
  void remove(int a);
  void append(int a);
  void factor();
  void solve_passive(int k);
  bool admit(int t);
};

class ChainPhysicalProjection {
 public:
  // K: p x 11 n (full row rank), nominal_pi and initial_pi (pi_hat0, physical): 11 n, gamma: p
  // (>= 0), box: bounds and delta (p each), margin in (0, 1). The floors are margin x the
  // smaller of the nominal and the initial value.
  ChainPhysicalProjection(const Eigen::MatrixXd& K, const Eigen::VectorXd& nominal_pi, const Eigen::VectorXd& initial_pi,
                          const Eigen::VectorXd& gamma, const ProjectionSpec& box, double margin);
  int num_standard() const { return static_cast<int>(K_.cols()); }
  // theta = K pi (theta sized p).
  void base(const double* pi, Eigen::VectorXd& theta) const;
  // The update of pi_hat (written to dpi, 11 n) for the base-parameter direction d (p) at
  // theta = K pi_hat: Gamma_pi K^T d with eq. (16)'s box on every theta_j, so that K dpi is the
  // base-parameter law's projected update exactly. Bodies and armatures are kept by project().
  void rate(const Eigen::VectorXd& theta, const Eigen::VectorXd& d, double* dpi) const;
  // Moves pi (11 n, in place) into the set C where every body's lambda_min and every armature
  // is at or above its floor and K pi is within [a - delta, b + delta]; false (pi unchanged)
  // when pi is in it already. The set is convex and met by cutting planes: each round adds the
  // half-spaces v^T J_i v >= floor_i + 1e-3 scale_i of the eigenvectors v of the bodies below
  // their floors (robot/pseudo_inertia.h), and pi is the projection, in the Gamma_pi^-1 metric,
  // of the original point onto all cuts so far (the multipliers' QP, BoundQp); the rounds end
  // when it is in C. Each cut contains C_s (C with the bodies' floors raised by 1e-3 of their
  // scale), so the result is no farther than C_s's nearest point, and for every pi* in C_s (the
  // true parameters, when each true body's lambda_min is at least (margin + 1e-3) x its scale)
  // the distance (pi - pi*)^T Gamma_pi^-1 (pi - pi*) never grows: the step of Moreau's
  // catching-up scheme for the projected law (docs/theory.md). true when pi moved.
  // box false: the box is checked only once a body or an armature is cut (the continuous law's
  // rate keeps it, to the integrator's rounding); true: always (an Euler step can leave it).
  // The work is bounded, for a real-time loop: at most kCutRounds (12) rounds and
  // kFactorizations (96) passive-set solves of the multipliers' QP. When they run out before pi is
  // in the set, and `inside` (11 n, a point of the set: the last sample's estimate) is given, pi
  // becomes the point of the segment from inside to pi nearest pi that is in the set (bisection:
  // in the set, not the projection onto the cuts; last_fallback() tells).
  bool project(double* pi, bool box = false, const double* inside = nullptr);
  // Every project() that moved pi since construction (counters only: no allocation).
  const ProjectionWork& work() const { return work_; }
  // A smaller bound than the default's (for tests of the fallback): rounds in [1, 12],
  // factorizations >= 1.
  void set_budget(int rounds, int factorizations);
  int last_rounds() const { return rounds_; }  // the cutting-plane rounds of the last project()
  bool last_fallback() const { return fallback_; }  // the last project() ended by bisection
  // The last project() that moved pi left it in the set (by its rounds, or by a bisection that
  // found a point of it); false after one that could not (no point inside, or none of it).
  bool last_in_set() const { return in_set_; }
  // The floors: body i's lambda_min(J_i) >= body_floor(i) [kg m^2], armature j >= armature_floor(j)
  // [kg m^2]. A body whose nominal pseudo-inertia is not positive definite (a massless link) is
  // not constrained.
  bool body_constrained(int i) const { return scale_[i] > 0; }
  double body_floor(int i) const { return floor_[i]; }
  double armature_floor(int j) const { return floor_[n_ + j]; }
  // True when every body's lambda_min and every armature of pi is at or above its floor (within
  // tol x the nominal scale) and K pi is within [a - delta, b + delta] (within tol x delta): the
  // set project() keeps. No allocation (scratch: not const).
  bool admissible(const double* pi, double tol = 0);
  // Gamma_pi (11 n x 11 n, symmetric positive semidefinite; definite when every gamma_j > 0).
  const Eigen::MatrixXd& gain() const { return gamma_pi_; }

 private:
  // K without its zeros, and G = Gamma_pi K^T = K+ Gamma also so, for the products with a vector
  // (K pi, G d) at every sample: a chain's K holds a column of the identity per independent
  // parameter and few combinations (107 nonzeros of 3696 for the 7-joint arm, K+ 506). G is
  // kept dense too, for its columns (a box's correction and cut).
  Eigen::SparseMatrix<double, Eigen::RowMajor> K_, G_sparse_;
  Eigen::MatrixXd G_, gamma_pi_;
  Eigen::VectorXd lower_, upper_, delta_, gamma_;
  Eigen::VectorXd floor_, scale_;  // per body then per armature
  int n_ = 0;
  Eigen::VectorXd theta_;  // scratch
  // project()'s cuts, up to capacity: normals (only their support, a body's 10 parameters or an
  // armature, is written: a box cut has none stored), Gamma_pi times them, targets, supports.
  Eigen::MatrixXd cut_normal_, cut_gnormal_;
  Eigen::VectorXd cut_target_, cut_metric_, origin_;
  Eigen::VectorXd cut_root_;  // sqrt(cut_metric_), kept with the cut: each round reads it k times
  Eigen::VectorXd cut_level_;  // n . origin - target
  Eigen::MatrixXd cut_theta_;  // K times Gamma_pi times the normal (p per cut)
  Eigen::MatrixXd gamma_pinv_t_;  // Gamma K+^T (p x 11 n)
  Eigen::VectorXd theta_origin_;  // K origin
  std::vector<int> cut_support_, cut_width_;
  std::vector<int> cut_box_;  // a box cut's 2 j + (1 for the upper bound), else -1
  Eigen::VectorXd trial_;  // the bisection's point
  BoundQp cut_qp_;
  int rounds_ = 0, factorizations_ = 0;
  int max_rounds_, max_factorizations_;
  bool fallback_ = false, in_set_ = false;
  // The last add_cuts() found every body clear of its floor and every armature above its trigger,
  // as in_set() checks them: in_set() at the same pi need check only the box.
  bool bodies_clear_ = false;
  ProjectionWork work_;
  bool project_once(double* pi, bool box, const double* inside);
  int add_cuts(const double* pi, int k, bool box, bool theta_known = false);  // theta_known: theta_ = K pi
  bool push_cut(int k, int support, int width, double target);
  bool push_body_cut(int k, int c, const Eigen::Vector4d& v);
  void push_box_cut(int k, int code);
  bool in_set(const double* pi);
  bool box_in_set(const double* pi);  // in_set()'s box part
  bool bisect(double* pi, const double* inside);  // true: pi is in the set
};

// A physical pi with K pi = theta (every body's pseudo-inertia positive definite, every armature
// >= 0), searched from s nominal_pi + K+ (theta - s K nominal_pi) (s the least-squares scale; exact
// for a scaled nominal) by sliding along the fiber, towards bodies at 2 margin x their nominal
// value. body >= 0 (or armature >= 0) names the constraint that stays violated, with its value at
// the starting point; -1: pi is physical.
struct PhysicalLift {
  Eigen::VectorXd pi;
  int body = -1, armature = -1;
  double value = 0;
};
PhysicalLift lift_to_physical(const Eigen::MatrixXd& K, const Eigen::VectorXd& nominal_pi, const Eigen::VectorXd& theta,
                              double margin);

}  // namespace mrac

namespace mrac {

class RobotModel;

// A controller's physically consistent estimate: the projection and pi_hat0 (the lift of
// theta_hat0), made by make_controller (sim) for a chain.
struct PhysicalEstimate {
  std::shared_ptr<const ChainPhysicalProjection> projection;  // copied per controller (scratch)
  Eigen::VectorXd pi_hat0;
};

}  // namespace mrac
