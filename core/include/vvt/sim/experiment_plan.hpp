#pragma once
// The experiments a bench (simulated or real) executes, defined once for the simulator, vvtctl and
// the agent. Each plan fixes the reference (closed loop) or command (open loop) at every 5 ms tick.

#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <Eigen/Dense>

#include "vvt/control/controller.hpp"

namespace vvt::sim {

// Closed-loop identification (paper §5.1): P controller u = u0 + kp (r - y), reference
// nominal + inverse PRBS. The loop first holds the nominal reference for settle_s (not recorded).
struct PrbsIdPlan {
  double kp = 0.1;              // V/deg
  int prbs_order = 13;          // nb, m = 2^nb - 1
  double amplitude_deg = 12.0;  // PRBS levels nominal +- amplitude
  double nominal_deg = 14.0;
  int periods = 1;        // inverse-PRBS periods (2 m digits each)
  int hold = 1;           // ticks per PRBS digit
  double settle_s = 2.0;  // nominal hold before recording
};

// Reference steps (e.g. 0 -> 20 -> 0 deg) under a given controller, each held hold_s. The first
// level is also held for settle_s before recording.
struct StepTestPlan {
  control::Controller controller;
  std::vector<double> steps_deg = {0.0, 20.0, 0.0};
  double hold_s = 3.0;
  double settle_s = 1.0;
};

// Open-loop command schedule: volts[i] from switch_times_s[i-1] (volts[0] from 0) until the next
// switch. Recording starts at once.
struct OpenLoopPlan {
  std::vector<double> volts = {0.0, 5.0};
  std::vector<double> switch_times_s = {1.0};
  double duration_s = 3.0;
};

struct ExperimentPlan {
  std::variant<PrbsIdPlan, StepTestPlan, OpenLoopPlan> kind;
  double u0 = 2.5;  // operating-point offset of the closed-loop command (V)
  // Recorded length; unset = the plan's natural length (PRBS periods, steps x hold, open-loop
  // duration). Longer PRBS records repeat the sequence, longer step records extend the last level.
  std::optional<double> duration_s;
};

// "prbs_id" | "step_test" | "open_loop".
std::string_view plan_name(const ExperimentPlan& plan);

// Throws InvalidArgument naming the offending field.
void validate(const ExperimentPlan& plan);

// Number of recorded ticks at the given control period.
long recorded_ticks(const ExperimentPlan& plan, double period_s);

// Reference (closed-loop plans) or command (open loop) at each recorded tick.
Eigen::VectorXd plan_schedule(const ExperimentPlan& plan, double period_s);

// Value held during settling before recording (closed-loop plans: the first reference).
double settle_reference(const ExperimentPlan& plan);
double settle_duration_s(const ExperimentPlan& plan);

}  // namespace vvt::sim
