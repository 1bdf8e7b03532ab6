// Oracles: the paper's printed gains; eq. (23) evaluated directly (complex arithmetic written
// here, independent of the library's polynomial code) against W_m at random complex s; the
// definitions (29) and (36) of W_eta and W_phi; every refusal case.
#include "synth/mrac_synthesis.h"

#include <gtest/gtest.h>

#include <random>

#include "common/error.h"

namespace mrac {
namespace {

using cd = std::complex<double>;

// Relative tolerance for identities that hold exactly in real arithmetic: rounding over a few
// dozen operations on coefficients up to ~1e6 stays far below 1e-9 relative.
constexpr double kIdentityTol = 1e-9;

TransferFunction tf(std::vector<double> num, std::vector<double> den) {
  return {Eigen::Map<Eigen::VectorXd>(num.data(), num.size()), Eigen::Map<Eigen::VectorXd>(den.data(), den.size())};
}

// Eq. (23), evaluated from the gains with complex arithmetic only.
cd W_eq23(const JointGains& g, cd s) {
  const cd lam = s + g.lambda;
  return g.k * lam / (s * s * (lam - g.d1 * g.l) - g.d0 * lam - g.d2 * g.l);
}

cd eval_poly(const std::vector<double>& c, cd s) {
  cd acc = 0;
  for (double x : c) acc = acc * s + x;
  return acc;
}

TEST(MracSynthesis, PaperDesignGivesPrintedGains) {
  SynthesisOptions o;
  o.lambda = 10;
  const JointGains g = synthesize_joint(tf({25}, {1, 10, 25}), o, "reference_model");
  // Exact: every operation is on small integers.
  EXPECT_EQ(g.d0, -125);
  EXPECT_EQ(g.d1, -10);
  EXPECT_EQ(g.d2, 1000);
  EXPECT_EQ(g.k, 25);
  EXPECT_EQ(g.l, 1);
  EXPECT_EQ(g.lambda, 10);
  EXPECT_LT(g.matching_error, kIdentityTol);
  // Closed-loop poles: the reference model's double pole at -5 and lambda's pole at -10.
  std::vector<double> re;
  for (int i = 0; i < g.poles.size(); ++i) re.push_back(g.poles[i].real());
  std::sort(re.begin(), re.end());
  EXPECT_NEAR(re[0], -10, 1e-6);
  EXPECT_NEAR(re[1], -5, 1e-4);  // a double root: the eigenvalue error is ~sqrt(eps)
  EXPECT_NEAR(re[2], -5, 1e-4);
}

struct RandomModel {
  TransferFunction W_m;
  std::vector<double> num, den;
};

RandomModel random_second_order(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.1, 50.0), lead(0.2, 5.0);
  const double a1 = u(rng), a0 = u(rng), b0 = u(rng) * (rng() % 2 ? 1 : -1), c = lead(rng);
  std::vector<double> num{c * b0}, den{c, c * a1, c * a0};  // any leading coefficient
  return {tf(num, den), num, den};
}

RandomModel random_third_order(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.2, 20.0), lead(0.2, 5.0);
  // Stable denominator from random poles: a real pole and a pair (or three real poles).
  const double p1 = u(rng), sigma = u(rng), omega = u(rng) * (rng() % 2);
  const double a2 = p1 + 2 * sigma, a1 = 2 * sigma * p1 + sigma * sigma + omega * omega,
               a0 = p1 * (sigma * sigma + omega * omega);
  const double z = u(rng), b1 = u(rng), c = lead(rng);
  std::vector<double> num{c * b1, c * b1 * z}, den{c, c * a2, c * a1, c * a0};
  return {tf(num, den), num, den};
}

void expect_matches(const JointGains& g, const RandomModel& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  for (int i = 0; i < 200; ++i) {
    const cd s(u(rng), u(rng));
    const cd wm = eval_poly(m.num, s) / eval_poly(m.den, s);
    const cd w = W_eq23(g, s);
    if (std::abs(wm) < 1e-12 || !std::isfinite(std::abs(w))) continue;  // at a zero or a pole
    ASSERT_LT(std::abs(w - wm) / std::abs(wm), 1e-7) << "at s = " << s;
  }
}

TEST(MracSynthesis, MatchesRandomSecondOrderModelsAtRandomComplexPoints) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> lam(0.5, 40.0), ell(0.2, 3.0);
  for (int trial = 0; trial < 100; ++trial) {
    const RandomModel m = random_second_order(rng);
    SynthesisOptions o;
    o.lambda = lam(rng);
    o.l = ell(rng) * (trial % 3 == 0 ? -1 : 1);
    const JointGains g = synthesize_joint(m.W_m, o, "reference_model");
    EXPECT_EQ(g.structure, "second_order");
    // 1e-7: near-cancelling poles and zeros at |s| ~ 40 amplify rounding of O(1e5) coefficients.
    expect_matches(g, m, rng);
    EXPECT_LT(g.matching_error, 1e-8);
  }
}

TEST(MracSynthesis, MatchesRandomThirdOrderModelsWithZero) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 100; ++trial) {
    const RandomModel m = random_third_order(rng);
    SynthesisOptions o;
    const JointGains g = synthesize_joint(m.W_m, o, "reference_model");
    EXPECT_EQ(g.structure, "third_order_with_zero");
    EXPECT_NEAR(g.lambda, m.num[1] / m.num[0], 1e-12 * g.lambda);
    expect_matches(g, m, rng);
  }
}

TEST(MracSynthesis, ErrorFiltersFollowTheirDefinitions) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  for (int trial = 0; trial < 40; ++trial) {
    const RandomModel m = trial % 2 ? random_second_order(rng) : random_third_order(rng);
    SynthesisOptions o;
    if (trial % 2) o.lambda = 7.5;
    const JointGains g = synthesize_joint(m.W_m, o, "reference_model");
    for (int i = 0; i < 50; ++i) {
      const cd s(u(rng), u(rng));
      const cd lam = s + g.lambda;
      const cd den = s * s * (lam - g.d1 * g.l) - g.d0 * lam - g.d2 * g.l;
      const cd eta = (lam - g.d1 * g.l) / den;            // eq. (29)
      const cd phi = (g.d0 * lam + g.d2 * g.l) / den;     // eq. (36)
      EXPECT_LT(std::abs(g.W_eta(s) - eta), kIdentityTol * std::max(1.0, std::abs(eta)));
      EXPECT_LT(std::abs(g.W_phi(s) - phi), kIdentityTol * std::max(1.0, std::abs(phi)));
      // eq. (35): W_phi = s^2 W_eta - 1
      EXPECT_LT(std::abs(g.W_phi(s) - (s * s * g.W_eta(s) - 1.0)), 1e-7 * std::max(1.0, std::abs(phi)));
    }
  }
}

TEST(MracSynthesis, PerJointModelsGivePerJointGains) {
  SynthesisOptions o;
  o.lambda = 10;
  const auto r = synthesize_mrac({tf({25}, {1, 10, 25}), tf({100}, {1, 20, 100})}, o, {"rm[0]", "rm[1]"});
  ASSERT_EQ(r.joints.size(), 2u);
  EXPECT_EQ(r.joints[0].d0, -125);
  EXPECT_EQ(r.joints[1].d0, -(20 * 10 + 100));
  EXPECT_EQ(r.joints[1].k, 100);
  EXPECT_LT(r.max_matching_error, kIdentityTol);
}

void expect_refused(const TransferFunction& W_m, std::optional<double> lambda, double l,
                    const std::string& fragment) {
  SynthesisOptions o;
  o.lambda = lambda;
  o.l = l;
  try {
    synthesize_joint(W_m, o, "reference_model");
    ADD_FAILURE() << "accepted, expected refusal with: " << fragment;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(MracSynthesis, RefusesWhatTheStructureCannotMatch) {
  expect_refused(tf({25}, {1, -10, 25}), 10, 1, "unstable");
  expect_refused(tf({25}, {1, 0, 25}), 10, 1, "marginally stable");
  expect_refused(tf({25}, {1, 25}), 10, 1, "relative degree must be 2");
  expect_refused(tf({1, 25}, {1, 10, 25}), 10, 1, "relative degree must be 2");
  expect_refused(tf({1, 1, 1}, {1, 4, 6, 4, 1}), 10, 1, "too high");
  expect_refused(tf({1}, {1, 4, 6, 4, 1}), 10, 1, "relative degree");
  expect_refused(tf({1, -2}, {1, 3, 3, 1}), std::nullopt, 1, "open left half plane");
  expect_refused(tf({1, 0}, {1, 3, 3, 1}), std::nullopt, 1, "open left half plane");
  expect_refused(tf({1, 2}, {1, 3, 3, 1}), 5.0, 1, "must equal the reference model's zero");
  expect_refused(tf({25}, {1, 10, 25}), -1.0, 1, "must be > 0");
  expect_refused(tf({25}, {1, 10, 25}), 0.0, 1, "must be > 0");
  expect_refused(tf({25}, {1, 10, 25}), std::nullopt, 1, "is required for a second-order");
  expect_refused(tf({25}, {1, 10, 25}), 10, 0.0, "non-zero");
  expect_refused(tf({0}, {1, 10, 25}), 10, 1, "numerator must not be zero");
  expect_refused(tf({1}, {0, 0, 5}), 10, 1, "denominator must have degree");
}

TEST(MracSynthesis, ThirdOrderAcceptsMatchingLambda) {
  SynthesisOptions o;
  o.lambda = 2.0;
  const JointGains g = synthesize_joint(tf({3, 6}, {1, 3, 3, 1}), o, "rm");
  EXPECT_EQ(g.lambda, 2.0);
  EXPECT_LT(g.matching_error, kIdentityTol);
}

// A lambda so far from the model's poles that the gains overflow (1e300) or the realized loop
// cancels away in double precision (1e100: W matches W_m to 500, not to rounding) is refused
// at controller.lambda, where synthesis reported null gains or exit 0 before.
TEST(MracSynthesis, ALambdaBeyondDoublePrecisionIsRefused) {
  for (const double lambda : {1e300, 1e100}) {
    SynthesisOptions o;
    o.lambda = lambda;
    o.lambda_path = "d.json: controller.lambda";
    try {
      synthesize_mrac({tf({25}, {1, 10, 25})}, o, {"d.json: reference_model"});
      ADD_FAILURE() << "lambda " << lambda << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("d.json: controller.lambda: the synthesized", 0), 0u) << e.what();
    }
  }
  SynthesisOptions ok;
  ok.lambda = 1e3;  // three decades from the poles: matched to rounding
  const SynthesisResult r = synthesize_mrac({tf({25}, {1, 10, 25})}, ok, {"d.json: reference_model"});
  EXPECT_LT(r.max_matching_error, 1e-12);
}

}  // namespace
}  // namespace mrac
