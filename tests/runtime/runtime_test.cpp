// The embeddable runtime (issue 11): driven by the measurements of a `mrac simulate` run in
// sampled mode, it computes the same torques (to 1e-12) from the file `mrac export` writes; the
// file round-trips exactly; reset and save/restore give a bumpless restart; a bad file is named.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "config/design.h"
#include "control/physical_projection.h"
#include "export/export_command.h"
#include "robot/chain_model.h"
#include "runtime/runtime.h"
#include "sim/simulator.h"
#include "test_util.h"

namespace mrac::testing {
namespace {

using Json = nlohmann::json;

// The runtime and the simulator's discrete controller are the same code fed the same numbers;
// the file's 17 significant digits make the round trip exact. 1e-12 N m leaves room for the
// one place they differ: nothing (measured 0).
constexpr double kSameTorque = 1e-12;

Design sampled(const std::string& file, const std::string& method) {
  Json j = Json::parse(read_text(source_path(file)));
  j["scenario"]["sampling_period"] = 1e-3;
  j["scenario"]["output_interval"] = 1e-3;
  j["scenario"]["discretization"] = method;
  return parse_design(j.dump(), file);
}

MracRuntime exported_runtime(const Design& d, const std::string& name) {
  const std::string dir = temp_dir(name);
  {
    std::ofstream out(dir + "/runtime.txt");
    write_runtime_parameters(runtime_parameters(d), out);
  }
  return MracRuntime(read_runtime_parameters(dir + "/runtime.txt"));
}

void expect_same_torques(const Design& d, const std::string& file, const std::string& method) {
  std::vector<std::vector<double>> rows;
  const SimulationResult r = simulate(d, [&](const std::vector<double>& row) { rows.push_back(row); });
  ASSERT_FALSE(r.diverged);
  MracRuntime runtime = exported_runtime(d, "runtime_" + method);
  const int n = runtime.dof();
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(std::lround(d.scenario.duration / 1e-3)) + 1);
  double worst = 0;
  std::vector<double> u(static_cast<std::size_t>(n));
  // Row k is t_k = k ms, after that sample's update: columns t, r, q, qdot, q_ref, e, u, ...
  for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
    runtime.step(&rows[k][1 + static_cast<std::size_t>(n)], &rows[k][1], u.data());
    for (int i = 0; i < n; ++i) {
      const double logged = rows[k][1 + 5 * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)];
      const double limit = d.scenario.torque_limit[i];
      const double applied = limit > 0 ? std::clamp(u[i], -limit, limit) : u[i];
      worst = std::max(worst, std::abs(applied - logged));
    }
  }
  std::printf("%s, %s: worst |u_runtime - u_simulate| over %zu samples = %.3g N m\n", file.c_str(), method.c_str(),
              rows.size() - 1, worst);
  EXPECT_LE(worst, kSameTorque);
  EXPECT_TRUE(matrices_near(Eigen::Map<const Eigen::VectorXd>(runtime.theta_hat(), runtime.num_parameters()),
                            r.final_theta_hat, kSameTorque));
}

void expect_same_torques(const std::string& file, const std::string& method) {
  expect_same_torques(sampled(file, method), file, method);
}

TEST(Runtime, GivesTheTorquesOfSimulateOnThePaperRun) { expect_same_torques("data/paper/mrac.json", "zoh"); }

TEST(Runtime, GivesTheTorquesOfSimulateUnderSaturationWithTheRemedy) {
  expect_same_torques("data/examples/saturation/arm_4kg_step_applied.json", "tustin");
}

// A noisy, quantized sampled run (the encoder and noise of data/paper/tune.json) replayed from its
// log: the q_sampled columns are what the controller measured, so the runtime fed them gives the
// logged torques; fed the plant's q instead it does not (the noise is 1e-4 rad, the quantum
// 7.67e-4 rad: torques off by far more than kSameTorque), so the test can tell the columns apart.
TEST(Runtime, ReplaysANoisyQuantizedRunFromItsSampledColumns) {
  Json j = Json::parse(read_text(source_path("data/paper/mrac.json")));
  j["scenario"]["sampling_period"] = 1e-3;
  j["scenario"]["output_interval"] = 1e-3;
  j["scenario"]["discretization"] = "zoh";
  j["scenario"]["duration"] = 3.0;
  j["scenario"]["quantization"] = {7.67e-4, 7.67e-4};
  j["scenario"]["position_noise"] = {{"std", {1e-4, 1e-4}}, {"seed", 7}};
  const Design d = parse_design(j.dump(), "noisy.json");
  const std::vector<std::string> columns = log_columns(d);
  const auto at = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  };
  ASSERT_LT(at("q_sampled2"), columns.size());
  std::vector<std::vector<double>> rows;
  ASSERT_FALSE(simulate(d, [&](const std::vector<double>& row) { rows.push_back(row); }).diverged);
  const auto replay = [&](const std::string& q_column) {
    MracRuntime runtime = exported_runtime(d, "runtime_noisy");
    const std::size_t q1 = at(q_column + "1"), q2 = at(q_column + "2"), r1 = at("r1"), u1 = at("u1"), u2 = at("u2");
    double worst = 0, u[2];
    for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
      const double q[2] = {rows[k][q1], rows[k][q2]};
      runtime.step(q, &rows[k][r1], u);
      worst = std::max({worst, std::abs(u[0] - rows[k][u1]), std::abs(u[1] - rows[k][u2])});
    }
    return worst;
  };
  const double from_samples = replay("q_sampled"), from_plant = replay("q");
  std::printf("noisy, quantized run: worst |u_runtime - u_simulate| from q_sampled %.3g N m, from q %.3g N m\n",
              from_samples, from_plant);
  EXPECT_LE(from_samples, kSameTorque);
  EXPECT_GT(from_plant, 1e-6);
  int off_grid = 0;  // every sample is a whole number of quanta
  for (const auto& row : rows)
    for (const std::size_t c : {at("q_sampled1"), at("q_sampled2")}) {
      const double steps = row[c] / 7.67e-4;
      off_grid += std::abs(steps - std::round(steps)) > 1e-9;
    }
  EXPECT_EQ(off_grid, 0);
}

// A serial chain: the 6-joint UR5-like arm with its physically consistent estimate (the default),
// 2 s at 1 kHz; and the paper's run on the paper's arm as a URDF chain, where the projection acts.
Design sampled_chain(Json j, double duration) {
  j["scenario"]["duration"] = duration;
  j["scenario"]["sampling_period"] = 1e-3;
  j["scenario"]["output_interval"] = 1e-3;
  j["scenario"]["discretization"] = "zoh";
  return parse_design(j.dump(), "chain.json");
}

TEST(Runtime, GivesTheTorquesOfSimulateOnSerialChains) {
  Json ur5 = Json::parse(read_text(source_path("data/examples/arms/ur5_mrac.json")));
  ur5["robot"]["urdf"]["file"] = source_path("data/examples/arms/ur5_like.urdf");
  const Design d = sampled_chain(ur5, 2.0);
  ASSERT_TRUE(d.controller.mrac.projection.physically_consistent);
  expect_same_torques(d, "ur5_mrac.json", "zoh");
  expect_same_torques(sampled_chain(Json::parse(paper_run_on_chain(true, false, 10.0)), 10.0), "paper_on_chain", "zoh");
}

// A chain's design at 1 kHz (ZOH) in the runtime, with an independent projection object that
// checks, after every step, that the runtime's estimate (the state's last 11 n values) is in the
// physical set: admissible, and left alone by a projection.
struct PhysicalRun {
  RuntimeParameters parameters;
  MracRuntime runtime;
  std::unique_ptr<ChainPhysicalProjection> check;
  std::vector<double> state;
  std::vector<double> u;
  int outside = 0, moved = 0;

  static RuntimeParameters load(const std::string& design, const std::string& urdf) {
    Json j = Json::parse(read_text(source_path("data/examples/arms/" + design)));
    j["robot"]["urdf"]["file"] = source_path("data/examples/arms/" + urdf);
    Design d = parse_design(j.dump(), design);
    d.scenario.sampling_period = 1e-3;
    d.scenario.discretization = Discretization::zoh;
    return runtime_parameters(d);
  }
  PhysicalRun(const std::string& design, const std::string& urdf)
      : parameters(load(design, urdf)), runtime(parameters), state(static_cast<std::size_t>(runtime.state_size())),
        u(static_cast<std::size_t>(runtime.dof())) {
    EXPECT_TRUE(parameters.mrac.projection.physically_consistent);
    const std::unique_ptr<RobotModel> model = make_runtime_model(parameters);
    const auto& chain = dynamic_cast<const ChainRobotModel&>(*model);
    runtime.save_state(state.data());
    const Eigen::VectorXd pi_hat0 = estimate();
    check = std::make_unique<ChainPhysicalProjection>(chain.base().K, chain.chain().standard_parameters(), pi_hat0,
                                                      parameters.mrac.gamma, parameters.mrac.projection,
                                                      parameters.mrac.projection.consistency_margin);
    EXPECT_TRUE(check->admissible(pi_hat0.data(), 1e-9));  // the 7-joint lift's armatures of 0 are at -3e-17
  }
  Eigen::VectorXd estimate() const {
    const int m = 11 * runtime.dof();
    return Eigen::Map<const Eigen::VectorXd>(state.data() + state.size() - m, m);
  }
  void step(int k, const std::vector<double>& q, const std::vector<double>& r) {
    ASSERT_TRUE(runtime.step(q.data(), r.data(), u.data()));
    runtime.save_state(state.data());
    Eigen::VectorXd p = estimate();
    if (!check->admissible(p.data(), 1e-9)) ++outside, ADD_FAILURE() << "sample " << k << ": the estimate left the set";
    moved += check->project(p.data(), true);  // a point of the set is left alone; else it moves
  }
  void expect_physical_throughout(int samples) const {
    EXPECT_EQ(outside, 0);
    EXPECT_EQ(moved, 0);
    EXPECT_EQ(runtime.projection_fallbacks(), 0) << "the run fits in the work bound (test of the fallback: "
                                                    "ChainPhysicalProjection.RunningOutOfWork...)";
    const ProjectionWork w = runtime.projection_work();
    EXPECT_GT(w.projections, 0);
    EXPECT_LE(w.projections, samples);  // at most one a sample
    EXPECT_GE(w.rounds, w.projections);
    EXPECT_LE(w.most_rounds, 12);
  }
};

// The invariant the projection promises: after every sample the estimate is physical and within
// the box's reach, here over the slow ramp of `bench --benchmark_filter=runtime_worst` on the
// UR5-like arm, where the projection works hardest (up to 12 rounds). Checked by an independent
// admissibility test of the state's pi_hat (its last 11 n values), with the floors of the
// runtime's own model and pi_hat0; tolerance 1e-9 of each scale: the box's trigger, the largest
// of project()'s. Before the QP took dependent cuts in, 5 of these 600 samples ended outside
// (the QP cycled or stopped short) and one took 9 ms.
TEST(Runtime, AChainsEstimateIsPhysicalAfterEverySampleOfASlowRamp) {
  PhysicalRun run("ur5_mrac.json", "ur5_like.urdf");
  const int n = run.runtime.dof();
  std::vector<double> q(static_cast<std::size_t>(n)), r(static_cast<std::size_t>(n), 0.3);
  for (int k = 0; k < 600; ++k) {
    for (double& x : q) x = 0.3 * (1 - std::exp(-0.005 * k));
    run.step(k, q, r);
  }
  run.expect_physical_throughout(600);
}

// The stress case of `bench --benchmark_filter=runtime_step_chain_7joint`: an open-loop ramp,
// where nothing converges and the adaptation pushes the estimate against its bounds at every
// sample. With the bodies' cuts a millionth of their scale above their floors it took 5.6 rounds
// a sample and 37 of the 5000 ran out of work and fell back to bisection; a thousandth above
// (docs/theory.md, "A body's cuts aim a thousandth") 2.5 and none. 4 rounds a sample on average
// leaves room for another compiler's rounding of this chaotic run and fails the millionth.
TEST(Runtime, ASevenJointEstimateIsPhysicalAfterEverySampleOfAnOpenLoopRampWithoutFallingBack) {
  PhysicalRun run("iiwa7_mrac.json", "iiwa7_like.urdf");
  const int n = run.runtime.dof();
  std::vector<double> q(static_cast<std::size_t>(n)), r(static_cast<std::size_t>(n), 1.0);
  for (int k = 0; k < 5000; ++k) {
    const double t = 1e-3 * k;
    for (int i = 0; i < n; ++i) q[static_cast<std::size_t>(i)] = (i % 2 ? 0.1 * std::sin(t) : 1 - std::exp(-t)) / (i + 1);
    run.step(k, q, r);
  }
  run.expect_physical_throughout(5000);
  const ProjectionWork w = run.runtime.projection_work();
  EXPECT_LT(static_cast<double>(w.rounds) / 5000, 4.0) << w.rounds << " rounds in 5000 samples";
}

void expect_round_trip(const Design& d, const std::string& name) {
  const RuntimeParameters p = runtime_parameters(d);
  std::ostringstream first;
  write_runtime_parameters(p, first);
  const std::string dir = temp_dir(name);
  write_text(dir + "/runtime.txt", first.str());
  std::ostringstream second;
  write_runtime_parameters(read_runtime_parameters(dir + "/runtime.txt"), second);
  EXPECT_EQ(first.str(), second.str());
}

TEST(Runtime, TheFileRoundTripsExactly) {
  expect_round_trip(sampled("data/examples/saturation/arm_4kg_step_applied.json", "zoh"), "runtime_roundtrip");
  Json iiwa = Json::parse(read_text(source_path("data/examples/arms/iiwa7_mrac.json")));
  iiwa["robot"]["urdf"]["file"] = source_path("data/examples/arms/iiwa7_like.urdf");
  expect_round_trip(sampled_chain(iiwa, 1.0), "runtime_roundtrip_chain");
}

TEST(Runtime, ResetAndRestoreGiveABumplessRestart) {
  MracRuntime a = exported_runtime(sampled("data/paper/mrac.json", "zoh"), "runtime_restore");
  const double r[2] = {1, 1};
  double u[2];
  auto q_of = [](int k) { return std::array<double, 2>{1 - std::exp(-0.002 * k), 0.5 * std::sin(0.003 * k)}; };
  for (int k = 0; k < 500; ++k) a.step(q_of(k).data(), r, u);
  std::vector<double> saved(static_cast<std::size_t>(a.state_size()));
  a.save_state(saved.data());
  std::vector<double> first;
  for (int k = 500; k < 1000; ++k) {
    a.step(q_of(k).data(), r, u);
    first.insert(first.end(), u, u + 2);
  }
  ASSERT_TRUE(a.restore_state(saved.data(), a.state_size()));
  std::vector<double> again;
  for (int k = 500; k < 1000; ++k) {
    a.step(q_of(k).data(), r, u);
    again.insert(again.end(), u, u + 2);
  }
  EXPECT_EQ(first, again);
  a.reset();
  MracRuntime fresh = exported_runtime(sampled("data/paper/mrac.json", "zoh"), "runtime_fresh");
  double ua[2], ub[2];
  for (int k = 0; k < 100; ++k) {
    a.step(q_of(k).data(), r, ua);
    fresh.step(q_of(k).data(), r, ub);
    ASSERT_EQ(ua[0], ub[0]);
    ASSERT_EQ(ua[1], ub[1]);
  }
}

TEST(Runtime, ABadFileIsNamedWithItsLine) {
  const std::string dir = temp_dir("runtime_bad");
  std::ostringstream good;
  write_runtime_parameters(runtime_parameters(sampled("data/paper/mrac.json", "zoh")), good);
  std::string text = good.str();
  text.replace(text.find("sample_period 0.001"), 19, "sample_period 1ms");
  write_text(dir + "/runtime.txt", text);
  try {
    read_runtime_parameters(dir + "/runtime.txt");
    FAIL() << "accepted a bad number";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/runtime.txt:6: sample_period: \"1ms\" is not a number"), std::string::npos)
        << e.what();
  }
  write_text(dir + "/other.txt", "{\"robot\": 1}\n");
  EXPECT_THROW(read_runtime_parameters(dir + "/other.txt"), std::runtime_error);
}

// What an integrator's edits or tools do to the file: each refused at its line and key, where
// the reader once crashed (an empty denominator), ran on NaN (gamma nan) or dropped a feature
// without a word (a misspelt key); and what is harmless (CRLF, a byte-order mark) is read.
TEST(Runtime, AnEditedFileIsRefusedByKeyAndLineOrReadAsWritten) {
  const std::string dir = temp_dir("runtime_edited");
  std::ostringstream good;
  write_runtime_parameters(runtime_parameters(sampled("data/paper/mrac.json", "zoh")), good);
  const std::string text = good.str();
  const auto replaced = [&text](const std::string& key, const std::string& values) {
    std::string t = text;
    const auto at = t.find("\n" + key + " ") + 1;
    t.replace(at, t.find('\n', at) - at, key + " " + values);
    return t;
  };
  struct Case {
    std::string text, key, rule;
  };
  const std::vector<Case> cases = {
      {replaced("joint1.W_m.den", ""), "joint1.W_m.den", "needs order 2 to 3"},
      {replaced("joint1.W_m.num", "1 2 3 4"), "joint1.W_m.num", "strictly proper"},
      {replaced("gamma", "nan 1 1 1 1"), "gamma", "\"nan\" is not finite"},
      {replaced("gamma", "1e999 1 1 1 1"), "gamma", "is not a number"},
      {replaced("adaptation_sign", "7"), "adaptation_sign", "must be 1 or -1"},
      {replaced("observer.L1", "-1 100"), "observer.L1", "must be > 0"},
      {replaced("torque_limit", "-5 0"), "torque_limit", "must be >= 0"},
      {replaced("joints", "2.9"), "joints", "whole number"},
      {text + "torque_limt 5 5\n", "torque_limt", "unknown key"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.key + ": " + c.rule);
    write_text(dir + "/runtime.txt", c.text);
    try {
      read_runtime_parameters(dir + "/runtime.txt");
      ADD_FAILURE() << "accepted";
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(dir + "/runtime.txt:"), std::string::npos) << m;
      EXPECT_NE(m.find(c.key + ": "), std::string::npos) << m;
      EXPECT_NE(m.find(c.rule), std::string::npos) << m;
    }
  }
  // Another version of the format is named as such.
  std::string version = text;
  version.replace(0, version.find('\n'), "mrac-runtime 2");
  write_text(dir + "/runtime.txt", version);
  try {
    read_runtime_parameters(dir + "/runtime.txt");
    ADD_FAILURE() << "version 2 accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":1: format version 2; this library reads 1"), std::string::npos) << e.what();
  }
  // CRLF line ends and a byte-order mark: the same parameters.
  std::string crlf = "\xEF\xBB\xBF";
  for (char ch : text) crlf += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
  write_text(dir + "/runtime.txt", crlf);
  std::ostringstream again;
  write_runtime_parameters(read_runtime_parameters(dir + "/runtime.txt"), again);
  EXPECT_EQ(again.str(), text);
}

// A bad sample (NaN or inf from a driver) is refused: the last torque is held and the state is
// kept, so that the run goes on as if the sample had been skipped; a wrong-sized or non-finite
// state is not restored; parameters of the wrong size are refused by name at construction.
TEST(Runtime, BadSamplesStatesAndParametersAreRefused) {
  const Design d = sampled("data/paper/mrac.json", "zoh");
  MracRuntime a = exported_runtime(d, "runtime_nan_a"), b = exported_runtime(d, "runtime_nan_b");
  const double r[2] = {1, 1}, nan = std::numeric_limits<double>::quiet_NaN();
  double ua[2], ub[2];
  auto q_of = [](int k) { return std::array<double, 2>{1 - std::exp(-0.002 * k), 0.5 * std::sin(0.003 * k)}; };
  for (int k = 0; k < 200; ++k) {
    ASSERT_TRUE(a.step(q_of(k).data(), r, ua));
    b.step(q_of(k).data(), r, ub);
  }
  const double bad_q[2] = {nan, 0.1}, bad_r[2] = {1, std::numeric_limits<double>::infinity()};
  double held[2];
  EXPECT_FALSE(a.step(bad_q, r, held));
  EXPECT_EQ(held[0], ua[0]);
  EXPECT_EQ(held[1], ua[1]);
  EXPECT_FALSE(a.step(q_of(200).data(), bad_r, held));
  for (int k = 200; k < 400; ++k) {
    a.step(q_of(k).data(), r, ua);
    b.step(q_of(k).data(), r, ub);
    ASSERT_EQ(ua[0], ub[0]) << k;
    ASSERT_EQ(ua[1], ub[1]) << k;
  }
  std::vector<double> state(static_cast<std::size_t>(a.state_size()));
  a.save_state(state.data());
  EXPECT_FALSE(a.restore_state(state.data(), a.state_size() - 1));
  state[0] = nan;
  EXPECT_FALSE(a.restore_state(state.data(), a.state_size()));
  a.step(q_of(400).data(), r, ua);
  b.step(q_of(400).data(), r, ub);
  EXPECT_EQ(ua[0], ub[0]);  // neither restore changed the state
  // Sized arrays: one of another size is refused (u untouched, the state kept); the right sizes
  // step as the raw pointers do.
  const std::vector<double> q3 = {0.1, 0.2, 0.3}, r2 = {1, 1};
  std::vector<double> u3(3, -7.0), u2(2);
  EXPECT_FALSE(a.step(q3, r2, u2));
  EXPECT_FALSE(a.step(std::span<const double>(q3.data(), 2), q3, u2));  // r alone of another size
  EXPECT_FALSE(a.step(std::span<const double>(q3.data(), 2), r2, u3));
  EXPECT_EQ(u3, std::vector<double>(3, -7.0));
  const auto q401 = q_of(401);
  EXPECT_TRUE(a.step(std::span<const double>(q401), r2, u2));
  b.step(q401.data(), r, ub);
  EXPECT_EQ(u2[0], ub[0]);
  EXPECT_EQ(u2[1], ub[1]);
  RuntimeParameters short_theta = runtime_parameters(d);
  short_theta.theta_hat0.conservativeResize(3);
  try {
    MracRuntime c(short_theta);
    ADD_FAILURE() << "a 3-value theta_hat0 accepted for 5 parameters";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("theta_hat0: needs 5 values (got 3)"), std::string::npos) << e.what();
  }
}

TEST(Runtime, ExportRefusesWhatTheRuntimeCannotRun) {
  const std::string dir = temp_dir("export_bad");
  const CommandResult r = run_mrac("export " + source_path("data/paper/mrac.json") + " --out " + dir + "/out");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("scenario.sampling_period: is required: the runtime runs once per sample period [s]"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
  // Sampled but hybrid (no discretization): exported as ZOH, and said, since simulate runs the
  // continuous controller for that design.
  Json hybrid = Json::parse(read_text(source_path("data/paper/mrac.json")));
  hybrid["scenario"]["sampling_period"] = 1e-3;
  write_text(dir + "/hybrid.json", hybrid.dump());
  const CommandResult h = run_mrac("export " + dir + "/hybrid.json --out " + dir + "/hybrid");
  EXPECT_EQ(h.status, 0) << h.err;
  EXPECT_NE(h.err.find("scenario.discretization is \"none\" (the hybrid controller)"), std::string::npos) << h.err;
}

// examples/runtime_loop.cpp integrates the plant by RK4 (10 steps per sample), mrac simulate by
// dopri5 at rtol 1e-6; it prints theta_hat to 4 decimals. 1e-3 covers both (measured: equal to
// the printed digits).
constexpr double kPlantIntegrators = 1e-3;

// Runs examples/runtime_loop on the export of d for its duration with reference r on every
// joint, and compares the theta_hat it prints with mrac simulate's.
void expect_example_ends_where_simulate_does(const Design& d, const std::string& name, const std::string& r) {
  const std::string dir = temp_dir(name);
  {
    std::ofstream out(dir + "/runtime.txt");
    write_runtime_parameters(runtime_parameters(d), out);
  }
  std::ostringstream command;
  command << MRAC_RUNTIME_LOOP << " " << dir << "/runtime.txt " << d.scenario.duration << " " << r;
  FILE* pipe = popen(command.str().c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string line;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) line += buffer;
  ASSERT_EQ(pclose(pipe), 0) << line;
  const auto at = line.find("theta_hat = (");
  ASSERT_NE(at, std::string::npos) << line;
  std::vector<double> values;
  const char* c = line.c_str() + at + 13;
  for (char* end = nullptr;; c = end + 1) {
    values.push_back(std::strtod(c, &end));
    if (end == c || *end != ',') break;
  }
  const SimulationResult result = simulate(d);
  ASSERT_EQ(values.size(), static_cast<std::size_t>(result.final_theta_hat.size())) << line;
  EXPECT_TRUE(matrices_near(Eigen::Map<const Eigen::VectorXd>(values.data(), result.final_theta_hat.size()),
                            result.final_theta_hat, kPlantIntegrators))
      << line;
}

TEST(RuntimeExample, TheControlLoopEndsWhereSimulateDoes) {
  expect_example_ends_where_simulate_does(sampled("data/paper/mrac.json", "zoh"), "runtime_example", "1");
  // The 6-joint arm, whose plant has joint friction (runtime.txt's plant_friction) and whose
  // design compensates it.
  Json ur5 = Json::parse(read_text(source_path("data/examples/arms/ur5_mrac.json")));
  ur5["robot"]["urdf"]["file"] = source_path("data/examples/arms/ur5_like.urdf");
  ASSERT_EQ(ur5["scenario"]["reference"]["amplitude"], 0.3);
  expect_example_ends_where_simulate_does(sampled_chain(ur5, 2.0), "runtime_example_chain", "0.3");
}

}  // namespace
}  // namespace mrac::testing
