#include "vvt/control/controller_executor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "vvt/error.hpp"
#include "vvt/linalg/riccati.hpp"

namespace vvt::control {

namespace {

// Kalman predictor gain L of (A, C) with unit weights (A - L C Schur), from the dual DARE; empty
// when (C, A) is not detectable (or has an unobservable mode on the unit circle).
Eigen::VectorXd observer_gain(const Eigen::MatrixXd& a, const Eigen::VectorXd& c) {
  const Eigen::Index n = a.rows();
  try {
    const linalg::RiccatiSolution s = linalg::solve_dare(
        a.transpose(), c, Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Identity(1, 1));
    const Eigen::VectorXd l = s.gain.row(0).transpose();
    // eig(A' - C' L') = eig(A - L C), returned by the solver.
    for (const auto& p : s.closed_loop_eigenvalues) {
      if (!(std::abs(p) < 1.0)) return {};
    }
    return l.allFinite() ? l : Eigen::VectorXd();
  } catch (const NumericalError&) {
    return {};
  } catch (const InvalidArgument&) {
    return {};
  }
}

}  // namespace

ControllerExecutor::ControllerExecutor(const lti::StateSpace& k, const Limits& limits, double u0,
                                       AntiWindup anti_windup)
    : limits_(limits), u0_(u0) {
  lti::validate(k);
  validate(limits);
  if (!k.is_discrete())
    throw InvalidArgument("controller executor needs a discrete controller (ts > 0)");
  if (!k.is_siso())
    throw InvalidArgument("controller executor needs a SISO controller (error -> command)");
  if (!std::isfinite(u0))
    throw InvalidArgument("controller executor: operating point u0 must be finite");
  a_ = k.a;
  b_ = k.b.col(0);
  c_ = k.c.row(0).transpose();
  d_ = k.d(0, 0);
  ts_ = k.ts;
  const Eigen::Index n = a_.rows();
  x_ = Eigen::VectorXd::Zero(n);
  x_next_ = Eigen::VectorXd::Zero(n);
  integral_action_ = has_integral_action(k);
  anti_windup_ = anti_windup == AntiWindup::conditional || anti_windup == AntiWindup::observer ||
                 (anti_windup == AntiWindup::automatic && integral_action_);
  if (anti_windup == AntiWindup::observer) {
    observer_gain_ = observer_gain(a_, c_);
    observer_ = observer_gain_.size() == n;
  }

  // Equilibria with zero error: (I - A) x = 0. With integral action the null space is non-trivial;
  // pick the null vector v with C v = 1 so that the output is exactly the requested command.
  equilibrium_direction_ = Eigen::VectorXd::Zero(n);
  min_norm_direction_ = Eigen::VectorXd::Zero(n);
  if (n > 0) {
    if (integral_action_) {
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd::Identity(n, n) - a_,
                                            Eigen::ComputeFullU | Eigen::ComputeFullV);
      const Eigen::VectorXd v = svd.matrixV().col(n - 1);
      const double cv = c_.dot(v);
      if (std::abs(cv) > 1e-12 * std::max(1.0, c_.norm())) {
        equilibrium_direction_ = v / cv;
        has_equilibrium_direction_ = true;
        // The integrator-mode coordinate w'x / w'v (w the left null vector). Under a constant
        // error e it grows by (w'B / w'v) e per tick, the output by that times C v = 1.
        const Eigen::VectorXd w = svd.matrixU().col(n - 1);
        const double wv = w.dot(equilibrium_direction_);
        if (std::abs(wv) > 1e-12 * w.norm() * equilibrium_direction_.norm() && w.dot(b_) != 0.0) {
          integral_projector_ = w / wv;
        }
      }
    }
    const double cc = c_.squaredNorm();
    if (cc > 0.0) min_norm_direction_ = c_ / cc;
  }
  last_command_ = std::clamp(u0_, limits_.u_min, limits_.u_max);
  last_unsaturated_ = u0_;
}

ControllerExecutor::ControllerExecutor(const Controller& controller, double u0,
                                       AntiWindup anti_windup)
    : ControllerExecutor(controller.discrete, controller.limits, u0, anti_windup) {}

double ControllerExecutor::step(double error) {
  if (!std::isfinite(error)) {
    // A dead sensor must not look like zero error: report it through a non-finite output (the
    // caller's guard falls back) and keep the state as it was.
    last_unsaturated_ = std::numeric_limits<double>::quiet_NaN();
    saturated_ = false;
    return last_unsaturated_;
  }
  const double u_unsat = u0_ + c_.dot(x_) + d_ * error;
  const double u = std::clamp(u_unsat, limits_.u_min, limits_.u_max);
  saturated_ = u != u_unsat;

  x_next_.noalias() = a_ * x_;
  x_next_ += b_ * error;
  if (observer_) {
    if (saturated_) x_next_ += observer_gain_ * (u - u_unsat);
  } else if (anti_windup_ && saturated_) {
    const double push = c_.dot(x_next_) - c_.dot(x_);  // change of the state part of the output
    const bool above = u_unsat > limits_.u_max;
    bool hold = above ? push > 0.0 : push < 0.0;
    if (integral_projector_.size() == x_.size()) {
      // ... and only while the error still drives the integral into the limit. Once it reverses
      // (the output has overshot) the controller must unwind. Only the integrator mode is held;
      // the other modes run on (a held multi-state controller can stay at the limit, C (A - I) x
      // keeping its sign whatever the error does).
      const double drive = integral_projector_.dot(b_) * error;
      hold = hold && (above ? drive > 0.0 : drive < 0.0);
      if (hold) x_next_ -= equilibrium_direction_ * integral_projector_.dot(x_next_ - x_);
    } else if (hold) {
      x_next_ = x_;  // pole at 1 not simple: hold the whole state
    }
  }
  x_.swap(x_next_);

  last_unsaturated_ = u_unsat;
  last_command_ = u;
  return u;
}

void ControllerExecutor::reset() {
  x_.setZero();
  x_next_.setZero();
  saturated_ = false;
  last_unsaturated_ = u0_;
  last_command_ = std::clamp(u0_, limits_.u_min, limits_.u_max);
}

bool ControllerExecutor::initialize_bumpless(double command_v) {
  if (!std::isfinite(command_v)) return false;
  const double target = std::clamp(command_v, limits_.u_min, limits_.u_max);
  const double delta = target - u0_;
  if (has_equilibrium_direction_) {
    x_ = delta * equilibrium_direction_;
  } else {
    x_ = delta * min_norm_direction_;
  }
  last_unsaturated_ = u0_ + c_.dot(x_);
  last_command_ = std::clamp(last_unsaturated_, limits_.u_min, limits_.u_max);
  saturated_ = false;
  return has_equilibrium_direction_ || delta == 0.0;
}

}  // namespace vvt::control
