// Bad logs and bad identify sections are refused with a message that names the place.
#include <gtest/gtest.h>

#include "common/error.h"
#include "common/number_text.h"
#include "config/design.h"
#include "identify/identify.h"
#include "identify/synthetic_log.h"
#include "test_util.h"

namespace mrac::testing {
namespace {

const char* kLog = R"("log": {"file": "arm.csv", "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]}})";

// Runs the identification and returns the InputError's message ("" when none was thrown).
std::string error_of(const std::string& dir, const std::string& body) {
  try {
    SyntheticArm arm;
    const Design design = parse_design(synthetic_design(arm.theta, body), dir + "/design.json", dir);
    identify::identify(design, identify::read_identify_spec(design));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string good_log_text(int rows, double dt = 0.01, double t0 = 0) {
  std::string s = "time,pos1,pos2,tau1,tau2\n";
  for (int i = 0; i < rows; ++i) {
    const double t = i * dt;
    s += std::to_string(t0 + t) + "," + std::to_string(std::sin(t)) + "," + std::to_string(std::cos(2 * t)) + ",1,2\n";
  }
  return s;
}

class IdentifyInput : public ::testing::Test {
 protected:
  void SetUp() override { dir = temp_dir("identify_input"); }
  // Writes arm.csv with `text` and expects an error containing every fragment.
  void expect_log_error(const std::string& text, std::initializer_list<const char*> fragments,
                        const std::string& body = kLog) {
    write_text(dir + "/arm.csv", text);
    const std::string message = error_of(dir, body);
    ASSERT_FALSE(message.empty()) << "no error for:\n" << text.substr(0, 200);
    for (const char* f : fragments) EXPECT_NE(message.find(f), std::string::npos) << message << "\n  lacks: " << f;
  }
  std::string dir;
};

TEST_F(IdentifyInput, AGoodLogIsAccepted) {
  write_text(dir + "/arm.csv", good_log_text(100));
  EXPECT_EQ(error_of(dir, kLog + std::string(R"(, "plots": false)")), "");
}

TEST_F(IdentifyInput, MissingColumnNamesFileHeaderAndMapping) {
  expect_log_error("time,pos1,pos3,tau1,tau2\n0,0,0,0,0\n",
                   {"arm.csv:1:", "missing column \"pos2\"", "identify.log.columns.q[1]", "pos3"});
}

// A NaN inside the log is refused, naming its line and column (at its end it is dropped:
// RealLoggerFaults.UnitsRowsAndEmptyCellsAtTheEndsAreReadAsLoggersWriteThem); an infinity anywhere.
TEST_F(IdentifyInput, NaNNamesLineAndColumn) {
  std::string text = good_log_text(50);
  text += "0.5,nan,0,1,2\n0.51,0,0,1,2\n";
  expect_log_error(text, {"arm.csv:52:2:", "column \"pos1\" is empty or NaN inside the log"});
  expect_log_error(good_log_text(50) + "0.5,inf,0,1,2\n", {"arm.csv:52:2:", "finite"});
}

TEST_F(IdentifyInput, TextInANumericFieldNamesLineAndColumn) {
  expect_log_error("time,pos1,pos2,tau1,tau2\n0,0,0,0,0\n0.01,0,0,abc,0\n", {"arm.csv:3:4:", "\"abc\" is not a number"});
}

// Columns the mapping does not name are not the fit's: a logger's status text, a ROS frame id,
// NaN where a sensor was off, an empty field. The fit is that of the log without them, bit for
// bit; the mapped columns stay strict (the tests above), and so does every row's field count.
TEST_F(IdentifyInput, ColumnsTheMappingDoesNotNameMayHoldAnything) {
  const auto fit = [&](const std::string& text) {
    write_text(dir + "/arm.csv", text);
    SyntheticArm arm;
    const Design design = parse_design(synthetic_design(arm.theta, kLog + std::string(R"(, "plots": false)")),
                                       dir + "/design.json", dir);
    return identify::identify(design, identify::read_identify_spec(design)).estimate.phi;
  };
  std::string plain = "time,pos1,pos2,tau1,tau2\n", wide = "frame_id,time,mode,pos1,pos2,tau1,spare,tau2\n";
  for (int i = 0; i < 100; ++i) {
    const double t = i * 0.01;
    const std::string T = std::to_string(t), p1 = std::to_string(std::sin(t)), p2 = std::to_string(std::cos(2 * t));
    plain += T + "," + p1 + "," + p2 + ",1,2\n";
    wide += "base_link," + T + "," + (i % 2 ? "tracking" : "") + "," + p1 + "," + p2 + ",1," + (i % 3 ? "nan" : "inf") + ",2\n";
  }
  const Eigen::VectorXd expected = fit(plain);
  EXPECT_TRUE(matrices_near(fit(wide), expected, 0.0));
  // A row short of a field is refused, whichever columns are mapped.
  expect_log_error("frame_id,time,pos1,pos2,tau1,tau2\nx,0,0,0,0,0\nx,0.01,0,0,0\n", {"arm.csv:3:", "row has 5 fields"});
}

// A time column in another unit: t_scale converts it, to the fit of the log in seconds; without
// it, a log in ms over 1000 rows is refused (LogChecks.MillisecondStampsAreRefused), and a short
// log in ns that resample_dt would turn into a grid of 1e12 samples too, before allocating it
// (it ended in std::bad_alloc, exit 1).
TEST_F(IdentifyInput, TScaleConvertsTheTimeColumnAndAWrongUnitIsRefused) {
  const auto fit = [&](const std::string& text, const std::string& log_extra, const std::string& body_extra) {
    write_text(dir + "/arm.csv", text);
    SyntheticArm arm;
    std::string log = kLog;
    log.insert(log.size() - 1, log_extra);
    const Design design = parse_design(synthetic_design(arm.theta, log + body_extra), dir + "/design.json", dir);
    return identify::identify(design, identify::read_identify_spec(design)).estimate.phi;
  };
  std::string seconds = "time,pos1,pos2,tau1,tau2\n", millis = seconds, nanos = seconds;
  for (int i = 0; i < 1500; ++i) {
    const double t = i / 512.0;  // exact in decimal at every scale below
    const std::string rest = "," + std::to_string(std::sin(t)) + "," + std::to_string(std::cos(2 * t)) + ",1,2\n";
    seconds += format_number(t) + rest;
    millis += format_number(1000 * t) + rest;
    if (i < 500) nanos += format_number(1e18 + 1e9 * t) + rest;  // UNIX time in ns, as ROS stamps
  }
  const std::string plain = R"(, "plots": false)";
  const Eigen::VectorXd expected = fit(seconds, "", plain);
  // (1000 t) 0.001 is t to an ulp: the fit to 1e-9 of its values.
  EXPECT_TRUE(matrices_near(fit(millis, R"(, "t_scale": 0.001)", plain), expected, 1e-9 * expected.cwiseAbs().maxCoeff()));
  expect_log_error(millis, {"arm.csv: column \"time\"", "implausible in seconds", "t_scale"});
  expect_log_error(nanos, {"arm.csv", "identify.preprocess.resample_dt 0.01 s", "samples from 500 rows", "t_scale"},
                   kLog + std::string(R"(, "preprocess": {"resample_dt": 0.01}, "plots": false)"));
  expect_log_error(seconds, {"identify.log.t_scale", "must be a finite number > 0"},
                   R"("log": {"file": "arm.csv", "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]}, "t_scale": 0})");
}

// The unit checks see the log in SI units: positions in degrees are said, unless q_scale
// converts them.
TEST_F(IdentifyInput, DegreesAreSaidUnlessQScaleConvertsThem) {
  std::string degrees = "time,pos1,pos2,tau1,tau2\n";
  for (int i = 0; i < 1000; ++i) {
    const double t = i * 0.01;
    degrees += format_number(t) + "," + format_number(180 / M_PI * std::sin(t)) + "," +
               format_number(180 / M_PI * std::cos(2 * t)) + "," + format_number(std::sin(3 * t)) + "," +
               format_number(std::cos(t)) + "\n";
  }
  write_text(dir + "/arm.csv", degrees);
  const auto warnings = [&](const std::string& log_extra) {
    SyntheticArm arm;
    std::string log = kLog;
    log.insert(log.size() - 1, log_extra);
    const Design design = parse_design(synthetic_design(arm.theta, log + R"(, "plots": false)"), dir + "/design.json", dir);
    std::string all;
    for (const auto& w : identify::identify(design, identify::read_identify_spec(design)).warnings) all += w + "\n";
    return all;
  };
  EXPECT_NE(warnings("").find("arm.csv: column \"pos1\": q spans"), std::string::npos) << warnings("");
  const std::string converted = warnings(R"(, "q_scale": 0.017453292519943295)");
  EXPECT_EQ(converted.find("q spans"), std::string::npos) << converted;
}

// Time that does not increase is refused at the line to mend: one row ahead of its place (the
// rows either side of it in order), one late (the next past the one before it again), or two
// runs (RealLoggerFaults.TwoRunsInOneFileAreFittedWithTheirLines).
TEST_F(IdentifyInput, NonMonotonicTimeNamesLineAndColumn) {
  const std::string head = "time,pos1,pos2,tau1,tau2\n0,0,0,0,0\n0.01,0,0,0,0\n";
  expect_log_error(head + "0.9,0,0,0,0\n0.03,0,0,0,0\n0.04,0,0,0,0\n",
                   {"arm.csv:4:1:", "time 0.9 is ahead of its place: line 3 has 0.01 and line 5 0.03"});
  expect_log_error("time,pos1,pos2,tau1,tau2\n0.9,0,0,0,0\n0.01,0,0,0,0\n0.02,0,0,0,0\n",
                   {"arm.csv:2:1:", "time 0.9 is ahead of its place: line 3 0.01"});
  expect_log_error(head + "0.02,0,0,0,0\n0.005,0,0,0,0\n0.03,0,0,0,0\n",
                   {"arm.csv:5:1:", "time 0.005 is out of order: line 4 has 0.02 and line 6 0.03 (a row written late?)"});
  expect_log_error(head + "0.02,0,0,0,0\n0.005,0,0,0,0\n", {"arm.csv:5:1:", "time 0.005 is out of order: line 4 has 0.02 (a row"});
}

// What real loggers leave in a file, mended as a user would by hand, to the very fit of the
// clean log: a sample written twice (dropped, with a note), a last line cut short (dropped, with
// a note), a second run after the first (refused, naming the two runs' lines; fitted with
// log.lines).
class RealLoggerFaults : public IdentifyInput {
 protected:
  void SetUp() override {
    IdentifyInput::SetUp();
    SyntheticOptions o;
    o.duration = 4;
    o.derivatives = false;
    write_synthetic_log(dir + "/clean.csv", SyntheticArm(), o);
    clean = read_text(dir + "/clean.csv");
    std::size_t at = 0;
    while ((at = clean.find('\n', at)) != std::string::npos) starts.push_back(++at);
    rows = starts.size() - 1;  // after the header; starts[k] begins file line k + 2
  }
  identify::IdentificationResult fit(const std::string& text, const std::string& log_extra = "",
                               const std::string& body_extra = "") {
    write_text(dir + "/arm.csv", text);
    std::string log = kLog;
    log.insert(log.size() - 1, log_extra);
    const Design design = parse_design(synthetic_design(SyntheticArm().theta, log + R"(, "plots": false)" + body_extra),
                                       dir + "/design.json", dir);
    return identify::identify(design, identify::read_identify_spec(design));
  }
  static bool said(const identify::IdentificationResult& r, const std::string& fragment) {
    for (const auto& w : r.warnings)
      if (w.find(fragment) != std::string::npos) return true;
    return false;
  }
  std::string line(std::size_t k) const { return clean.substr(starts[k - 2], starts[k - 1] - starts[k - 2]); }
  std::string clean;
  std::vector<std::size_t> starts;
  std::size_t rows = 0;
};

TEST_F(RealLoggerFaults, ARowWrittenTwiceOrALastLineCutShortIsDropped) {
  const Eigen::VectorXd expected = fit(clean).estimate.phi;
  std::string twice = clean;
  twice.insert(starts[100], line(101));  // line 101's row again, as line 102
  const auto r = fit(twice);
  EXPECT_TRUE(matrices_near(r.estimate.phi, expected, 0.0));
  EXPECT_TRUE(said(r, "arm.csv:102: 1 row repeating the row before in every mapped column")) << r.warnings.size();
  const std::string last = line(rows + 1);
  const auto cut = fit(clean + last.substr(0, last.size() / 2));
  EXPECT_TRUE(matrices_near(cut.estimate.phi, expected, 0.0));
  EXPECT_TRUE(said(cut, "arm.csv:" + std::to_string(rows + 2) + ":")) << rows;
  EXPECT_TRUE(said(cut, "the file's last line is cut short"));
}

TEST_F(RealLoggerFaults, TwoRunsInOneFileAreFittedWithTheirLines) {
  const Eigen::VectorXd expected = fit(clean).estimate.phi;
  const std::string body = clean.substr(starts[0]);
  const std::string two = clean + body;  // the second run restarts at t = 0 on line rows + 2
  const std::string first = "2", last = std::to_string(rows + 1), second = std::to_string(rows + 2),
                    end = std::to_string(2 * rows + 1);
  expect_log_error(two, {("arm.csv:" + second + ":1:").c_str(), "time goes back",
                         ("\"lines\": [2, " + last + "] and [" + second + ", " + end + "]").c_str()});
  EXPECT_TRUE(matrices_near(fit(two, R"(, "lines": [2, )" + last + "]").estimate.phi, expected, 0.0));
  EXPECT_TRUE(matrices_near(fit(two, R"(, "lines": [)" + second + ", " + end + "]").estimate.phi, expected, 0.0));
  // A logger restarted in append mode writes its header again: the lines outside the range are
  // not read, so each run fits from its lines.
  const std::string appended = clean + clean;  // the second header on line rows + 2
  const std::string second_end = std::to_string(2 * rows + 2);
  expect_log_error(appended, {("arm.csv:" + second + ":1:").c_str(), "the header again: a logger restarted in append mode?"});
  EXPECT_TRUE(matrices_near(fit(appended, R"(, "lines": [2, )" + last + "]").estimate.phi, expected, 0.0));
  EXPECT_TRUE(matrices_near(fit(appended, R"(, "lines": [)" + std::to_string(rows + 3) + ", " + second_end + "]").estimate.phi,
                            expected, 0.0));
  // Lines past the file's end select up to it; a range with too few rows, or reversed, is refused.
  EXPECT_TRUE(matrices_near(fit(two, R"(, "lines": [)" + second + ", 999999]").estimate.phi, expected, 0.0));
  expect_log_error(two, {"too few samples: 2 data rows within identify.log.lines [5, 6]"},
                   R"("log": {"file": "arm.csv", "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]}, "lines": [5, 6]})");
  expect_log_error(two, {"identify.log.lines", "first <= last (got [6, 5])"},
                   R"("log": {"file": "arm.csv", "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]}, "lines": [6, 5]})");
}

// A units row under the header is skipped and said, with the scales for units that are not SI;
// rows with empty cells at the start and the end are dropped (the fit of the rows between, to
// the bit); an empty cell inside is refused, naming its line and column.
TEST_F(RealLoggerFaults, UnitsRowsAndEmptyCellsAtTheEndsAreReadAsLoggersWriteThem) {
  const Eigen::VectorXd expected = fit(clean).estimate.phi;
  std::string units = clean;
  units.insert(starts[0], "s,deg,rad,N m,mNm\n");
  const auto with_units = fit(units);
  EXPECT_TRUE(matrices_near(with_units.estimate.phi, expected, 0.0));
  EXPECT_TRUE(said(with_units, "arm.csv:2: a units row (time: s, pos1: deg, pos2: rad, tau1: N m, tau2: mNm), not values: skipped"));
  EXPECT_TRUE(said(with_units, "\"pos1\" in deg: log.q_scale 0.017453292519943295 (pi/180); \"tau2\" in mNm: log.tau_scale 0.001"));
  EXPECT_FALSE(said(fit(units, R"(, "q_scale": [1.5, 1], "tau_scale": [1, 2])"), "not SI"));

  // Rows 2-4 lack tau1, the last two pos2: the log is lines 5 to rows - 1.
  std::string ends = clean;
  const auto blank = [&](std::size_t k, int field) {  // line k's field, 0-based, emptied
    const std::string row = line(k);
    std::size_t a = 0;
    for (int f = 0; f < field; ++f) a = row.find(',', a) + 1;
    const std::size_t b = row.find_first_of(",\n", a);
    return row.substr(0, a) + row.substr(b);
  };
  std::string rebuilt = clean.substr(0, starts[0]);
  for (std::size_t k = 2; k <= rows + 1; ++k) rebuilt += k <= 4 ? blank(k, 3) : k >= rows ? blank(k, 2) : line(k);
  const auto trimmed = fit(rebuilt);
  EXPECT_TRUE(matrices_near(trimmed.estimate.phi, fit(clean, R"(, "lines": [5, )" + std::to_string(rows - 1) + "]").estimate.phi, 0.0));
  EXPECT_TRUE(said(trimmed, "arm.csv:2: 3 rows at the start and 2 at the end with empty or NaN cells in a mapped column"));
  std::string inside = clean.substr(0, starts[0]);
  for (std::size_t k = 2; k <= rows + 1; ++k) inside += k == 100 ? blank(k, 4) : line(k);
  expect_log_error(inside, {"arm.csv:100:5:", "column \"tau2\" is empty or NaN inside the log (1 row from here to line"});
}

// A single torque sample of 1e6 N m outweighs the log: said, with its line; preprocess.despike
// replaces it by its neighbours' median, and the fit is the clean log's but for that one sample.
TEST_F(RealLoggerFaults, AGlitchIsSaidAndDespikeMendsIt) {
  const Eigen::VectorXd expected = fit(clean).estimate.phi;
  std::string glitched = clean;
  const std::string row = line(200);
  const std::size_t comma = row.rfind(',');
  glitched.replace(starts[198], row.size(), row.substr(0, comma) + ",1e6\n");
  const auto raw = fit(glitched);
  EXPECT_TRUE(said(raw, "arm.csv: column \"tau2\": 1 sample far off its neighbours (at line 200: 1e+06 where"));
  EXPECT_FALSE(said(raw, "times what"));  // the torque factor is robust to it
  const auto mended = fit(glitched, "", R"(, "preprocess": {"despike": true})");
  EXPECT_TRUE(said(mended, "arm.csv:200: column \"tau2\": 1 glitch replaced by the median of its neighbours"));
  EXPECT_FALSE(said(mended, "far off"));
  // One of 400 samples' tau2 off by its change over two steps: the estimate moves by 1.6e-4 of
  // its size (measured); the glitch moved it by 34 times its size.
  const double size = expected.cwiseAbs().maxCoeff();
  EXPECT_TRUE(matrices_near(mended.estimate.phi, expected, 1e-3 * size));
  EXPECT_FALSE(matrices_near(raw.estimate.phi, expected, 1e-3 * size));
}

// Torques in the wrong unit fit as well as in the right one, every parameter scaled: said, against
// what the design's robot predicts, with the key that converts them; torques of the other sign
// (an arm of -theta) too.
TEST_F(RealLoggerFaults, TorquesInAnotherUnitAreSaid) {
  EXPECT_FALSE(said(fit(clean), "times what the design's robot predicts"));
  // The factor said, to the 1e-3 that differentiating the unfiltered log leaves between the
  // predicted torques and the exact ones.
  const auto factor = [](const identify::IdentificationResult& r) {
    for (const auto& w : r.warnings)
      if (const auto at = w.find("arm.csv: the logged torques are "); at != std::string::npos && w.find(" times what the design's robot predicts") != std::string::npos)
        return std::stod(w.substr(at + 32));
    return 0.0;
  };
  const auto milli = fit(clean, R"(, "tau_scale": 1000)");
  EXPECT_NEAR(factor(milli), 1000, 1);
  EXPECT_TRUE(said(milli, "log.tau_scale 0.001"));
  EXPECT_NEAR(factor(fit(clean, R"(, "tau_scale": 0.01)")), 0.01, 1e-5);
  EXPECT_FALSE(said(fit(clean, R"(, "tau_scale": 3)"), "times what"));
  SyntheticArm negative;
  negative.theta = -negative.theta;
  SyntheticOptions o;
  o.duration = 4;
  o.derivatives = false;
  write_synthetic_log(dir + "/negative.csv", negative, o);
  const auto negative_fit = fit(read_text(dir + "/negative.csv"));
  // (The factors are 1.001 for the differentiation's error, as above.)
  EXPECT_TRUE(said(negative_fit, "arm.csv: the logged torques of joint 1 (correlation -1, factor -1.001), joint 2 "
                                 "(correlation -1, factor -1.001) run against"));
  // One joint's torque in another unit, or of the other sign, is named: tau_scale -1 undoes the
  // flip, which pools to a factor within 10.
  const auto one_milli = fit(clean, R"(, "tau_scale": [1, 1000])");
  EXPECT_TRUE(said(one_milli, "times what the design's robot predicts for this motion (least squares, robust; "
                              "log.tau_scale [1, 0.0009988] would undo it"));
  EXPECT_TRUE(said(one_milli, "; joint 2 (correlation 1, factor 1001)"));
  EXPECT_FALSE(said(one_milli, "joint 1 (correlation"));
  const auto flipped = fit(clean, R"(, "tau_scale": [-1, 1])");
  EXPECT_TRUE(said(flipped, "arm.csv: the logged torques of joint 1 (correlation -1, factor -1.001) run against"));
  EXPECT_FALSE(said(flipped, "joint 2 (correlation"));
  EXPECT_FALSE(said(flipped, "times what"));
}

TEST_F(IdentifyInput, MismatchedColumnCountNamesLine) {
  expect_log_error("time,pos1,pos2,tau1,tau2\n0,0,0,0,0\n0.01,0,0,0\n", {"arm.csv:3:", "row has 4 fields"});
}

// A log stamped in UNIX time trims as the same log from 0: 0.48 s off each end of 0.99 s leaves
// too few samples either way (with a tolerance relative to the absolute times, 1.7 s, it trimmed
// nothing).
TEST_F(IdentifyInput, TrimCountsFromTheFirstSampleOfAUnixTimeLog) {
  expect_log_error(good_log_text(100, 0.01, 1.7e9), {"arm.csv", "too few samples", "after resampling, trimming"},
                   kLog + std::string(R"(, "preprocess": {"trim": 0.48})"));
}

// Ten dropped samples: the error names the step across the gap, not an ordinary one that the
// gap's weight in the mean would push past 1 %.
TEST_F(IdentifyInput, AnUnevenStepIsTheOneAcrossTheGap) {
  std::string s = "time,pos1,pos2,tau1,tau2\n";
  for (int i = 0; i < 120; ++i) {
    if (i >= 60 && i < 70) continue;
    s += std::to_string(i * 0.01) + "," + std::to_string(std::sin(i * 0.01)) + ",0,1,2\n";
  }
  expect_log_error(s, {"arm.csv:62:1:", "uneven time step 0.1", "median"},
                   kLog + std::string(R"(, "preprocess": {"filter": {"order": 2, "cutoff": 5}})"));
}

TEST_F(IdentifyInput, OneColumnForTwoSignalsIsRefused) {
  write_text(dir + "/arm.csv", good_log_text(100));
  const std::string message = error_of(
      dir, R"("log": {"file": "arm.csv", "columns": {"t": "time", "q": ["pos1", "pos1"], "tau": ["tau1", "tau2"]}})");
  EXPECT_NE(message.find("identify.log.columns.q[1]: names column \"pos1\", already named by identify.log.columns.q[0]"),
            std::string::npos)
      << message;
}

// Times in milliseconds make the Nyquist frequency absurdly low: the error says why it may be.
TEST_F(IdentifyInput, ANyquistErrorSuggestsMilliseconds) {
  expect_log_error(good_log_text(100, 10.0), {"arm.csv", "Nyquist frequency 0.05 Hz", "milliseconds"},
                   kLog + std::string(R"(, "preprocess": {"filter": {"order": 2, "cutoff": 5}})"));
}

// A log that holds still (constant angles and torques): rank deficient, as reported; its
// identifiable parameters fit to rounding at both cutoffs, and a shift of a few ulps is no
// dependence on the cutoff, however many of its tiny std it counts.
TEST_F(IdentifyInput, AConstantLogRaisesNoCutoffWarning) {
  std::string s = "time,pos1,pos2,tau1,tau2\n";
  for (int i = 0; i <= 1200; ++i) s += std::to_string(i * 0.01) + ",0.5,0.3,12.0,3.0\n";
  write_text(dir + "/arm.csv", s);
  const std::string text = R"({"robot": {"model": "two_link_planar", "physical": {"masses": [10, 5], "lengths": [1, 1]},
      "gravity": 9.81},
    "identify": {"log": {"file": "arm.csv", "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]}},
      "preprocess": {"filter": {"order": 4, "cutoff": 5, "torque": false}, "trim": 0.5},
      "friction": {"viscous": true, "coulomb": true, "smooth_sign": "tanh", "velocity_scale": 0.05},
      "initial": "ols", "plots": false}})";
  const Design design = parse_design(text, dir + "/design.json", dir);
  const auto r = identify::identify(design, identify::read_identify_spec(design));
  EXPECT_TRUE(r.filter_sensitivity.flagged.empty()) << r.filter_sensitivity.flagged.front();
  for (const auto& w : r.filter_sensitivity.warnings) ADD_FAILURE() << w;
  bool rank = false;
  for (const auto& w : r.warnings)
    rank |= w.find("rank") != std::string::npos || w.find("not identifiable") != std::string::npos;
  EXPECT_TRUE(rank) << "a still log must be reported as not exciting";
}

TEST_F(IdentifyInput, TooFewSamplesIsRefused) {
  expect_log_error(good_log_text(5), {"arm.csv", "too few samples"});
  // Also when trimming leaves too few.
  expect_log_error(good_log_text(100), {"arm.csv", "too few samples", "after resampling, trimming"},
                   kLog + std::string(R"(, "preprocess": {"trim": 0.48})"));
}

TEST_F(IdentifyInput, UnevenTimeStampsNeedResampling) {
  std::string text = "time,pos1,pos2,tau1,tau2\n";
  for (int i = 0; i < 100; ++i) text += std::to_string(i * 0.01 + (i == 40 ? 0.004 : 0)) + ",0,0,0,0\n";
  expect_log_error(text, {"arm.csv:42:1:", "uneven time step", "resample_dt"});
}

TEST_F(IdentifyInput, MissingLogFileIsNamed) {
  EXPECT_NE(error_of(dir, kLog).find("arm.csv: cannot open file"), std::string::npos);
}

// Bad sections: the message names the design file and the JSON path.
TEST_F(IdentifyInput, BadSectionsNameTheField) {
  write_text(dir + "/arm.csv", good_log_text(100));
  struct Case {
    std::string body, fragment;
  };
  const std::vector<Case> cases = {
      {R"("plots": false)", "design.json: identify.log: is required but missing"},
      {kLog + std::string(R"(, "frction": {"viscous": true})"), "identify.frction: unknown key (did you mean \"friction\"?)"},
      {kLog + std::string(R"(, "friction": {"viscous": 1})"), "identify.friction.viscous: must be true, false or an array"},
      {kLog + std::string(R"(, "friction": {"smooth_sign": "erf"})"), "identify.friction.smooth_sign: must be"},
      {kLog + std::string(R"(, "armature": [true])"), "identify.armature: must have 2 booleans"},
      {kLog + std::string(R"(, "loss": {"type": "l1", "scale": 1})"), "identify.loss.type: must be"},
      {kLog + std::string(R"(, "loss": {"type": "huber"})"), "identify.loss.scale: is required but missing"},
      {kLog + std::string(R"(, "initial": "zero")"), "identify.initial: must be"},
      {kLog + std::string(R"(, "preprocess": {"filter": {"order": 0, "cutoff": 5}})"), "identify.preprocess.filter.order"},
      {kLog + std::string(R"(, "preprocess": {"filter": {"order": 4}})"), "identify.preprocess.filter.cutoff: is required"},
      {kLog + std::string(R"(, "preprocess": {"resample_dt": -1})"), "identify.preprocess.resample_dt: must be > 0"},
      {kLog + std::string(R"(, "preprocess": {"decimate": 1.5})"), "identify.preprocess.decimate: must be a whole number"},
      {R"("log": {"file": "arm.csv", "columns": {"t": "time", "q": ["pos1"], "tau": ["tau1", "tau2"]}})",
       "identify.log.columns.q: must name 2 columns"},
      {R"("log": {"file": "arm.csv", "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"], "qd": []}})",
       "identify.log.columns.qd: unknown key"},
      {R"("log": {"file": "arm.csv", "sign": [1, 2], "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]}})",
       "identify.log.sign[1]: must be 1 or -1"},
      {R"("log": [])", "identify.log: must be a log object or a non-empty array"},
      {kLog + std::string(R"(, "compare": [{"name": "x", "theta": [1, 2]}])"), "identify.compare[0].theta: must have 5 elements"},
      {kLog + std::string(R"(, "preprocess": {"filter": {"order": 4, "cutoff": 60}})"), "Nyquist"},
  };
  for (const auto& c : cases) {
    const std::string message = error_of(dir, c.body);
    EXPECT_NE(message.find(c.fragment), std::string::npos) << "body: " << c.body << "\nmessage: " << message;
  }
}

}  // namespace
}  // namespace mrac::testing
