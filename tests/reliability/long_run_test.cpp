// Long and large runs, generated at run time in a temporary folder:
//  - a 600 s simulation of a 1 kHz sampled controller logged every 10 ms (60001 rows),
//  - a log of 10^6 samples parsed by read_csv.
// Peak memory (getrusage ru_maxrss) is printed; the only assertions are those that cannot flake:
// the runs complete, the row counts are exact, and the peak stays below kMemoryBoundMiB.
// Measured numbers: docs/reliability.md.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "io/csv.h"
#include "reliability/reliability_util.h"
#include "test_util.h"

namespace mrac {
namespace {

using reliability::run_shell;
using reliability::shell_quote;

// 2 GiB: a twelfth of the 24 GB machine the issue names, and two orders of magnitude above the
// measured peaks (about 11 MiB for the simulation, about 150 MiB for the 10^6-row log), so it
// only fails when memory grows with the run (a trajectory or a log held whole, many times over).
constexpr double kMemoryBoundMiB = 2048;

TEST(ReliabilityLong, Simulation600Seconds) {
  const std::string dir = testing::temp_dir("long_sim");
  testing::write_text(dir + "/long.json", R"({
  "robot": {"model": "two_link_planar", "physical": {"masses": [10, 5], "lengths": [1, 1]}},
  "reference_model": {"num": [25], "den": [1, 10, 25]},
  "controller": {"type": "mrac", "lambda": 10, "l": 1, "observer": {"L1": 200, "L2": 10000}, "gamma": 0.1},
  "scenario": {"duration": 600, "reference": {"type": "sine", "amplitude": 0.5, "frequency": 0.2},
               "theta_hat0_scale": 0.75, "sampling_period": 0.001, "output_interval": 0.01}
})");
  // Without gnuplot on PATH: the plots of 60001 rows would dominate the time and are not what is
  // measured here (mrac notes the skip and writes everything else).
  const auto r = reliability::run_shell_measured("env PATH=/nonexistent " + shell_quote(reliability::mrac_binary()) + " simulate " +
                           shell_quote(dir + "/long.json") + " --out " + shell_quote(dir + "/out"));
  ASSERT_EQ(r.status, 0) << "see " << dir;
  const double peak = r.peak_rss_mib;
  std::cout << "[ measure ] 600 s simulation: peak RSS of mrac " << peak << " MiB\n";
  const auto metrics = nlohmann::json::parse(testing::read_text(dir + "/out/metrics.json"));
  EXPECT_EQ(metrics["output_rows"], 60001);
  EXPECT_EQ(metrics["diverged"], false);
  const CsvTable log = read_csv(dir + "/out/log.csv");
  ASSERT_EQ(log.rows(), 60001u);
  EXPECT_DOUBLE_EQ(log.column("t").back(), 600.0);
  EXPECT_LT(peak, kMemoryBoundMiB);
}

TEST(ReliabilityLong, ReadCsvMillionSamples) {
  const std::string dir = testing::temp_dir("long_csv");
  const std::string path = dir + "/million.csv";
  const std::size_t rows = 1000000;
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "time,pos1,pos2,tau1,tau2\n");
    for (std::size_t i = 0; i < rows; ++i)
      std::fprintf(f, "%zu.%03zu,%.6f,%.6f,%.4f,%.4f\n", i / 1000, i % 1000, 1e-6 * static_cast<double>(i % 1000),
                   -1e-6 * static_cast<double>(i % 777), 0.5 * static_cast<double>(i % 13), -2.0);
    ASSERT_EQ(std::fclose(f), 0);
  }
  const double before = reliability::self_peak_rss_mib();
  const CsvTable table = read_csv(path);
  const double after = reliability::self_peak_rss_mib();
  std::cout << "[ measure ] 10^6-row log (" << std::filesystem::file_size(path) / (1 << 20)
            << " MiB): peak RSS of the test process " << before << " MiB before read_csv, " << after << " MiB after\n";
  ASSERT_EQ(table.rows(), rows);
  ASSERT_EQ(table.header.size(), 5u);
  EXPECT_DOUBLE_EQ(table.column("time").back(), 999.999);
  EXPECT_DOUBLE_EQ(table.column("tau2").front(), -2.0);
  EXPECT_EQ(table.lines.back(), rows + 1);
  require_strictly_increasing(table, "time");
  EXPECT_LT(after, kMemoryBoundMiB);
}

}  // namespace
}  // namespace mrac
