// Reference inputs r(t) (sim/reference_signal.h) against their closed forms.
#include "sim/reference_signal.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mrac {
namespace {

// sin of arguments up to ~100 rad in double: a few ulps of the argument, ~1e-14.
constexpr double kTrig = 1e-12;

SignalSpec step(double amplitude, double time) {
  SignalSpec s;
  s.type = "step";
  s.kind = SignalKind::step;
  s.amplitude = amplitude;
  s.time = time;
  return s;
}

SignalSpec periodic(const std::string& type, double amplitude, double frequency, double phase, double offset) {
  SignalSpec s;
  s.type = type;
  s.kind = type == "sine" ? SignalKind::sine : SignalKind::square;
  s.amplitude = amplitude;
  s.frequency = frequency;
  s.phase = phase;
  s.offset = offset;
  return s;
}

TEST(SimReferenceSignal, StepIsZeroBeforeAndAmplitudeFromItsTime) {
  const SignalSpec s = step(0.7, 1.5);
  EXPECT_EQ(evaluate_signal(s, 0.0), 0.0);
  EXPECT_EQ(evaluate_signal(s, 1.4999), 0.0);
  EXPECT_EQ(evaluate_signal(s, 1.5), 0.7);  // right-continuous
  EXPECT_EQ(evaluate_signal(s, 9.0), 0.7);
  EXPECT_EQ(signal_breakpoints(s, 10.0), std::vector<double>{1.5});
  EXPECT_TRUE(signal_breakpoints(step(1, 0), 10.0).empty());   // a jump at 0 is the initial value
  EXPECT_TRUE(signal_breakpoints(step(1, 12), 10.0).empty());  // after the end
}

TEST(SimReferenceSignal, StepsHoldEachValueFromItsTime) {
  SignalSpec s;
  s.type = "steps";
  s.kind = SignalKind::steps;
  s.times = {0.5, 1.0, 2.0};
  s.values = {1.0, -0.5, 0.25};
  EXPECT_EQ(evaluate_signal(s, 0.0), 0.0);
  EXPECT_EQ(evaluate_signal(s, 0.5), 1.0);
  EXPECT_EQ(evaluate_signal(s, 0.99), 1.0);
  EXPECT_EQ(evaluate_signal(s, 1.0), -0.5);
  EXPECT_EQ(evaluate_signal(s, 1.7), -0.5);
  EXPECT_EQ(evaluate_signal(s, 2.0), 0.25);
  EXPECT_EQ(evaluate_signal(s, 50.0), 0.25);
  EXPECT_EQ(signal_breakpoints(s, 1.5), (std::vector<double>{0.5, 1.0}));
}

TEST(SimReferenceSignal, SineIsOffsetPlusAmplitudeSin) {
  const SignalSpec s = periodic("sine", 0.3, 2.0, 0.4, 0.1);
  for (double t : {0.0, 0.1, 0.37, 1.25, 7.9})
    EXPECT_NEAR(evaluate_signal(s, t), 0.1 + 0.3 * std::sin(2 * M_PI * 2.0 * t + 0.4), kTrig) << t;
  // A quarter period after t = 0 with phase 0: the peak.
  EXPECT_NEAR(evaluate_signal(periodic("sine", 0.3, 2.0, 0.0, 0.0), 0.125), 0.3, kTrig);
  EXPECT_TRUE(signal_breakpoints(s, 10.0).empty());  // continuous
}

TEST(SimReferenceSignal, SquareAlternatesAtHalfPeriods) {
  const SignalSpec s = periodic("square", 0.5, 2.0, 0.0, 0.2);  // period 0.5 s
  EXPECT_EQ(evaluate_signal(s, 0.0), 0.7);
  EXPECT_EQ(evaluate_signal(s, 0.1), 0.7);
  EXPECT_EQ(evaluate_signal(s, 0.3), -0.3);
  EXPECT_EQ(evaluate_signal(s, 0.6), 0.7);
  EXPECT_EQ(evaluate_signal(s, 0.9), -0.3);
  // Jumps at k / (2 f) = 0.25 k, inside (0, 1.3).
  const std::vector<double> b = signal_breakpoints(s, 1.3);
  const std::vector<double> expected{0.25, 0.5, 0.75, 1.0, 1.25};
  ASSERT_EQ(b.size(), expected.size());
  for (std::size_t i = 0; i < b.size(); ++i) EXPECT_NEAR(b[i], expected[i], kTrig) << i;
}

TEST(SimReferenceSignal, SquareBreakpointsFollowThePhase) {
  // phase pi/2 at f = 1 Hz: sin(2 pi t + pi/2) = cos(2 pi t) changes sign at 0.25, 0.75, ...
  const SignalSpec s = periodic("square", 1.0, 1.0, M_PI / 2, 0.0);
  EXPECT_EQ(evaluate_signal(s, 0.0), 1.0);
  EXPECT_EQ(evaluate_signal(s, 0.5), -1.0);
  const std::vector<double> b = signal_breakpoints(s, 2.0);
  const std::vector<double> expected{0.25, 0.75, 1.25, 1.75};
  ASSERT_EQ(b.size(), expected.size());
  for (std::size_t i = 0; i < b.size(); ++i) EXPECT_NEAR(b[i], expected[i], kTrig) << i;
  // A negative phase: sin(2 pi t - pi/2) = -cos(2 pi t), same crossings, opposite values.
  const SignalSpec n = periodic("square", 1.0, 1.0, -M_PI / 2, 0.0);
  EXPECT_EQ(evaluate_signal(n, 0.5), 1.0);
  const std::vector<double> bn = signal_breakpoints(n, 2.0);
  ASSERT_EQ(bn.size(), expected.size());
  for (std::size_t i = 0; i < bn.size(); ++i) EXPECT_NEAR(bn[i], expected[i], kTrig) << i;
}

TEST(SimReferenceSignal, SquareTakesItsNewValueAtEachBreakpoint) {
  // Like the step (right-continuous), the value at a jump time must be the value after it:
  // the simulator starts each segment at a breakpoint and evaluates r there.
  const SignalSpec s = periodic("square", 1.0, 1.0, 0.0, 0.0);
  const std::vector<double> b = signal_breakpoints(s, 3.0);  // 0.5, 1, 1.5, 2, 2.5
  ASSERT_EQ(b.size(), 5u);
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double after = evaluate_signal(s, b[i] + 1e-6);
    const double before = evaluate_signal(s, b[i] - 1e-6);
    ASSERT_NE(after, before) << "not a jump at " << b[i];
    EXPECT_EQ(evaluate_signal(s, b[i]), after) << "at t = " << b[i];
  }
}

TEST(SimReferenceSignal, SinesAreASumOfSines) {
  SignalSpec s;
  s.type = "sines";
  s.kind = SignalKind::sines;
  s.amplitudes = {0.2, 0.05};
  s.frequencies = {0.5, 3.0};
  s.phases = {0.0, 1.0};
  s.offset = -0.1;
  for (double t : {0.0, 0.2, 1.1, 4.4})
    EXPECT_NEAR(evaluate_signal(s, t),
                -0.1 + 0.2 * std::sin(2 * M_PI * 0.5 * t) + 0.05 * std::sin(2 * M_PI * 3.0 * t + 1.0), kTrig)
        << t;
  EXPECT_TRUE(signal_breakpoints(s, 10.0).empty());
}

}  // namespace
}  // namespace mrac
