#include "vvt/control/loop_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "vvt/error.hpp"
#include "vvt/loop/linear_plant.hpp"
#include "vvt/loop/loop_simulation.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvt/lti/interconnect.hpp"
#include "vvt/lti/simulate.hpp"
#include "vvt/numeric_constants.hpp"

namespace vvt::control {

namespace {

using Eigen::MatrixXd;

void check_pair(const lti::StateSpace& g, const lti::StateSpace& k) {
  lti::validate(g);
  lti::validate(k);
  if (!g.is_siso() || !k.is_siso())
    throw InvalidArgument("loop analysis needs a SISO plant and controller");
  if (g.is_discrete() != k.is_discrete() ||
      (g.is_discrete() && std::abs(g.ts - k.ts) > 1e-12 * g.ts)) {
    throw InvalidArgument(
        "loop analysis: plant and controller must both be continuous or share the sample period");
  }
}

double wrap_deg(double deg) {
  while (deg > 180.0) deg -= 360.0;
  while (deg <= -180.0) deg += 360.0;
  return deg;
}

}  // namespace

lti::StateSpace closed_loop_with_command(const lti::StateSpace& g, const lti::StateSpace& k) {
  check_pair(g, k);
  const Eigen::Index np = g.order(), nk = k.order();
  const double s = 1.0 + k.d(0, 0) * g.d(0, 0);
  if (std::abs(s) < 1e-12) throw NumericalError("closed loop is not well posed (1 + Dk Dg = 0)");
  // u = Fu x + Gu r, y = Fy x + Gy r with x = [xp; xk].
  MatrixXd fu(1, np + nk);
  fu << -k.d(0, 0) * g.c, k.c;
  fu /= s;
  const double gu = k.d(0, 0) / s;
  MatrixXd fy(1, np + nk);
  fy << g.c, MatrixXd::Zero(1, nk);
  fy += g.d(0, 0) * fu;
  const double gy = g.d(0, 0) * gu;
  lti::StateSpace cl;
  cl.ts = g.ts;
  cl.a = MatrixXd::Zero(np + nk, np + nk);
  cl.a.topLeftCorner(np, np) = g.a;
  cl.a.bottomRightCorner(nk, nk) = k.a;
  cl.a.topRows(np) += g.b * fu;
  cl.a.bottomRows(nk) -= k.b * fy;
  cl.b.resize(np + nk, 1);
  cl.b << g.b * gu, k.b * (1.0 - gy);
  cl.c.resize(2, np + nk);
  cl.c << fy, fu;
  cl.d.resize(2, 1);
  cl.d << gy, gu;
  return cl;
}

LoopAnalysis analyze_loop(const lti::StateSpace& g, const lti::StateSpace& k) {
  check_pair(g, k);
  LoopAnalysis out;
  const lti::StateSpace cl = closed_loop_with_command(g, k);
  out.closed_loop_poles =
      cl.a.rows() > 0 ? Eigen::VectorXcd(cl.a.eigenvalues()) : Eigen::VectorXcd();
  out.stable = true;
  for (const auto& p : out.closed_loop_poles) {
    if (g.is_discrete() ? !(std::abs(p) < 1.0) : !(p.real() < 0.0)) out.stable = false;
  }

  const lti::StateSpace loop = lti::series(k, g);  // L = G K
  auto l_of = [&](double w) { return lti::frequency_response_siso(loop, w); };
  const double w_lo = 1e-3;
  const double w_hi = g.is_discrete() ? 0.999 * std::numbers::pi / g.ts : 1e5;
  const int points = 3000;
  std::vector<double> w(points);
  std::vector<std::complex<double>> l(points);
  for (int i = 0; i < points; ++i) {
    w[static_cast<size_t>(i)] = w_lo * std::pow(w_hi / w_lo, static_cast<double>(i) / (points - 1));
    l[static_cast<size_t>(i)] = l_of(w[static_cast<size_t>(i)]);
  }
  // Refines a sign change of f between w0 and w1 by bisection on log w.
  auto refine = [&](double w0, double w1, auto f) {
    double f0 = f(l_of(w0));
    for (int it = 0; it < 60; ++it) {
      const double wm = std::sqrt(w0 * w1);
      const double fm = f(l_of(wm));
      if ((fm > 0) == (f0 > 0)) {
        w0 = wm, f0 = fm;
      } else {
        w1 = wm;
      }
    }
    return std::sqrt(w0 * w1);
  };
  double peak = 0.0;
  for (const auto& z : l) peak = std::max(peak, std::abs(z));
  if (!(peak > kNegligibleLoopGain)) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "the loop gain is numerically zero (max |L| = %.3g from %g to %.4g rad/s): no "
                  "crossover, no margins; the controller does not act on this plant",
                  peak, w_lo, w_hi);
    out.margins_absent_reason = text;
    return out;  // gain_margin_db stays infinite, like a loop without crossovers
  }
  auto mag_minus_one = [](std::complex<double> z) { return std::abs(z) - 1.0; };
  auto imag_part = [](std::complex<double> z) { return z.imag(); };
  for (size_t i = 1; i < w.size(); ++i) {
    if ((mag_minus_one(l[i - 1]) > 0) != (mag_minus_one(l[i]) > 0)) {
      const double wc = refine(w[i - 1], w[i], mag_minus_one);
      const double pm = wrap_deg(180.0 + std::arg(l_of(wc)) * 180.0 / std::numbers::pi);
      if (pm < out.phase_margin_deg) {
        out.phase_margin_deg = pm;
        out.gain_crossover_rad_s = wc;
        out.delay_margin_s = pm > 0 ? pm * std::numbers::pi / 180.0 / wc : 0.0;
      }
    }
    if ((l[i - 1].imag() > 0) != (l[i].imag() > 0)) {
      const double wp = refine(w[i - 1], w[i], imag_part);
      const std::complex<double> lp = l_of(wp);
      if (lp.real() >= 0.0 || std::abs(lp) == 0.0) continue;  // crossing of the positive real axis
      const double factor = 1.0 / std::abs(lp);
      if (factor > 1.0 && factor < out.gain_margin) {
        out.gain_margin = factor;
        out.phase_crossover_rad_s = wp;
      } else if (factor <= 1.0 && factor > out.lower_gain_margin) {
        out.lower_gain_margin = factor;
      }
    }
  }
  out.gain_margin_db = std::isfinite(out.gain_margin) ? 20.0 * std::log10(out.gain_margin) : kInf;
  return out;
}

StepSimulation simulate_linear_step(const lti::StateSpace& g, const lti::StateSpace& k, double step,
                                    double duration_s, double dt) {
  if (!(dt > 0.0) || !(duration_s > 0.0) || !std::isfinite(step)) {
    throw InvalidArgument("linear step: need dt > 0, duration > 0 and a finite step");
  }
  const lti::StateSpace cl = closed_loop_with_command(g, k);
  const int samples = static_cast<int>(std::floor(duration_s / dt + 1e-9)) + 1;
  const MatrixXd resp = lti::step_response(cl, dt, samples);
  StepSimulation s;
  s.t = Eigen::VectorXd::LinSpaced(samples, 0.0, dt * (samples - 1));
  s.r = Eigen::VectorXd::Constant(samples, step);
  s.y = step * resp.col(0);
  s.u = step * resp.col(1);
  s.y_measured = s.y;
  return s;
}

MultirateStability analyze_multirate_loop(const lti::StateSpace& g, const lti::StateSpace& k,
                                          int ratio) {
  check_pair(g, k);
  if (!g.is_discrete())
    throw InvalidArgument("multirate loop: plant and controller must be discrete");
  if (ratio < 1) {
    throw InvalidArgument("multirate loop: ratio must be >= 1, got " + std::to_string(ratio));
  }
  const Eigen::Index np = g.order(), nk = k.order(), n = np + nk + 2;
  const Eigen::Index ih = np + nk, iu = ih + 1;  // the held measurement, the applied command
  // One tick on the held measurement h (r = 0, so e = -h): u = Ck xk - Dk h,
  // xg+ = Ag xg + Bg u, xk+ = Ak xk - Bk h, h+ = h, u_prev+ = u.
  MatrixXd hold = MatrixXd::Zero(n, n);
  MatrixXd u_row = MatrixXd::Zero(1, n);
  u_row.block(0, np, 1, nk) = k.c;
  u_row(0, ih) = -k.d(0, 0);
  hold.topLeftCorner(np, np) = g.a;
  hold.topRows(np) += g.b * u_row;
  hold.block(np, np, nk, nk) = k.a;
  hold.block(np, ih, nk, 1) = -k.b;
  hold(ih, ih) = 1.0;
  hold.row(iu) = u_row;
  // The measurement instant: h = Cg xg + Dg u_prev, the rest unchanged.
  MatrixXd measure = MatrixXd::Identity(n, n);
  measure.row(ih).setZero();
  measure.block(ih, 0, 1, np) = g.c;
  measure(ih, iu) = g.d(0, 0);
  MatrixXd monodromy = measure;
  for (int i = 0; i < ratio; ++i) monodromy = (hold * monodromy).eval();
  if (!monodromy.allFinite()) throw NumericalError("multirate loop: transition is not finite");
  Eigen::EigenSolver<MatrixXd> eig(monodromy, false);
  if (eig.info() != Eigen::Success) {
    throw NumericalError("multirate loop: eigenvalues of the transition did not converge");
  }
  MultirateStability out;
  out.ratio = ratio;
  out.period_s = ratio * g.ts;
  out.eigenvalues = eig.eigenvalues();
  std::sort(out.eigenvalues.begin(), out.eigenvalues.end(),
            [](const std::complex<double>& a, const std::complex<double>& b) {
              return std::abs(a) > std::abs(b);
            });
  out.spectral_radius = out.eigenvalues.size() > 0 ? std::abs(out.eigenvalues(0)) : 0.0;
  out.stable = out.spectral_radius < 1.0;
  return out;
}

namespace {

// The bench's controller as a law of the loop engine: the executor on the held measurement.
class ExecutorLaw final : public loop::Law {
 public:
  explicit ExecutorLaw(ControllerExecutor& executor) : executor_(executor) {}
  double command(double reference, double held, long) override {
    return executor_.step(reference - held);
  }

 private:
  ControllerExecutor& executor_;
};

}  // namespace

StepSimulation simulate_sampled_step(const lti::StateSpace& plant, const lti::StateSpace& k,
                                     const Limits& limits, const SampledLoopOptions& o) {
  lti::validate(plant);
  if (!plant.is_siso()) throw InvalidArgument("sampled loop needs a SISO plant");
  if (o.ratio < 1)
    throw InvalidArgument("sampled loop: ratio must be >= 1, got " + std::to_string(o.ratio));
  if (!(o.quant_deg >= 0.0) || !(o.duration_s > 0.0) || !(o.t_step_s >= 0.0) ||
      !std::isfinite(o.step_deg) || !std::isfinite(o.y_offset_deg)) {
    throw InvalidArgument(
        "sampled loop: need quant >= 0, duration > 0, t_step >= 0 and finite step/offset");
  }
  ControllerExecutor exec(k, limits, o.u0, o.anti_windup);
  const double ts = k.ts;
  lti::StateSpace gd;
  if (plant.is_discrete()) {
    if (std::abs(plant.ts - ts) > 1e-12 * ts) {
      throw InvalidArgument("sampled loop: a discrete plant must have the controller period " +
                            std::to_string(ts) + " s, got " + std::to_string(plant.ts) + " s");
    }
    gd = plant;
  } else {
    gd = lti::c2d(plant, ts, lti::Discretization::zoh);
  }
  const int ticks = static_cast<int>(std::floor(o.duration_s / ts + 1e-9)) + 1;
  // Measured every `ratio` ticks, at the tick (before its command), quantised in absolute terms.
  std::vector<double> times;
  for (int i = 0; i < ticks; i += o.ratio) times.push_back(i * ts);
  const loop::Sensor sensor{o.quant_deg, o.y_offset_deg, 0.0, 1};
  loop::LinearPlant bench(gd, ts, times, sensor, o.u0, Eigen::VectorXd::Zero(gd.order()),
                          std::clamp(o.u0, limits.u_min, limits.u_max));
  ExecutorLaw law(exec);
  Eigen::VectorXd reference(ticks);
  for (int i = 0; i < ticks; ++i) reference(i) = i * ts + 1e-12 >= o.t_step_s ? o.step_deg : 0.0;
  loop::RunOptions run;
  run.period_s = ts;
  const loop::Trace trace = loop::run(bench, law, reference, run);
  StepSimulation s;
  s.t.resize(ticks);
  for (int i = 0; i < ticks; ++i) s.t(i) = i * ts;
  s.r = trace.r;
  s.y = trace.y;
  s.u = trace.u;
  s.y_measured = trace.held;
  return s;
}

}  // namespace vvt::control
