#pragma once
// Executes an experiment plan on the simulated phaser, tick by tick through the control loop, and
// returns what a bench would record: a MultirateRecord (reference and command at every tick, cam
// measurements at their event times) plus metadata. Runs as fast as the CPU allows.

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Dense>

#include "vvt/ident/multirate_record.hpp"
#include "vvt/sim/control_loop.hpp"
#include "vvt/sim/experiment_plan.hpp"
#include "vvt/sim/phaser_parameters.hpp"

namespace vvt::sim {

struct SimulationSetup {
  PhaserParameters parameters;
  OperatingPoint operating_point;
  std::uint64_t seed = 1;
  double period_s = 0.005;          // control tick
  double initial_phase_deg = 0.0;   // vane phase when the run starts (before settling)
  double saturation_limit_s = 3.0;  // guard of the control loop
};

struct ExperimentResult {
  ident::MultirateRecord record;
  std::string plan;  // plan_name()
  OperatingPoint operating_point;
  std::optional<double> kp;  // prbs_id: the P gain
  double u0 = 2.5;
  std::uint64_t seed = 1;
  bool measurements_on_grid = false;
  Eigen::VectorXd true_phase_deg;  // vane phase at each tick (simulation only, no wind-up)
  FallbackReason fallback = FallbackReason::none;
  std::optional<double> fallback_time_s;  // from the start of the record
};

// Throws InvalidArgument for a bad plan or setup (e.g. a controller sampled at another period).
ExperimentResult run_experiment(const ExperimentPlan& plan, const SimulationSetup& setup = {});

}  // namespace vvt::sim
