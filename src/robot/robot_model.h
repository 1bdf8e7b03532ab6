// Rigid-body models linear in their parameters: D(q) q'' + C(q, q') q' + g(q) = Y(q, q', a) theta
// with a = q''. The model is constant; the parameters theta are passed in, so one model serves
// the plant (true theta) and a controller (estimate) at once. A model may keep scratch or the
// latest sines and cosines inside (ChainRobotModel, TwoLinkPlanar): results depend on the
// arguments alone, but one model object is used by one thread at a time.
// Outputs are written into caller-sized matrices (no allocation when sized right).
// Units: q [rad], q' [rad/s], a [rad/s^2], torques [N m].
#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <vector>

#include "common/anchored_sincos.h"
#include "robot/robot_spec.h"

namespace mrac {


class RobotModel {
 public:
  virtual ~RobotModel() = default;
  virtual int dof() const = 0;             // n
  virtual int num_parameters() const = 0;  // p
  // Parameters that only multiply accelerations (zero columns of Y(q, q', 0)).
  virtual std::vector<int> inertia_only_parameters() const = 0;

  // D(q): n x n, symmetric positive definite for physical theta.
  virtual void mass_matrix(const Eigen::VectorXd& theta, const Eigen::VectorXd& q,
                           Eigen::Ref<Eigen::MatrixXd> D) const = 0;
  // C(q, q'): n x n, with D' - 2C skew-symmetric (Christoffel form).
  virtual void coriolis(const Eigen::VectorXd& theta, const Eigen::VectorXd& q,
                        const Eigen::VectorXd& qdot, Eigen::Ref<Eigen::MatrixXd> C) const = 0;
  virtual void gravity(const Eigen::VectorXd& theta, const Eigen::VectorXd& q,
                       Eigen::Ref<Eigen::VectorXd> g) const = 0;
  // Y(q, q', a): n x p with Y theta = D(q) a + C(q, q') q' + g(q).
  virtual void regressor(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                         const Eigen::VectorXd& a, Eigen::Ref<Eigen::MatrixXd> Y) const = 0;
  // Forward dynamics q'' = D(q)^-1 (tau - C(q, q') q' - g(q)) [rad/s^2] for a torque tau [N m],
  // when the model has a closed form that is cheaper than assembling D, C, g and factoring D (the
  // simulator's plant calls it at every right-hand side). Returns false when it has none; the
  // caller then assembles and factors. Precondition: D(q) positive definite (physical theta).
  virtual bool forward_dynamics(const Eigen::VectorXd& /*theta*/, const Eigen::VectorXd& /*q*/,
                                const Eigen::VectorXd& /*qdot*/, const Eigen::VectorXd& /*tau*/,
                                Eigen::Ref<Eigen::VectorXd> /*qddot*/) const {
    return false;
  }
};

// The paper's two-link planar arm (section 4), theta = [theta1..theta5]:
//   D = [[t1 + t2 + 2 t3 cos q2, t2 + t3 cos q2], [t2 + t3 cos q2, t2]]
//   C = [[-t3 s2 q2', -t3 s2 (q1' + q2')], [t3 s2 q1', 0]]
//   g = [t4 g0 cos(q1 + o) + t5 g0 cos(q1 + q2 + o), t5 g0 cos(q1 + q2 + o)]
// with o = q1_offset (0: q1 measured from the horizontal as in the paper; -pi/2: hanging down).
class TwoLinkPlanar final : public RobotModel {
 public:
  explicit TwoLinkPlanar(double gravity = 9.81, double q1_offset = 0.0)
      : g0_(gravity), offset_(q1_offset) {}
  int dof() const override { return 2; }
  int num_parameters() const override { return 5; }
  std::vector<int> inertia_only_parameters() const override { return {0, 1}; }
  void mass_matrix(const Eigen::VectorXd& theta, const Eigen::VectorXd& q,
                   Eigen::Ref<Eigen::MatrixXd> D) const override;
  void coriolis(const Eigen::VectorXd& theta, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                Eigen::Ref<Eigen::MatrixXd> C) const override;
  void gravity(const Eigen::VectorXd& theta, const Eigen::VectorXd& q,
               Eigen::Ref<Eigen::VectorXd> g) const override;
  void regressor(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, const Eigen::VectorXd& a,
                 Eigen::Ref<Eigen::MatrixXd> Y) const override;
  // One sine-cosine pair per joint angle and Cramer's rule on the 2 x 2 D.
  bool forward_dynamics(const Eigen::VectorXd& theta, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                        const Eigen::VectorXd& tau, Eigen::Ref<Eigen::VectorXd> qddot) const override;

 private:
  // The latest angles' sine and cosine: the simulator's plant and a controller's regressor see
  // the same q at a sample, and at every right-hand side of a continuous run without
  // quantization, and sin and cos are most of either's cost. The same bits in, the same bits out;
  // but kept in the object, so one TwoLinkPlanar is used by one thread at a time.
  struct SinCos {
    double angle = std::numeric_limits<double>::quiet_NaN();  // [rad]
    double s = angle, c = angle;
    AnchoredSinCos anchored;
    void at(double x);  // s = sin(x), c = cos(x), computed unless x is the last angle
  };
  struct Angles {
    double c1, s2, c2, c12;  // cos(q1 + o), sin q2, cos q2, cos(q1 + q2 + o)
  };
  Angles angles(const Eigen::VectorXd& q) const;

  double g0_, offset_;
  mutable SinCos trig_[2];  // q1 + o, q2
};

// The model a design's robot section describes. Throws InputError when it names none.
std::unique_ptr<RobotModel> make_robot_model(const RobotSpec& spec);

}  // namespace mrac
