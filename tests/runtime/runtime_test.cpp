// The embeddable runtime (issue 11): driven by the measurements of a `mrac simulate` run in
// sampled mode, it computes the same torques (to 1e-12) from the file `mrac export` writes; the
// file round-trips exactly; reset and save/restore give a bumpless restart; a bad file is named.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "config/design.h"
#include "export/export_command.h"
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
  a.restore_state(saved.data());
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

TEST(Runtime, ExportRefusesWhatTheRuntimeCannotRun) {
  const std::string dir = temp_dir("export_bad");
  const CommandResult r = run_mrac("export " + source_path("data/paper/mrac.json") + " --out " + dir + "/out");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("scenario.sampling_period: is required: the runtime runs once per sample period [s]"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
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
