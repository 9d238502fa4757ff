#pragma once
// Output Covariance Constraint control (algorithms.md §5.4): minimise tr(R U) subject to
// Y_ii <= Ybar_i, by LQG designs with output weight Q = diag(q) and the multiplicative update
//   q_i <- q_i (Y_ii / Ybar_i)^alpha.
// A constraint whose q falls below q_min while satisfied is inactive (q_i = 0). With a single
// constraint, a bracketing solve of Y(q) = Ybar on log q (Y is monotone) is the fallback when the
// iteration does not converge, and an independent oracle.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "vvt/control/controller.hpp"
#include "vvt/control/lqg.hpp"
#include "vvt/error.hpp"

namespace vvt::control {

// How the weight update picks its exponent.
// (OccUpdate is declared in design_info.hpp.)
//  fixed:  q_i <- q_i (Y_ii / Ybar_i)^alpha every iteration (the paper's iteration).
//  secant: the first step uses alpha; later steps use the exponent -1 / s_i, with s_i the
//          secant slope d log Y_ii / d log q_i of the last two iterates (Newton on log Y = log
//          Ybar), limited to two decades per step. If a secant step makes the largest |log(Y/Ybar)|
//          grow, the rest of the run falls back to `fixed`. Converges in a handful of LQG solves
//          where alpha = 1 can need hundreds (weakly sensitive outputs).

struct OccOptions {
  double alpha = 1.0;  // update exponent (> 0)
  OccUpdate update = OccUpdate::secant;
  double tolerance = 1e-9;  // on |Y_ii / Ybar_i - 1| for active constraints
  int max_iterations = 300;
  double q_min = 1e-10;  // below this (and satisfied): inactive
  double q_max = 1e10;   // above this (and violated): infeasible
  bool bracketing_fallback = true;
  Eigen::VectorXd q0;  // initial weights; empty: q_i = 1 / Ybar_i
  // Asked before every LQG solve; true stops the design with vvt::Cancelled (a job's cancel).
  std::function<bool()> stop_requested;
};

struct OccResult {
  LqgDesign lqg;      // the final design
  Eigen::VectorXd q;  // final weights (0 for inactive constraints)
  std::vector<bool> active;
  std::vector<OccIteration> iterations;              // every LQG solve, in order
  DesignMethod method = DesignMethod::iteration;     // iteration | bracketing
  DesignVerdict verdict = DesignVerdict::converged;  // converged | inactive_constraint
};

// Ybar is below the achievable minimum for output `output`.
class OccInfeasible : public NumericalError {
 public:
  OccInfeasible(int output, double ybar, double smallest_achievable, const std::string& message)
      : NumericalError(message), output_(output), ybar_(ybar), smallest_(smallest_achievable) {}
  int output() const { return output_; }
  double ybar() const { return ybar_; }
  double smallest_achievable() const { return smallest_; }  // estimate of lim_{q->inf} Y_ii

 private:
  int output_;
  double ybar_, smallest_;
};

// weights.q is ignored (it is what OCC chooses). Throws OccInfeasible, NumericalError (LQG failure
// or no convergence), InvalidArgument (bad Ybar or options).
OccResult design_occ(const LqgPlant& plant, const LqgWeights& weights, const Eigen::VectorXd& ybar,
                     const OccOptions& options = {});

// Single constraint only: bracketing + safeguarded secant on log q. Same result type.
OccResult design_occ_bracketing(const LqgPlant& plant, const LqgWeights& weights, double ybar,
                                const OccOptions& options = {});

}  // namespace vvt::control
