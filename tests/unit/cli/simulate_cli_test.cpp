// vvtctl simulate, run as the real binary: the experiment CSV on stdout (readable by the CSV reader
// and by vvtctl identify); on bad options a non-zero exit, one line on stderr, nothing on stdout.

#include "cli_runner.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "vvt/api/controller_json.hpp"
#include "vvt/api/experiment_csv.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/control/pi_controller.hpp"

namespace {

using namespace vvt::cli_testing;

vvt::api::ExperimentCsv parse(const std::string& text) {
  std::istringstream in(text);
  return vvt::api::read_experiment_csv(in);
}

TEST(SimulateCli, OpenLoopWritesTheExperimentCsv) {
  const CliRun r = vvtctl(
      "simulate --plan open_loop --volts 0,5 --switch-at 1 --duration 2 --rpm 1500 --oil-psi 60");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto csv = parse(r.out);
  EXPECT_EQ(csv.metadata.bench.value_or(""), "sim");
  EXPECT_DOUBLE_EQ(csv.metadata.rpm.value_or(0.0), 1500.0);
  EXPECT_DOUBLE_EQ(csv.metadata.oil_psi.value_or(0.0), 60.0);
  EXPECT_DOUBLE_EQ(csv.metadata.input_period_s.value_or(0.0), 0.005);
  ASSERT_EQ(csv.record.u.size(), 400);
  EXPECT_DOUBLE_EQ(csv.record.u(0), 0.0);
  EXPECT_DOUBLE_EQ(csv.record.u(399), 5.0);
  EXPECT_NEAR(static_cast<double>(csv.record.y.size()), 100.0, 1.0);  // 20 ms cam period
  EXPECT_NE(r.out.find("t,r,u,y,y_t"), std::string::npos);  // events are off the tick grid
  EXPECT_GT(csv.record.y(csv.record.y.size() - 1), 20.0);   // advanced after the step
}

TEST(SimulateCli, SameSeedSameBytes) {
  const std::string args =
      "simulate --plan prbs_id --prbs-order 8 --settle 0.5 --rpm 1000 "
      "--oil-psi 60 --seed ";
  const CliRun a = vvtctl(args + "7"), b = vvtctl(args + "7"), c = vvtctl(args + "8");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
}

TEST(SimulateCli, PrbsOutputIsValidInputOfIdentify) {
  const CliRun sim = vvtctl(
      "simulate --plan prbs_id --kp 0.1 --prbs-order 13 --amplitude 12 --nominal 14 --periods 1 "
      "--settle 2 --rpm 1500 --oil-psi 60");
  ASSERT_EQ(sim.code, 0) << sim.err;
  const auto csv = parse(sim.out);
  EXPECT_DOUBLE_EQ(csv.metadata.kp.value_or(0.0), 0.1);
  EXPECT_EQ(csv.record.r.size(), 2 * 8191);  // one inverse period, 81.91 s
  const fs::path file = temp_dir() / "prbs.csv";
  std::ofstream(file) << sim.out;
  const CliRun id = vvtctl("identify " + file.string() + " --order 2");
  ASSERT_EQ(id.code, 0) << id.err;
  const auto model = nlohmann::json::parse(id.out);
  EXPECT_TRUE(model.contains("a"));
}

TEST(SimulateCli, StepTestWithPiOrControllerJson) {
  const CliRun pi = vvtctl(
      "simulate --plan step_test --pi 0.2,0.1 --steps 0,20,0 --hold 3 "
      "--rpm 1500 --oil-psi 60");
  ASSERT_EQ(pi.code, 0) << pi.err;
  const auto csv = parse(pi.out);
  ASSERT_EQ(csv.record.r.size(), 1800);
  EXPECT_EQ(csv.record.r(700), 20.0);
  EXPECT_NEAR(csv.record.y(csv.record.y.size() / 2 - 5), 20.0, 2.0);  // settled at 20 deg

  const fs::path file = temp_dir() / "pi.json";
  std::ofstream(file) << vvt::api::controller_to_json(vvt::control::pi_controller(0.2, 0.1)).dump();
  const CliRun json = vvtctl("simulate --plan step_test --controller " + file.string() +
                             " --steps 0,20,0 --hold 3 --rpm 1500 --oil-psi 60");
  ASSERT_EQ(json.code, 0) << json.err;
  EXPECT_EQ(json.out, pi.out);  // the same controller, the same experiment
}

TEST(SimulateCli, BadOptionsFailWithOneLineAndNoOutput) {
  const char* bad[] = {
      "simulate --rpm 1500 --oil-psi 60",                                 // no plan
      "simulate --plan warp --rpm 1500 --oil-psi 60",                     // unknown plan
      "simulate --plan open_loop --oil-psi 60",                           // no rpm
      "simulate --plan open_loop --rpm 5000 --oil-psi 60",                // rpm out of range
      "simulate --plan open_loop --rpm 1500 --oil-psi 60 --bogus 1",      // unknown option
      "simulate --plan open_loop --rpm 1500 --oil-psi 60 --volts 0,5,1",  // switches missing
      "simulate --plan prbs_id --rpm 1500 --oil-psi 60 --kp abc",         // not a number
      "simulate --plan prbs_id --rpm 1500 --oil-psi 60 --prbs-order 0",   // bad order
      "simulate --plan step_test --rpm 1500 --oil-psi 60",                // no controller
      "simulate --plan step_test --pi 0.2 --rpm 1500 --oil-psi 60",       // one gain
      "simulate --plan step_test --controller /nonexistent.json --rpm 1500 --oil-psi 60",
      "simulate --plan open_loop --rpm 1500 --oil-psi 60 --seed -3",  // bad seed
  };
  for (const char* args : bad) {
    const CliRun r = vvtctl(args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_TRUE(r.out.empty()) << args;
    EXPECT_FALSE(r.err.empty()) << args;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << args << ": " << r.err;
  }
}

}  // namespace
