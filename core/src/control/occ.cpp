#include "vvt/control/occ.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

namespace vvt::control {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

void check_inputs(const LqgPlant& plant, const VectorXd& ybar, const OccOptions& o) {
  validate(plant);
  if (ybar.size() != plant.cy.rows()) {
    throw InvalidArgument("OCC: need one variance bound per performance output (" +
                          std::to_string(plant.cy.rows()) + "), got " +
                          std::to_string(ybar.size()));
  }
  for (Eigen::Index i = 0; i < ybar.size(); ++i) {
    if (!std::isfinite(ybar(i)) || !(ybar(i) > 0.0)) {
      throw InvalidArgument("OCC: the variance bound Ybar must be positive and finite, got " +
                            fmt(ybar(i)));
    }
  }
  if (!std::isfinite(o.alpha) || !(o.alpha > 0.0))
    throw InvalidArgument("OCC: alpha must be positive, got " + fmt(o.alpha));
  if (!(o.tolerance > 0.0) || !(o.q_min > 0.0) || !(o.q_max > o.q_min) || o.max_iterations < 1) {
    throw InvalidArgument("OCC: tolerance, q_min < q_max and max_iterations must be positive");
  }
  if (o.q0.size() > 0 &&
      (o.q0.size() != ybar.size() || !(o.q0.array() > 0.0).all() || !o.q0.allFinite())) {
    throw InvalidArgument("OCC: q0 must hold one positive weight per output");
  }
}

// One LQG design per weight vector. The filter does not depend on q: it is solved once; the control
// Riccati equation is warm-started from the previous successful design's gain (falling back to the
// cold solver inside linalg when that gain does not work).
struct Evaluator {
  const LqgPlant& plant;
  LqgWeights weights;
  std::vector<OccIteration>* log;
  std::optional<LqgFilter> filter;
  MatrixXd last_gain;
  const std::function<bool()>& stop_requested;

  LqgDesign operator()(const VectorXd& q) {
    if (stop_requested && stop_requested()) {
      throw Cancelled("OCC design stopped on request after " + std::to_string(log->size()) +
                      " LQG designs");
    }
    weights.q = q.asDiagonal();
    if (!filter) {
      try {
        filter = design_lqg_filter(plant, weights);
      } catch (const std::exception&) {
        // Report failures exactly as a full design does (control reason first).
        LqgDesign d = design_lqg(plant, weights);
        log->push_back({q, d.y, d.u});
        return d;
      }
    }
    LqgDesign d = design_lqg(plant, weights, *filter, last_gain);
    last_gain = -d.g;
    log->push_back({q, d.y, d.u});
    return d;
  }
};

// Estimate of lim_{q_i -> inf} Y_ii, for the infeasibility report: raise q_i by decades until Y_ii
// stops changing (or the design breaks down numerically).
double smallest_achievable(Evaluator& eval, VectorXd q, int i, double y_last) {
  double best = y_last;
  for (int k = 0; k < 8; ++k) {
    q(i) *= 10.0;
    try {
      const double y = eval(q).y(i, i);
      const bool settled = std::abs(y - best) <= 1e-4 * best;
      best = std::min(best, y);
      if (settled) break;
    } catch (const NumericalError&) {
      break;
    }
  }
  return best;
}

[[noreturn]] void throw_infeasible(int i, double ybar, double ymin) {
  throw OccInfeasible(i, ybar, ymin,
                      "OCC infeasible: Ybar = " + fmt(ybar) + " for output " + std::to_string(i) +
                          " is below the smallest achievable variance (about " + fmt(ymin) +
                          ", the cheap-control limit); raise Ybar above it");
}

bool satisfied(const MatrixXd& y, const VectorXd& ybar, const std::vector<bool>& active,
               double tol) {
  for (Eigen::Index i = 0; i < ybar.size(); ++i) {
    const double ratio = y(i, i) / ybar(i);
    if (active[static_cast<size_t>(i)] ? std::abs(ratio - 1.0) > tol : ratio > 1.0 + tol)
      return false;
  }
  return true;
}

}  // namespace

OccResult design_occ(const LqgPlant& plant, const LqgWeights& weights, const VectorXd& ybar,
                     const OccOptions& o) {
  check_inputs(plant, ybar, o);
  const Eigen::Index ny = ybar.size();
  OccResult out;
  out.method = DesignMethod::iteration;
  Evaluator eval{plant, weights, &out.iterations, std::nullopt, MatrixXd(), o.stop_requested};
  VectorXd q = o.q0.size() > 0 ? o.q0 : VectorXd(ybar.cwiseInverse());
  out.active.assign(static_cast<size_t>(ny), true);
  LqgDesign d;
  // Secant state: log q and log(Y / Ybar) of the previous iterate, per output.
  bool secant = o.update == OccUpdate::secant;
  VectorXd prev_log_q, prev_log_ratio;
  double prev_worst = std::numeric_limits<double>::infinity();
  for (int it = 0; it < o.max_iterations; ++it) {
    try {
      d = eval(q);
    } catch (const NumericalError&) {
      // A zero weight on an inactive output can make the design singular (e.g. an integrator that
      // is then unobservable): keep a tiny weight instead.
      bool changed = false;
      for (Eigen::Index i = 0; i < ny; ++i) {
        if (q(i) == 0.0) q(i) = o.q_min, changed = true;
      }
      if (!changed) throw;
      d = eval(q);
    }
    if (satisfied(d.y, ybar, out.active, o.tolerance)) {
      out.lqg = d;
      out.q = q;
      out.verdict = std::all_of(out.active.begin(), out.active.end(), [](bool a) { return a; })
                        ? DesignVerdict::converged
                        : DesignVerdict::inactive_constraint;
      return out;
    }
    VectorXd log_q(ny), log_ratio(ny);
    double worst = 0.0;
    for (Eigen::Index i = 0; i < ny; ++i) {
      log_q(i) = q(i) > 0.0 ? std::log(q(i)) : -std::numeric_limits<double>::infinity();
      log_ratio(i) = std::log(d.y(i, i) / ybar(i));
      if (out.active[static_cast<size_t>(i)]) worst = std::max(worst, std::abs(log_ratio(i)));
    }
    if (secant && worst > prev_worst) secant = false;  // the secant step made things worse
    for (Eigen::Index i = 0; i < ny; ++i) {
      const double ratio = d.y(i, i) / ybar(i);
      if (!out.active[static_cast<size_t>(i)]) {
        if (ratio > 1.0 + o.tolerance)
          out.active[static_cast<size_t>(i)] = true, q(i) = o.q_min;  // revived
        continue;
      }
      if (secant && prev_log_q.size() == ny && std::isfinite(prev_log_q(i)) &&
          std::abs(log_q(i) - prev_log_q(i)) > 1e-14) {
        const double slope = (log_ratio(i) - prev_log_ratio(i)) / (log_q(i) - prev_log_q(i));
        if (std::isfinite(slope) && slope < 0.0) {
          constexpr double kMaxLogStep = 4.605170185988091;  // log(100): two decades
          q(i) *= std::exp(std::clamp(-log_ratio(i) / slope, -kMaxLogStep, kMaxLogStep));
        } else {
          q(i) *= std::pow(ratio, o.alpha);
        }
      } else {
        q(i) *= std::pow(ratio, o.alpha);
      }
      if (q(i) < o.q_min && ratio < 1.0) {
        out.active[static_cast<size_t>(i)] = false;
        q(i) = 0.0;
      } else if (q(i) > o.q_max && ratio > 1.0) {
        throw_infeasible(static_cast<int>(i), ybar(i),
                         smallest_achievable(eval, q, static_cast<int>(i), d.y(i, i)));
      }
    }
    prev_log_q = log_q;
    prev_log_ratio = log_ratio;
    prev_worst = worst;
  }
  if (ny == 1 && o.bracketing_fallback) {
    OccResult b = design_occ_bracketing(plant, weights, ybar(0), o);
    out.iterations.insert(out.iterations.end(), b.iterations.begin(), b.iterations.end());
    b.iterations = std::move(out.iterations);
    return b;
  }
  throw NumericalError("OCC: the weight iteration did not converge in " +
                       std::to_string(o.max_iterations) + " iterations (try a smaller alpha)");
}

OccResult design_occ_bracketing(const LqgPlant& plant, const LqgWeights& weights, double ybar,
                                const OccOptions& o) {
  const VectorXd ybar_v = VectorXd::Constant(1, ybar);
  check_inputs(plant, ybar_v, o);
  OccResult out;
  out.method = DesignMethod::bracketing;
  out.active = {true};
  Evaluator eval{plant, weights, &out.iterations, std::nullopt, MatrixXd(), o.stop_requested};
  auto f_of = [&](double log_q, LqgDesign& d) {
    d = eval(VectorXd::Constant(1, std::exp(log_q)));
    return std::log(d.y(0, 0) / ybar);
  };
  auto finish = [&](const LqgDesign& d, double q) {
    out.lqg = d;
    out.q = VectorXd::Constant(1, q);
    out.verdict = DesignVerdict::converged;
    return out;
  };
  const double tol = std::log1p(o.tolerance);
  double lo = std::log(o.q0.size() > 0 ? o.q0(0) : 1.0 / ybar), hi = lo;
  LqgDesign d_lo, d_hi;
  double f_lo = f_of(lo, d_lo), f_hi = f_lo;
  d_hi = d_lo;
  if (std::abs(f_lo) <= tol) return finish(d_lo, std::exp(lo));
  if (f_lo > 0.0) {  // Y too large: raise q until Y <= Ybar
    while (f_hi > 0.0) {
      lo = hi, f_lo = f_hi, d_lo = d_hi;
      hi += std::log(10.0);
      bool failed = false;
      if (hi > std::log(o.q_max)) {
        failed = true;
      } else {
        try {
          f_hi = f_of(hi, d_hi);
        } catch (const NumericalError&) {
          failed = true;
        }
      }
      if (failed)
        throw_infeasible(
            0, ybar,
            std::min(d_lo.y(0, 0), smallest_achievable(eval, VectorXd::Constant(1, std::exp(lo)), 0,
                                                       d_lo.y(0, 0))));
    }
  } else {  // Y below Ybar: lower q until Y >= Ybar, or the constraint is inactive
    while (f_lo < 0.0) {
      hi = lo, f_hi = f_lo, d_hi = d_lo;
      lo -= std::log(10.0);
      if (lo < std::log(o.q_min)) {
        out.active = {false};
        try {
          LqgDesign d0 = eval(VectorXd::Zero(1));
          if (d0.y(0, 0) <= ybar * (1.0 + o.tolerance)) {
            out.lqg = d0;
            out.q = VectorXd::Zero(1);
            out.verdict = DesignVerdict::inactive_constraint;
            return out;
          }
        } catch (const NumericalError&) {
        }
        out.lqg = d_hi;
        out.q = VectorXd::Constant(1, std::exp(hi));
        out.verdict = DesignVerdict::inactive_constraint;
        return out;
      }
      f_lo = f_of(lo, d_lo);
    }
  }
  // Illinois regula falsi on f(log q) = log(Y / Ybar), decreasing in log q: f(lo) > 0 > f(hi).
  int side = 0;
  for (int it = 0; it < 200; ++it) {
    const double x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    LqgDesign d;
    const double fx = f_of(x, d);
    if (std::abs(fx) <= tol) return finish(d, std::exp(x));
    if (fx > 0.0) {
      lo = x, f_lo = fx;
      if (side == 1) f_hi *= 0.5;
      side = 1;
    } else {
      hi = x, f_hi = fx;
      if (side == -1) f_lo *= 0.5;
      side = -1;
    }
  }
  throw NumericalError("OCC bracketing did not converge");
}

}  // namespace vvt::control
