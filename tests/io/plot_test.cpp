// Plots (issue 13): the gnuplot scripts PlotSpec writes (lines, dashes, colour pairing, inline
// data, key placement), and what simulate and tune draw: torque limits, true parameter values
// stepping at the payload, projection bounds, no estimates under computed torque, the tuner's
// stage boundary; metrics.json's payload entry. The scripts are read, not the images.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "config/design.h"
#include "io/plot.h"
#include "sim/simulation_outputs.h"
#include "test_util.h"
#include "tune/tune_command.h"

namespace mrac {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using testing::read_text;
using testing::source_path;
using testing::temp_dir;
using testing::write_text;

// The values of the horizontal lines (constant functions in the plot command) of a script,
// from its first plot command (the PNG's; the SVG's repeats it).
std::vector<double> hline_values(const std::string& script) {
  std::vector<double> out;
  const std::string plot = script.substr(script.find("\nplot "), script.find("unset output") - script.find("\nplot "));
  static const std::regex line(R"((?:^|\n)(?:plot |\s+)(-?[0-9][0-9.eE+-]*) with lines)");
  for (auto it = std::sregex_iterator(plot.begin(), plot.end(), line); it != std::sregex_iterator(); ++it)
    out.push_back(std::stod((*it)[1]));
  return out;
}

std::vector<double> vline_values(const std::string& script) {
  std::vector<double> out;
  static const std::regex arrow(R"(set arrow \d+ from first (\S+), graph 0)");
  for (auto it = std::sregex_iterator(script.begin(), script.end(), arrow); it != std::sregex_iterator(); ++it)
    out.push_back(std::stod((*it)[1]));
  return out;
}

// The rows of inline data block `name` ("$series3") as (x, y).
std::vector<std::pair<double, double>> data_block(const std::string& script, const std::string& name) {
  std::vector<std::pair<double, double>> out;
  const auto begin = script.find(name + " << EOD\nx,y\n");
  if (begin == std::string::npos) return out;
  std::istringstream in(script.substr(begin + name.size() + 12, script.find("EOD\n", begin + name.size() + 8) - begin));
  std::string row;
  while (std::getline(in, row) && row != "EOD") {
    const auto comma = row.find(',');
    out.emplace_back(std::stod(row.substr(0, comma)), std::stod(row.substr(comma + 1)));
  }
  return out;
}

std::vector<std::string> files_starting(const std::string& dir, const std::string& prefix, const std::string& ext) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(prefix, 0) == 0 && e.path().extension() == ext) out.push_back(f);
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool have_gnuplot() { return gnuplot_available(); }

// --- PlotSpec -> script, no gnuplot needed ---

TEST(PlotScript, DrawsLinesDashesPairedColoursAndTheKeyOutsideTheCurves) {
  const std::string dir = temp_dir("plot_script_lines");
  write_text(dir + "/d.csv", "t,a,b\n0,1,2\n1,2,3\n");
  PlotSpec p{"lines", "Title", "t [s]", "y", {{"d.csv", "t", "b", "b", 3}, {"d.csv", "t", "a", "a true", 3, Dash::dashed}}};
  p.hlines = {{12, "limit", 2, Dash::dashed}, {-12.5, "", 2, Dash::dotted}};
  p.vlines = {{0.25, "event", 0, Dash::solid}};
  p.key_entries = {{"dashed: true value", 0, Dash::dashed}};
  const std::string s = plot_script(dir, p);
  // Columns resolved by name (1-based), colour 3 of the palette for both, the second dashed.
  EXPECT_NE(s.find("plot \"d.csv\" using 1:3 with lines lw 1.5 dt solid lc rgb '#2ca02c' title \"b\""), std::string::npos) << s;
  EXPECT_NE(s.find("\"d.csv\" using 1:2 with lines lw 1.5 dt 2 lc rgb '#2ca02c' title \"a true\""), std::string::npos) << s;
  EXPECT_EQ(hline_values(s), (std::vector<double>{12, -12.5}));
  EXPECT_NE(s.find("12 with lines lw 1.2 dt 2 lc rgb '#d62728' title \"limit\""), std::string::npos) << s;
  EXPECT_NE(s.find("-12.5 with lines lw 1.2 dt 3 lc rgb '#d62728' notitle"), std::string::npos) << s;
  EXPECT_EQ(vline_values(s), (std::vector<double>{0.25}));
  EXPECT_NE(s.find("keyentry with lines lw 1.2 dt solid lc rgb '#404040' title \"event\""), std::string::npos) << s;
  EXPECT_NE(s.find("keyentry with lines lw 1.5 dt 2 lc rgb '#404040' title \"dashed: true value\""), std::string::npos) << s;
  EXPECT_NE(s.find("set key outside"), std::string::npos) << s;
  EXPECT_EQ(s.find("set logscale"), std::string::npos) << s;
  // Both images from one script.
  EXPECT_NE(s.find("set output \"lines.png\""), std::string::npos);
  EXPECT_NE(s.find("set output \"lines.svg\""), std::string::npos);
}

TEST(PlotScript, UncolouredSeriesTakeTheNextColourAndTheKeyCanGoBelow) {
  const std::string dir = temp_dir("plot_script_auto");
  write_text(dir + "/d.csv", "t,a,b\n0,1,2\n");
  PlotSpec p{"auto", "T", "x", "y", {{"d.csv", "t", "a", "a"}, {"d.csv", "t", "b", "b"}}};
  p.key = KeyPlacement::below;
  p.log_y = true;
  const std::string s = plot_script(dir, p);
  EXPECT_NE(s.find("using 1:2 with lines lw 1.5 dt solid lc rgb '#1f77b4'"), std::string::npos) << s;
  EXPECT_NE(s.find("using 1:3 with lines lw 1.5 dt solid lc rgb '#d62728'"), std::string::npos) << s;
  EXPECT_NE(s.find("set key below"), std::string::npos) << s;
  EXPECT_NE(s.find("set logscale y"), std::string::npos) << s;
}

TEST(PlotScript, WritesInlinePointsScalesColumnsAndEscapesTitles) {
  const std::string dir = temp_dir("plot_script_inline");
  write_text(dir + "/d.csv", "t,a\n0,1\n");
  PlotSeries step{"", "", "", "", 1, Dash::dashed};
  step.x = {0, 5, 5, 10};
  step.y = {1.5, 1.5, 2.25, 2.25};
  PlotSeries scaled{"d.csv", "t", "a", "a / 4", 1};
  scaled.y_scale = 0.25;
  PlotSeries dots{"d.csv", "t", "a", "dots", 2};
  dots.points = true;
  const std::string s =
      plot_script(dir, {"inline", "two\nlines \"quoted\" `date`", "x", "y", {scaled, step, dots}});
  EXPECT_EQ(data_block(s, "$series2"), (std::vector<std::pair<double, double>>{{0, 1.5}, {5, 1.5}, {5, 2.25}, {10, 2.25}}));
  EXPECT_NE(s.find("$series2 using 1:2 with lines lw 1.5 dt 2 lc rgb '#1f77b4' notitle"), std::string::npos) << s;
  EXPECT_NE(s.find("\"d.csv\" using 1:(0.25*$2)"), std::string::npos) << s;
  EXPECT_NE(s.find("using 1:2 with points"), std::string::npos) << s;
  // A newline breaks the title; quotes are escaped; a backquote (a shell command to gnuplot) is not kept.
  EXPECT_NE(s.find("set title \"two\\nlines \\\"quoted\\\" 'date'\""), std::string::npos) << s;
  EXPECT_EQ(s.find('`', s.find('\n')), std::string::npos) << s;
}

TEST(PlotScript, RefusesAMissingColumnAndMismatchedPoints) {
  const std::string dir = temp_dir("plot_script_bad");
  write_text(dir + "/d.csv", "t,a\n0,1\n");
  EXPECT_THROW(plot_script(dir, {"bad", "T", "x", "y", {{"d.csv", "t", "zz", "zz"}}}), std::runtime_error);
  PlotSeries s{"", "", "", "s"};
  s.x = {0, 1};
  s.y = {0};
  EXPECT_THROW(plot_script(dir, {"bad", "T", "x", "y", {s}}), std::runtime_error);
}

// The number of data rows (not blank) in a block's text after its header.
std::size_t data_points(const std::string& block) {
  std::size_t rows = 0;
  std::istringstream in(block);
  std::string line;
  std::getline(in, line), std::getline(in, line);  // "$seriesK << EOD", "x,y"
  while (std::getline(in, line)) rows += !line.empty();
  return rows;
}

// The envelope keeps, in order, the first and last point and every run's lowest and highest, and
// nothing else: checked against the runs recomputed here, on noise with spikes and NaNs. A short
// curve is kept whole (its non-finite points aside).
TEST(PlotEnvelope, KeepsEveryRunsExtremesInOrder) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  const std::size_t n = 100003, bins = 700;
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = std::sin(1e-4 * static_cast<double>(i)) + 0.1 * noise(rng);
  y[4321] = 50, y[77777] = -50, y[10] = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::size_t> kept = envelope(y.data(), n, bins);
  ASSERT_LE(kept.size(), 2 * bins + 2);
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  EXPECT_EQ(std::adjacent_find(kept.begin(), kept.end()), kept.end());  // no index twice
  EXPECT_EQ(kept.front(), 0u);
  EXPECT_EQ(kept.back(), n - 1);
  const std::set<std::size_t> in(kept.begin(), kept.end());
  EXPECT_TRUE(in.count(4321) && in.count(77777)) << "the spikes";
  EXPECT_FALSE(in.count(10)) << "a NaN";
  for (std::size_t b = 0; b < bins; ++b) {
    const std::size_t from = b * n / bins, to = (b + 1) * n / bins;
    std::size_t lo = from, hi = from;
    for (std::size_t i = from; i < to; ++i) {
      if (!std::isfinite(y[i])) continue;
      if (!std::isfinite(y[lo]) || y[i] < y[lo]) lo = i;
      if (!std::isfinite(y[hi]) || y[i] > y[hi]) hi = i;
    }
    EXPECT_TRUE(in.count(lo) && in.count(hi)) << "run " << b;
  }
  const std::size_t inside = static_cast<std::size_t>(std::count_if(kept.begin(), kept.end(), [&](std::size_t i) {
    return i != 0 && i != n - 1;
  }));
  EXPECT_LE(inside, 2 * bins);
  std::vector<double> shorter(y.begin(), y.begin() + 1000);
  EXPECT_EQ(envelope(shorter.data(), shorter.size(), bins).size(), 999u);  // all but the NaN
}

// A series from a long CSV is drawn from a data block of its envelope, not from the file (which
// gnuplot would parse once per series and terminal); a short one is still read from the file.
TEST(PlotScript, ALongFileIsDrawnAsItsEnvelope) {
  const std::string dir = temp_dir("plot_script_long");
  std::string text = "t,a,b\n";
  for (int i = 0; i < 30000; ++i) text += std::to_string(0.001 * i) + "," + std::to_string(i % 97) + "," + std::to_string(-i % 13) + "\n";
  write_text(dir + "/long.csv", text);
  write_text(dir + "/short.csv", "t,a\n0,1\n1,2\n");
  const std::string script = plot_script(
      dir, {"p", "T", "x", "y", {{"long.csv", "t", "a", "a"}, {"long.csv", "t", "b", "b"}, {"short.csv", "t", "a", "s"}}});
  EXPECT_EQ(script.find("\"long.csv\" using"), std::string::npos) << "long.csv is read by gnuplot";
  EXPECT_NE(script.find("\"short.csv\" using 1:2"), std::string::npos);
  EXPECT_NE(script.find("# long.csv a: 30000 rows, drawn as their envelope over 2000 runs"), std::string::npos);
  const auto a = data_block(script, "$series1"), b = data_block(script, "$series2");
  ASSERT_GT(a.size(), 100u);
  EXPECT_LE(a.size(), 2 * kPlotBins + 2);
  EXPECT_EQ(a.front().first, 0.0);
  EXPECT_NEAR(a.back().first, 29.999, 1e-9);
  double highest = 0, lowest = 0;
  for (const auto& [x, v] : a) highest = std::max(highest, v);
  for (const auto& [x, v] : b) lowest = std::min(lowest, v);
  EXPECT_EQ(highest, 96.0);
  EXPECT_EQ(lowest, -12.0);
  // A run of rows that cannot be drawn (nan) breaks the curve there, as in the file: a blank line.
  std::string gapped = "t,c\n";
  for (int i = 0; i < 30000; ++i) gapped += std::to_string(0.001 * i) + "," + (i >= 15000 && i < 15100 ? "nan" : "1") + "\n";
  write_text(dir + "/gapped.csv", gapped);
  const std::string with_gap = plot_script(dir, {"g", "T", "x", "y", {{"gapped.csv", "t", "c", "c"}}});
  const std::size_t block = with_gap.find("$series1 << EOD"), end = with_gap.find("EOD\n", block + 16);
  const std::string rows = with_gap.substr(block, end - block);
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n') - 2, static_cast<long>(data_points(rows)) + 1) << "one blank line";
  EXPECT_NE(rows.find("\n\n"), std::string::npos);
}

// --- What simulate draws ---

// data/examples/saturation/arm_4kg_step.json: limits 12 / 6 N m, a 1 kg payload at 5 s, MRAC
// with bounds_scale [0.5, 1.5]. Shortened to 6 s (the payload still acts).
Design saturation_design() {
  Json j = Json::parse(read_text(source_path("data/examples/saturation/arm_4kg_step.json")));
  j["scenario"]["duration"] = 6;
  return parse_design(j.dump(), "arm_4kg_step.json", source_path("data/examples/saturation"));
}

TEST(SimulationPlots, TorquePlotsDrawTheLimitsAndThePayload) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed: simulate draws no plots";
  const std::string dir = temp_dir("sim_plots_torque");
  const Design d = saturation_design();
  ASSERT_EQ(d.scenario.torque_limit.size(), 2);
  simulate_into(d, dir);
  for (int j = 0; j < 2; ++j) {
    const std::string gp = dir + "/torque_" + std::to_string(j + 1) + ".gp";
    ASSERT_TRUE(fs::exists(gp)) << gp;
    EXPECT_TRUE(fs::exists(dir + "/torque_" + std::to_string(j + 1) + ".png"));
    const std::string s = read_text(gp);
    const double limit = d.scenario.torque_limit[j];
    EXPECT_EQ(hline_values(s), (std::vector<double>{limit, -limit})) << s;
    EXPECT_EQ(vline_values(s), (std::vector<double>{5})) << s;
    EXPECT_NE(s.find("using 1:" + std::to_string(1 + 5 * 2 + j + 1) + " "), std::string::npos)
        << "u" << j + 1 << " is column " << 1 + 5 * 2 + j + 1 << " of log.csv\n" << s;
  }
  EXPECT_EQ(vline_values(read_text(dir + "/tracking_error.gp")), (std::vector<double>{5}));
}

TEST(SimulationPlots, NoLimitNoLimitLines) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed: simulate draws no plots";
  const std::string dir = temp_dir("sim_plots_nolimit");
  Json j = Json::parse(read_text(source_path("data/paper/mrac.json")));
  j["scenario"]["duration"] = 1;
  j["scenario"]["torque_limit"] = {nullptr, 50};  // null: no limit for joint 1 (0 internally)
  simulate_into(parse_design(j.dump(), "mrac.json", source_path("data/paper")), dir);
  EXPECT_TRUE(hline_values(read_text(dir + "/torque_1.gp")).empty());
  EXPECT_EQ(hline_values(read_text(dir + "/torque_2.gp")), (std::vector<double>{50, -50}));
  EXPECT_TRUE(vline_values(read_text(dir + "/torque_1.gp")).empty());  // no payload
}

TEST(SimulationPlots, ThetaHatShowsTrueValuesSteppingAtThePayloadAndTheBounds) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed: simulate draws no plots";
  const std::string dir = temp_dir("sim_plots_theta");
  const Design d = saturation_design();
  simulate_into(d, dir);
  const std::string s = read_text(dir + "/theta_hat.gp");
  EXPECT_NE(s.find("kg m^2"), std::string::npos) << "units in the y label";
  EXPECT_EQ(vline_values(s), (std::vector<double>{5}));
  const Eigen::VectorXd after = d.robot.theta + d.scenario.payload_delta_theta;
  for (int j = 0; j < 5; ++j) {
    // Estimate j is series j + 1; its true value, a step at 5 s, series 6 + j, dashed in its colour.
    const auto block = data_block(s, "$series" + std::to_string(6 + j));
    ASSERT_EQ(block.size(), 4u) << j;
    EXPECT_DOUBLE_EQ(block[0].second, d.robot.theta[j]);
    EXPECT_DOUBLE_EQ(block[1].first, 5);
    EXPECT_DOUBLE_EQ(block[2].first, 5);
    EXPECT_DOUBLE_EQ(block[3].second, after[j]);
    EXPECT_DOUBLE_EQ(block[3].first, 6);  // to the end of the run
  }
  // Bounds a, b of every parameter (bounds_scale 0.5, 1.5 of theta > 0), lower ones first.
  std::vector<double> expected;
  for (int j = 0; j < 5; ++j) expected.push_back(d.controller.mrac.projection.lower[j]);
  for (int j = 0; j < 5; ++j) expected.push_back(d.controller.mrac.projection.upper[j]);
  const std::vector<double> lines = hline_values(s);
  ASSERT_EQ(lines.size(), expected.size()) << s;
  for (std::size_t k = 0; k < lines.size(); ++k) EXPECT_DOUBLE_EQ(lines[k], expected[k]) << k;
  EXPECT_DOUBLE_EQ(expected[0], 0.5 * d.robot.theta[0]);
}

TEST(SimulationPlots, ComputedTorqueHasNoThetaHatPlot) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed: simulate draws no plots";
  const std::string dir = temp_dir("sim_plots_ct");
  Json j = Json::parse(read_text(source_path("data/paper/mrac.json")));
  j["controller"] = {{"type", "computed_torque"}, {"KP", 100}, {"KD", 20}};
  j["scenario"]["duration"] = 1;
  simulate_into(parse_design(j.dump(), "ct.json", source_path("data/paper")), dir);
  EXPECT_TRUE(fs::exists(dir + "/tracking_error.gp"));
  EXPECT_TRUE(fs::exists(dir + "/torque_1.gp"));
  EXPECT_TRUE(files_starting(dir, "theta_hat", ".gp").empty());
  EXPECT_TRUE(files_starting(dir, "theta_hat", ".png").empty());
}

// A 7-joint chain (48 base parameters): estimates over true values, at most 8 per plot.
TEST(SimulationPlots, ChainEstimatesAreNormalizedAndSplit) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed: simulate draws no plots";
  const std::string dir = temp_dir("sim_plots_chain");
  Json j = Json::parse(read_text(source_path("data/examples/arms/iiwa7_mrac.json")));
  j["scenario"]["duration"] = 0.2;
  const Design d = parse_design(j.dump(), "iiwa7_mrac.json", source_path("data/examples/arms"));
  ASSERT_GT(d.robot.theta.size(), 8);
  simulate_into(d, dir);
  EXPECT_FALSE(fs::exists(dir + "/theta_hat.gp"));
  const std::vector<std::string> plots = files_starting(dir, "theta_hat_", ".gp");
  ASSERT_GE(plots.size(), 2u);
  std::set<std::string> drawn;
  static const std::regex series(R"("log.csv" using 1:\(([-0-9.e+]+)\*\$(\d+)\))");
  for (const std::string& f : plots) {
    const std::string s = read_text(dir + "/" + f);
    const std::string first = s.substr(0, s.find("unset output"));
    int curves = 0;
    for (auto it = std::sregex_iterator(first.begin(), first.end(), series); it != std::sregex_iterator(); ++it) {
      ++curves;
      EXPECT_TRUE(drawn.insert((*it)[2]).second) << "column " << (*it)[2] << " drawn twice";
    }
    EXPECT_GE(curves, 1) << f;
    EXPECT_LE(curves, 8) << f;
    EXPECT_NE(s.find("at most 8 per plot"), std::string::npos) << "the title says how the estimates are split";
    // Ratios: true value 1, bounds_scale 0.5 / 1.5, each one shared line.
    const std::vector<double> lines = hline_values(s);
    ASSERT_EQ(lines.size(), 3u) << s;
    EXPECT_NEAR(lines[0], 1, 1e-12);
    EXPECT_NEAR(lines[1], 0.5, 1e-12);
    EXPECT_NEAR(lines[2], 1.5, 1e-12);
  }
  // Exactly the adapted, non-zero ones: every estimate with a non-zero gain and |theta| above the floor.
  std::size_t expected = 0;
  const double zero = 1e-6 * std::max(1.0, d.robot.theta.cwiseAbs().maxCoeff());
  for (Eigen::Index k = 0; k < d.robot.theta.size(); ++k)
    expected += d.controller.mrac.gamma[k] != 0 && std::abs(d.robot.theta[k]) >= zero;
  EXPECT_EQ(drawn.size(), expected);
}

TEST(SimulationPlots, WithoutGnuplotNoScripts) {
  const std::string dir = temp_dir("sim_plots_nognuplot");
  const std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (dir + "/no-such-bin").c_str(), 1);
  ::testing::internal::CaptureStderr();
  simulate_into(saturation_design(), dir);
  const std::string err = ::testing::internal::GetCapturedStderr();
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_NE(err.find("gnuplot not found"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(dir + "/metrics.json"));
  EXPECT_TRUE(files_starting(dir, "", ".gp").empty());
}

// --- metrics.json ---

// metrics.json lists the design's warnings (here a reference level of 7 rad: degrees?) before
// the run's (the torque demand beyond the limits), each once: before, only the run's were there,
// and a pipeline reading metrics.json never saw a design's warning.
TEST(SimulationMetrics, ListTheDesignsWarningsBeforeTheRuns) {
  const std::string dir = temp_dir("sim_metrics_warnings");
  Json j = Json::parse(read_text(source_path("data/examples/saturation/arm_4kg_step.json")));
  j["scenario"]["duration"] = 0.5;
  j["scenario"].erase("payload");
  j["scenario"]["reference"] = {{"type", "steps"}, {"times", {0.0, 0.2}}, {"values", {0.1, 7.0}}};
  ::testing::internal::CaptureStderr();
  const Design d = parse_design(j.dump(), "arm_4kg_step.json", source_path("data/examples/saturation"));
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_NE(d.warnings[0].find("degrees?"), std::string::npos) << d.warnings[0];
  const std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (dir + "/no-such-bin").c_str(), 1);  // the plots are not what is tested
  simulate_into(d, dir);
  ::setenv("PATH", saved.c_str(), 1);
  ::testing::internal::GetCapturedStderr();
  const auto w = Json::parse(read_text(dir + "/metrics.json"))["warnings"].get<std::vector<std::string>>();
  ASSERT_GE(w.size(), 2u);
  EXPECT_EQ(w[0], d.warnings[0]);
  EXPECT_NE(w[1].find("the specification cannot be met"), std::string::npos) << w[1];
  for (std::size_t a = 0; a < w.size(); ++a)
    for (std::size_t b = a + 1; b < w.size(); ++b) EXPECT_NE(w[a], w[b]) << "listed twice: " << w[a];
}

TEST(SimulationMetrics, PayloadRunReportsTheTrueThetaBeforeAndAfter) {
  const std::string dir = temp_dir("sim_metrics_payload");
  const Design d = saturation_design();
  const std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (dir + "/no-such-bin").c_str(), 1);  // the plots are not what is tested
  ::testing::internal::CaptureStderr();
  simulate_into(d, dir);
  ::testing::internal::GetCapturedStderr();
  ::setenv("PATH", saved.c_str(), 1);
  const Json m = Json::parse(read_text(dir + "/metrics.json"));
  ASSERT_TRUE(m["payload"].is_object()) << m.dump(2);
  EXPECT_DOUBLE_EQ(m["payload"]["time"].get<double>(), 5);
  const auto before = m["payload"]["true_theta_before"].get<std::vector<double>>();
  const auto after = m["payload"]["true_theta_after"].get<std::vector<double>>();
  ASSERT_EQ(before.size(), 5u);
  ASSERT_EQ(after.size(), 5u);
  EXPECT_EQ(m["true_theta"].get<std::vector<double>>(), before);
  for (int j = 0; j < 5; ++j) {
    EXPECT_DOUBLE_EQ(before[j], d.robot.theta[j]);
    EXPECT_NEAR(after[j] - before[j], d.scenario.payload_delta_theta[j], 1e-12) << j;
    EXPECT_GT(d.scenario.payload_delta_theta[j], 0) << "a 1 kg payload adds to every theta";
  }
}

TEST(SimulationMetrics, NoPayloadGivesNull) {
  Json j = Json::parse(read_text(source_path("data/paper/mrac.json")));
  const Design d = parse_design(j.dump(), "mrac.json", source_path("data/paper"));
  SimulationResult r;
  r.controller = "mrac";
  const Json m = Json::parse(metrics_to_json(d, r));
  EXPECT_TRUE(m.contains("payload"));
  EXPECT_TRUE(m["payload"].is_null());
}

// --- What tune draws ---

TEST(TunePlots, CostHistoryMarksTheEndOfTheGlobalStage) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed: tune draws no plots";
  const std::string dir = temp_dir("tune_plots");
  Json d = Json::parse(read_text(source_path("data/paper/mrac.json")));
  d.erase("description");
  d["scenario"]["duration"] = 1.0;
  d["tune"] = {
      {"variables", Json::array({{{"name", "lambda"}, {"path", "controller.lambda"}, {"lower", 4}, {"upper", 25}, {"log", true}}})},
      {"cost", {{"ise", 1}}},
      {"scenarios", Json::array({{{"name", "nominal"}}})},
      {"global", {{"algorithm", "GN_DIRECT_L"}, {"max_evaluations", 6}}},
      {"local", {{"algorithm", "LN_BOBYQA"}, {"max_evaluations", 5}}},
      {"seed", 1}};
  write_text(dir + "/design.json", d.dump(2));
  run_tune_command(dir + "/design.json", dir + "/out", /*quiet=*/true);
  const Json report = Json::parse(read_text(dir + "/out/report.json"));
  ASSERT_EQ(report["stages"].size(), 2u);
  ASSERT_EQ(report["stages"][0]["stage"], "global");
  const int global = report["stages"][0]["evaluations"].get<int>();
  ASSERT_GT(global, 0);
  ASSERT_GT(report["stages"][1]["evaluations"].get<int>(), 0);
  // Evaluation 1 is the start point, then the global stage's: it ends at 1 + global.
  const std::string s = read_text(dir + "/out/cost_history.gp");
  EXPECT_EQ(vline_values(s), (std::vector<double>{static_cast<double>(1 + global)})) << s;
  EXPECT_NE(s.find("end of the global stage"), std::string::npos) << s;
  EXPECT_NE(s.find("global GN_DIRECT_L 2-" + std::to_string(1 + global)), std::string::npos) << s;
  // Before and after in one colour per joint, before dashed.
  const std::string e = read_text(dir + "/out/tracking_error.gp");
  EXPECT_NE(e.find("\"before.csv\" using 1:10 with lines lw 1.5 dt 2 lc rgb '#1f77b4'"), std::string::npos) << e;
  EXPECT_NE(e.find("\"after.csv\" using 1:10 with lines lw 1.5 dt solid lc rgb '#1f77b4'"), std::string::npos) << e;
}

}  // namespace
}  // namespace mrac
