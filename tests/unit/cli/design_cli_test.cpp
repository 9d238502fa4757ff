// vvtctl design / analyze, run as the real binary: JSON on stdout on success; on bad input a
// non-zero exit, one line on stderr and nothing on stdout.

#include "cli_runner.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reference_data.hpp"

namespace {

using namespace vvt::cli_testing;

const char* kEq27 = R"({"domain":"continuous","ts":0,"a":[[-7.62,-20.68],[1,0]],"b":[[1],[0]],
                        "c":[[-0.063,647.39]],"d":[[0]]})";

void expect_clean_failure(const CliRun& r, const std::string& what) {
  EXPECT_NE(r.code, 0) << what;
  EXPECT_TRUE(r.out.empty()) << what << ": stdout was '" << r.out << "'";
  ASSERT_FALSE(r.err.empty()) << what;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << what << ": stderr must be one line: " << r.err;
}

TEST(DesignCli, SingleFromModelFileReproducesEq29) {
  const fs::path model = write_file("eq27.json", kEq27);
  const CliRun r = vvtctl("design --model " + model.string() +
                          " --variant single --wp 1 --v 0.01 --r 1 --ybar 50");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("kind"), "occ");
  EXPECT_NEAR(j.at("design").at("y").at(0).at(0).get<double>(), 50.0, 5e-5);
  EXPECT_NEAR(j.at("design").at("q").at(0).get<double>() / 0.209952, 1.0, 1e-3);
  const auto& den = j.at("continuous").at("tf").at("den");
  EXPECT_NEAR(den.at(1).get<double>() / den.at(0).get<double>() / 130.971, 1.0, 1e-3);
  EXPECT_DOUBLE_EQ(j.at("discrete").at("ts").get<double>(), 0.005);
  EXPECT_TRUE(r.err.empty());
}

TEST(DesignCli, DualInputFromTransferFunctionAndPi) {
  const CliRun r = vvtctl(
      "design --num 0.0003,-0.06,647.2 --den 1,7.615,20.67 --variant dual_input --r 1,20 --ybar "
      "200");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("kind"), "occ_dual_input");
  EXPECT_NEAR(j.at("design").at("y").at(0).at(0).get<double>(), 200.0, 2e-4);
  const CliRun pi = vvtctl("design --variant pi --kp 0.2 --ki 0.1");
  ASSERT_EQ(pi.code, 0) << pi.err;
  EXPECT_EQ(nlohmann::json::parse(pi.out).at("kind"), "pi");
}

TEST(DesignCli, FixedQAndAlpha) {
  const fs::path model = write_file("eq27b.json", kEq27);
  const CliRun r =
      vvtctl("design --model " + model.string() + " --variant integrator --q 2.93889 --alpha 2");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("design").at("verdict"), "fixed_q");
  EXPECT_NEAR(j.at("design").at("y").at(0).at(0).get<double>(), 10.0, 1e-3);
}

TEST(DesignCli, UpdateRuleIsRecorded) {
  const fs::path model = write_file("eq27u.json", kEq27);
  for (const char* rule : {"secant", "fixed"}) {
    const CliRun r =
        vvtctl("design --model " + model.string() + " --variant single --ybar 50 --update " + rule);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("design").at("update"), rule);
    EXPECT_NEAR(j.at("design").at("y").at(0).at(0).get<double>(), 50.0, 1e-4);
  }
}

TEST(DesignCli, BadInputFailsCleanly) {
  const fs::path model = write_file("eq27c.json", kEq27);
  const std::string m = " --model " + model.string();
  expect_clean_failure(vvtctl("design" + m + " --variant triple --ybar 50"), "unknown variant");
  expect_clean_failure(vvtctl("design" + m + " --variant single --ybar 0.5"),
                       "Ybar below the minimum");
  expect_clean_failure(vvtctl("design" + m + " --variant single"), "neither ybar nor q");
  expect_clean_failure(vvtctl("design" + m + " --variant single --ybar 50 --q 1"),
                       "both ybar and q");
  expect_clean_failure(vvtctl("design" + m + " --variant dual_input --r 1 --ybar 50"),
                       "one weight for dual");
  expect_clean_failure(vvtctl("design" + m + " --variant single --ybar 50 --bogus 1"),
                       "unknown option");
  expect_clean_failure(vvtctl("design" + m + " --variant single --ybar 50 --update newton"),
                       "unknown update rule");
  const fs::path malformed = write_file("bad.json", "{\"domain\": \"continuous\", \"a\": [[1, 2]");
  expect_clean_failure(
      vvtctl("design --model " + malformed.string() + " --variant single --ybar 50"), "malformed");
  const fs::path nonsquare =
      write_file("ns.json", R"({"domain":"continuous","ts":0,"a":[[1,2]],"b":[[1]],
                                                     "c":[[1,0]],"d":[[0]]})");
  expect_clean_failure(
      vvtctl("design --model " + nonsquare.string() + " --variant single --ybar 50"), "non-square");
  const fs::path mismatch =
      write_file("mm.json", R"({"domain":"continuous","ts":0,"a":[[-1,0],[0,-2]],
                                                    "b":[[1],[0],[0]],"c":[[1,0]],"d":[[0]]})");
  expect_clean_failure(
      vvtctl("design --model " + mismatch.string() + " --variant single --ybar 50"), "mismatch");
  // Unstable plant whose unstable mode the output cannot see: undetectable design problem.
  const fs::path undetectable =
      write_file("ud.json", R"({"domain":"continuous","ts":0,"a":[[1,0],[0,-2]],
                                                        "b":[[1],[1]],"c":[[0,1]],"d":[[0]]})");
  expect_clean_failure(
      vvtctl("design --model " + undetectable.string() + " --variant single --ybar 50"),
      "undetectable");
  expect_clean_failure(vvtctl("design --model /nonexistent.json --variant single --ybar 50"),
                       "missing file");
  expect_clean_failure(vvtctl("design --num 1,2,3 --den 1,2 --variant single --ybar 50"),
                       "improper tf");
}

TEST(AnalyzeCli, PaperControllersOnEq25) {
  const CliRun d = vvtctl(
      "design --num 0.0003,-0.06,647.2 --den 1,7.615,20.67 --variant dual_input --r 1,20 --ybar "
      "200");
  ASSERT_EQ(d.code, 0) << d.err;
  const fs::path controller = write_file("dual.json", d.out);
  const fs::path plant = write_file("eq25.json", R"({"domain":"continuous","ts":0,
      "tf":{"num":[0.0003,-0.06,647.2],"den":[1,7.615,20.67]}})");
  const CliRun a =
      vvtctl("analyze --model " + plant.string() + " --controller " + controller.string() +
             " --step 20 --sampled --ratio 4 --quant 1 --umin 0 --umax 5 --u0 2.5");
  ASSERT_EQ(a.code, 0) << a.err;
  const auto j = nlohmann::json::parse(a.out);
  EXPECT_TRUE(j.at("loop").at("stable").get<bool>());
  EXPECT_GT(j.at("loop").at("phase_margin_deg").get<double>(), 0.0);
  const auto& m = j.at("step").at("metrics");
  EXPECT_NEAR(m.at("settling_time_s").get<double>(), 2.162, 0.03);
  EXPECT_TRUE(j.at("sampled").at("loop").at("stable").get<bool>());
  EXPECT_TRUE(j.at("sampled").at("metrics").contains("overshoot_deg"));
  // The bench loop with the cam phase held for 4 ticks (20 ms): Eq. 31 stays stable there.
  const auto& multirate = j.at("sampled").at("multirate");
  EXPECT_EQ(multirate.at("ratio").get<int>(), 4);
  EXPECT_NEAR(multirate.at("period_s").get<double>(), 0.02, 1e-12);
  EXPECT_TRUE(multirate.at("stable").get<bool>());
  EXPECT_GT(multirate.at("spectral_radius").get<double>(), 0.0);
  EXPECT_LT(multirate.at("spectral_radius").get<double>(), 1.0);
}

TEST(AnalyzeCli, BadInputFailsCleanly) {
  const fs::path plant = write_file("eq27d.json", kEq27);
  const fs::path bad = write_file("badc.json", R"({"kind":"occ"})");
  expect_clean_failure(
      vvtctl("analyze --model " + plant.string() + " --controller " + bad.string()), "no discrete");
  expect_clean_failure(vvtctl("analyze --model " + plant.string()), "no controller");
  const fs::path garbage = write_file("garbage.json", "not json");
  expect_clean_failure(
      vvtctl("analyze --model " + plant.string() + " --controller " + garbage.string()), "garbage");
  expect_clean_failure(
      vvtctl("analyze --model " + plant.string() + " --controller " + bad.string() + " --ratio 4"),
      "ratio without sampled");
}

}  // namespace
