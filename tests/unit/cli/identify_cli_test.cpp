// vvtctl identify, run as the real binary: the identification JSON on stdout on success; on bad
// input a non-zero exit, one line on stderr naming the problem, and nothing on stdout.

#include "cli_runner.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include "test_paths.hpp"

namespace {

using namespace vvt::cli_testing;

const std::string kExample = std::string(VVT_TEST_DATA_DIR) + "/example-prbs-1500rpm.csv";

// A syntactically valid experiment: `rows` ticks, a pseudo-random +-12 deg reference (or a
// constant one), a crude first-order response, y every `every` rows.
std::string experiment_csv(int rows, int every, bool excited = true) {
  std::ostringstream s;
  s << "# input_period_s: 0.005\n# kp: 0.1\nt,r,u,y\n";
  unsigned state = 12345;
  double y = 14.0;
  for (int k = 0; k < rows; ++k) {
    state = state * 1103515245u + 12345u;
    const double r = excited ? 14.0 + ((state >> 16) & 1 ? 12.0 : -12.0) : 14.0;
    const double u = 0.45 + 0.1 * (r - y);
    y += 0.05 * (r - y);
    s << k * 0.005 << "," << r << "," << u << ",";
    if (k % every == 0) s << std::round(y);
    s << "\n";
  }
  return s.str();
}

void expect_one_line_error(const CliRun& r, const std::string& needle) {
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(r.out.empty()) << r.out.substr(0, 200);
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;  // exactly one line
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

bool all_finite(const nlohmann::json& j) {
  if (j.is_number()) return std::isfinite(j.get<double>());
  for (const auto& item : j) {
    if ((item.is_array() || item.is_object() || item.is_number()) && !all_finite(item))
      return false;
  }
  return true;
}

TEST(IdentifyCli, IdentifiesTheBundledExample) {
  const CliRun r = vvtctl("identify " + kExample);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("domain"), "discrete");
  EXPECT_DOUBLE_EQ(j.at("ts").get<double>(), 0.005);
  EXPECT_EQ(j.at("order"), 2);
  EXPECT_EQ(j.at("q"), 60);
  EXPECT_EQ(j.at("method"), "direct");
  EXPECT_EQ(j.at("continuous").at("domain"), "continuous");
  EXPECT_EQ(j.at("closed_loop").at("domain"), "discrete");
  EXPECT_GT(j.at("markov").size(), 100u);
  EXPECT_GT(j.at("singular_values").size(), 2u);
  EXPECT_TRUE(j.at("fit").contains("closed_loop_output_nrmse"));
  EXPECT_TRUE(j.at("fit").contains("markov_nrmse"));
  EXPECT_EQ(j.at("continuous").at("tf").at("den").size(), 3u);
  EXPECT_TRUE(all_finite(j));
  // DC gain of the continuous model near the nominal plant's 31.31 deg/V.
  const auto& tf = j.at("continuous").at("tf");
  const double dc = tf.at("num").back().get<double>() / tf.at("den").back().get<double>();
  EXPECT_NEAR(dc, 31.31, 0.1 * 31.31);
}

TEST(IdentifyCli, FlagsSelectMethodOrderAndMarkovCount) {
  const CliRun r =
      vvtctl("identify " + kExample + " --method indirect --order 2 --markov 40 --kp 0.1");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("method"), "indirect");
  EXPECT_EQ(j.at("q"), 40);
  EXPECT_EQ(j.at("order"), 2);
}

TEST(IdentifyCli, DataCovarianceIsReported) {
  const CliRun r = vvtctl("identify " + kExample + " --order 2 --covariance data");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("covariance"), "data");
  ASSERT_TRUE(j.contains("residual_resonance"));  // null when no line stands out of the noise
  const CliRun bad = vvtctl("identify " + kExample + " --covariance both");
  EXPECT_EQ(bad.code, 2);
  expect_one_line_error(bad, "--covariance");
}

TEST(IdentifyCli, RefinementIsTheDefaultAndUncertaintyIsAsked) {
  const CliRun r = vvtctl("identify " + kExample + " --order 2 --uncertainty");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("refinement").at("method"), "oe");
  EXPECT_TRUE(j.at("refinement").at("applied").get<bool>()) << j.at("refinement").dump();
  EXPECT_EQ(j.at("uncertainty").at("bode").at("f_hz").size(), 100u);
  const CliRun none = vvtctl("identify " + kExample + " --order 2 --refine none");
  ASSERT_EQ(none.code, 0) << none.err;
  const auto jn = nlohmann::json::parse(none.out);
  EXPECT_FALSE(jn.contains("refinement"));
  EXPECT_FALSE(jn.contains("uncertainty"));
  const CliRun bad = vvtctl("identify " + kExample + " --refine lm");
  EXPECT_EQ(bad.code, 2);
  expect_one_line_error(bad, "--refine");
  const CliRun conflict = vvtctl("identify " + kExample + " --refine none --uncertainty");
  EXPECT_EQ(conflict.code, 2);
  expect_one_line_error(conflict, "--uncertainty");
  const CliRun data = vvtctl("identify " + kExample + " --covariance data --uncertainty");
  EXPECT_EQ(data.code, 2);
  expect_one_line_error(data, "--remove-mode-hz");
}

TEST(IdentifyCli, UnknownMethodIsAUsageError) {
  const CliRun r = vvtctl("identify " + kExample + " --method both");
  EXPECT_EQ(r.code, 2);
  expect_one_line_error(r, "--method");
}

TEST(IdentifyCli, MissingColumn) {
  const fs::path p = write_file("missing.csv", "t,r,u\n0,14,0.4\n0.005,14,0.4\n");
  expect_one_line_error(vvtctl("identify " + p.string()), "'y'");
}

TEST(IdentifyCli, NonNumericValue) {
  std::string text = experiment_csv(400, 4);
  text[text.find("\n", text.find("t,r,u,y")) + 1] = 'x';  // first t becomes "x..."
  const fs::path p = write_file("nonnumeric.csv", text);
  const CliRun r = vvtctl("identify " + p.string());
  expect_one_line_error(r, "not a number");
  EXPECT_NE(r.err.find("line 4"), std::string::npos) << r.err;
}

TEST(IdentifyCli, NonFiniteValue) {
  std::string text = experiment_csv(400, 4);
  const auto row = text.find("\n0.05,");
  const auto comma = text.find(',', row + 1);
  text.replace(comma + 1, text.find(',', comma + 1) - comma - 1, "inf");
  const fs::path p = write_file("nonfinite.csv", text);
  expect_one_line_error(vvtctl("identify " + p.string()), "not finite");
}

TEST(IdentifyCli, TooFewSamples) {
  const fs::path p = write_file("short.csv", experiment_csv(120, 4));
  expect_one_line_error(vvtctl("identify " + p.string()), "too few samples");
}

TEST(IdentifyCli, UnusableRateRatio) {
  const fs::path p = write_file("slow.csv", experiment_csv(20000, 100));
  expect_one_line_error(vvtctl("identify " + p.string()), "unusable rate ratio");
}

TEST(IdentifyCli, NoExcitation) {
  const fs::path p = write_file("flat.csv", experiment_csv(4000, 4, false));
  expect_one_line_error(vvtctl("identify " + p.string()), "no excitation");
}

TEST(IdentifyCli, MissingGainIsNamed) {
  std::string text = experiment_csv(400, 4);
  text.erase(text.find("# kp: 0.1\n"), 10);
  const fs::path p = write_file("nogain.csv", text);
  expect_one_line_error(vvtctl("identify " + p.string()), "kp");
}

TEST(IdentifyCli, MissingFile) {
  expect_one_line_error(vvtctl("identify " + (temp_dir() / "absent.csv").string()), "cannot open");
}

}  // namespace
