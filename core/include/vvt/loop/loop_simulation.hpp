#pragma once
// The one engine that steps every simulated bench loop: the synthetic identification experiment
// (ident), the sampled-loop step of a design (control) and the simulated phaser bench (sim).
//
// Each control tick: the measurements due at the tick are taken (they see the state before the new
// command), the law computes the command from the reference and the latest held measurement, and
// the plant holds that command for one period, reporting the measurements that fall inside it.
// Those arrive between ticks, so the law uses them from the next tick on: the multirate hold. The
// plant (linear ZOH in linear_plant.hpp, the nonlinear phaser in sim) and the law (P here, the
// ControllerExecutor in control, the guarded ControlLoop in sim) are pluggable.

#include <functional>
#include <vector>

#include <Eigen/Dense>

namespace vvt::loop {

struct Measurement {
  double t = 0.0;         // when (s): the plant's clock, or from the record's start in a Trace
  double measured = 0.0;  // what the sensor reported (quantised, noisy)
  double truth = 0.0;     // the plant's output at that instant
};

class Plant {
 public:
  virtual ~Plant() = default;
  virtual double time() const = 0;    // s, at a tick boundary
  virtual double output() const = 0;  // the true output now, with the command last applied
  // Appends the measurements due at this instant, taken before this tick's command.
  virtual void measure_at_tick(std::vector<Measurement>& out) = 0;
  // Holds `command` for one control period; appends the measurements inside it, in time order.
  virtual void advance(double command, std::vector<Measurement>& out) = 0;
};

class Law {
 public:
  virtual ~Law() = default;
  // This tick's command from the reference and the held measurement, `age_ticks` ticks after it
  // arrived (0: during the last period or at this tick).
  virtual double command(double reference, double held, long age_ticks) = 0;
};

// u = u_ff + kp (r - held), unsaturated: the P loop of the identification experiment.
class ProportionalLaw final : public Law {
 public:
  ProportionalLaw(double kp, double u_ff) : kp_(kp), u_ff_(u_ff) {}
  double command(double reference, double held, long) override {
    return u_ff_ + kp_ * (reference - held);
  }

 private:
  double kp_, u_ff_;
};

// The command is the reference itself: an open-loop schedule of volts.
class OpenLoopLaw final : public Law {
 public:
  double command(double reference, double, long) override { return reference; }
};

struct RunOptions {
  double period_s = 0.005;  // control tick
  long settle_ticks = 0;    // ticks before the record, at settle_reference, not recorded
  double settle_reference = 0.0;
  double initial_held = 0.0;              // the held measurement before the first one arrives
  std::function<void()> on_record_start;  // called once, after the settle, before the record
};

struct Trace {
  Eigen::VectorXd r, u;                   // per recorded tick: reference and command
  Eigen::VectorXd y;                      // the plant's output at each tick, before its command
  Eigen::VectorXd held;                   // the measurement the law used at each tick
  std::vector<Measurement> measurements;  // in [0, n T) of the record, t strictly increasing
};

// settle_ticks unrecorded ticks, then one recorded tick per reference entry. Throws InvalidArgument
// for a non-positive period or a negative settle.
Trace run(Plant& plant, Law& law, const Eigen::VectorXd& reference, const RunOptions& options);

}  // namespace vvt::loop
