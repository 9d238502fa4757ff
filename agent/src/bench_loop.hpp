#pragma once
// What the agent does in one 5 ms control tick, without threads or clocks (the loop thread calls
// tick() on its deadlines; tests call it directly):
//   held cam measurement -> controller -> command -> driver (one period) -> new measurements,
// and, while an experiment runs, its reference schedule and the recording of (r, u) per tick and
// (t, y) per cam event into sample batches. The same order as sim::run_experiment.
//
// Controllers: the bench controller (the baseline PI of Eq. 26 until one is deployed) runs when no
// experiment does; a closed-loop experiment runs its own (the P gain of prbs_id, the step test's
// controller). Every switch is bumpless. Each sim::ControlLoop guards its measurement and output
// and falls back to the PI within the tick; the fallback is reported as a fault, and an
// experiment whose controller fell back ends as failed. A driver that runs out of data (a
// replay at the end of its file) ends the running experiment as stopped.
//
// Outputs (batches, faults, experiment ends, controller acknowledgements) collect in outbox() for
// the caller to take. Commands allocate (plans, controllers); tick() allocates only when a batch
// is handed over.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "driver.hpp"
#include "vvt/api/agent_protocol.hpp"
#include "vvt/sim/control_loop.hpp"
#include "vvt/sim/experiment_plan.hpp"

namespace vvt::agent {

struct BenchLoopOptions {
  double period_s = 0.005;
  double u0 = 2.5;  // operating-point offset of the bench controller (V)
  double idle_reference_deg = 0.0;
  double saturation_limit_s = 3.0;
  // A measurement older than this many cam-event periods (at the current rpm) is stale.
  double stale_periods = 3.0;
  long batch_ticks = 10;      // 50 ms at 5 ms
  long telemetry_ticks = 20;  // live-plot data every 100 ms of loop time
};

class BenchLoop {
 public:
  BenchLoop(Driver& driver, const BenchLoopOptions& options);

  // A validated plan with its reference schedule: what starting it needs that does not depend on
  // the bench. The schedule of a long plan is a megabyte and milliseconds of work, so the network
  // thread prepares it and the tick only moves it in. Throws InvalidArgument for a bad plan.
  struct PreparedPlan {
    sim::ExperimentPlan plan;
    Eigen::VectorXd schedule;
    double period_s = 0.0;
  };
  static PreparedPlan prepare(const sim::ExperimentPlan& plan, double period_s);

  // ---- commands (between ticks) ----
  // Starts a plan; returns why not if it cannot (another experiment runs, a bad plan). A driver
  // that can restart (simulated benches) starts again from rest with `seed`: the experiment is
  // then sample for sample what sim::run_experiment gives for that plan, operating point and seed.
  std::optional<std::string> start_experiment(std::int64_t experiment_id, PreparedPlan prepared,
                                              std::optional<std::uint64_t> seed = std::nullopt);
  // The same, preparing the plan here (tests, tools: not for a real-time tick).
  std::optional<std::string> start_experiment(std::int64_t experiment_id,
                                              const sim::ExperimentPlan& plan,
                                              std::optional<std::uint64_t> seed = std::nullopt);
  // Ends the running experiment (if it is `experiment_id`, or any when none) as "stopped".
  void stop(std::optional<std::int64_t> experiment_id);
  // Validates and installs a deployed controller as the bench controller (active at once when
  // idle, after the experiment otherwise). Queues the acknowledgement.
  void deploy(std::int64_t deployment_id, std::int64_t version,
              const control::Controller& controller);
  // Simulated benches; returns why not otherwise.
  std::optional<std::string> set_operating_point(const sim::OperatingPoint& op);

  // ---- the tick ----
  void tick();

  // ---- state ----
  std::vector<api::agent::AgentMessage>& outbox() { return outbox_; }
  api::agent::Status status() const;  // without loop statistics
  std::int64_t ticks() const { return tick_; }
  bool experiment_running() const { return experiment_.has_value(); }
  double last_command() const { return last_command_; }
  double held_measurement() const { return held_; }
  std::int64_t controller_version() const { return version_; }
  bool fallback_active() const;

 private:
  struct Experiment {
    std::int64_t id = 0;
    sim::ExperimentPlan plan;
    Eigen::VectorXd schedule;
    long settle_ticks = 0;
    double settle_value = 0.0;
    long k = -1;  // recorded tick index; < 0 while settling
    long settled = 0;
    bool open_loop = false;
    std::unique_ptr<sim::ControlLoop> loop;  // closed-loop plans
    double record_start_s = 0.0;
    api::agent::SampleChecksum checksum;
    std::int64_t measurements = 0;
    double last_y_time = -1.0;
    api::agent::Samples batch;
  };

  std::unique_ptr<sim::ControlLoop> make_loop(const lti::StateSpace& controller, double u0,
                                              const control::Limits& limits) const;
  void flush_batch(Experiment& e);
  void finish_experiment(const std::string& status, const std::string& reason);
  void report_fallback(const sim::ControlLoop& loop, std::optional<long>& reported);
  void flush_telemetry();

  Driver& driver_;
  BenchLoopOptions options_;
  std::unique_ptr<sim::ControlLoop> bench_loop_;  // baseline PI or the deployed controller
  std::optional<Experiment> experiment_;
  std::vector<sim::CamMeasurement> measurements_;
  std::vector<api::agent::AgentMessage> outbox_;
  std::int64_t tick_ = 0;
  std::int64_t version_ = 0;  // deployed controller version, 0: baseline
  bool have_measurement_ = false;
  double held_ = 0.0;
  long age_ = 0;  // ticks since the last cam event
  double last_command_ = 0.0;
  double reference_ = 0.0;  // of the bench controller
  std::optional<long> bench_fallback_reported_, experiment_fallback_reported_;
  api::agent::Telemetry telemetry_;
};

}  // namespace vvt::agent
