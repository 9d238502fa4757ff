#include "vvt/ident/output_error_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "vvt/error.hpp"
#include "vvt/loop/proportional_loop.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvt::ident {

const char* to_string(OutputErrorStatus status) {
  switch (status) {
    case OutputErrorStatus::converged:
      return "converged";
    case OutputErrorStatus::max_iterations:
      return "max_iterations";
    case OutputErrorStatus::ill_conditioned:
      return "ill_conditioned";
    case OutputErrorStatus::unstable_start:
      return "unstable_start";
    case OutputErrorStatus::no_descent:
      return "no_descent";
    case OutputErrorStatus::insufficient_data:
      return "insufficient_data";
    case OutputErrorStatus::skipped:
      return "skipped";
  }
  return "unknown";
}

namespace {

constexpr double kDefaultCovarianceSeconds = 1.5;  // the Markov estimators' impulse length
constexpr double kRelativeDifferenceStep = 1e-7;
constexpr double kInitialDamping = 1e-3;
constexpr double kMaxDamping = 1e12;
constexpr double kDivergedStart = 1e3;  // start RMS error over the measured spread: diverged

// Monic A(s) = s^n + den(1) s^(n-1) + ... and B(s) (n coefficients, s^(n-1) first).
struct Polynomials {
  Eigen::VectorXd den;  // n + 1, den(0) = 1
  Eigen::VectorXd num;  // n
};

bool hurwitz(const Eigen::VectorXd& den) {
  const Eigen::Index n = den.size() - 1;
  if (n == 0) return true;
  for (Eigen::Index i = 1; i <= n; ++i) {
    if (!std::isfinite(den(i))) return false;
  }
  if (n == 1) return den(1) > 0.0;
  if (n == 2) return den(1) > 0.0 && den(2) > 0.0;
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(n, n);
  comp.row(0) = -den.tail(n).transpose();
  for (Eigen::Index i = 1; i < n; ++i) comp(i, i - 1) = 1.0;
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(comp, false).eigenvalues();
  return ev.real().maxCoeff() < 0.0;
}

lti::StateSpace realize(const Polynomials& p) {
  const Eigen::Index n = p.num.size();
  lti::StateSpace s;
  s.a = Eigen::MatrixXd::Zero(n, n);
  s.a.row(0) = -p.den.tail(n).transpose();
  for (Eigen::Index i = 1; i < n; ++i) s.a(i, i - 1) = 1.0;
  s.b = Eigen::MatrixXd::Zero(n, 1);
  s.b(0, 0) = 1.0;
  s.c = p.num.transpose();
  s.d = Eigen::MatrixXd::Zero(1, 1);
  return s;
}

// The cost's pieces, for one record: the loop, the excitation, the rows in the cost and the
// noise model's whitening filter.
class OutputErrorProblem {
 public:
  OutputErrorProblem(const MultirateRecord& record, double kp, const OutputErrorOptions& o, int n)
      : loop_(record.y_time, record.input_period_s, record.r.size()), kp_(kp), n_(n) {
    excitation_ = record.r.array() - o.reference_nominal;
    const auto& slots = loop_.slots();
    for (std::size_t j = 0; j < slots.size(); ++j) {
      if (slots[j].tick >= o.first_tick) rows_.push_back(static_cast<Eigen::Index>(j));
    }
    measured_.resize(static_cast<Eigen::Index>(rows_.size()));
    for (std::size_t i = 0; i < rows_.size(); ++i)
      measured_(static_cast<Eigen::Index>(i)) = record.y(rows_[i]);
    whitening_ = Eigen::VectorXd::Ones(1);
  }

  Eigen::Index samples() const { return measured_.size(); }
  int evaluations() const { return evaluations_; }
  int parameters() const { return 2 * n_ + 1; }

  Polynomials physical(const Eigen::VectorXd& theta, double ws) const {
    Polynomials p;
    p.den.resize(n_ + 1);
    p.num.resize(n_);
    p.den(0) = 1.0;
    for (int i = 0; i < n_; ++i) {
      // theta(i) is a~ of s^(n-1-i): a = a~ w_s^(i+1); likewise b.
      const double w = std::pow(ws, i + 1);
      p.den(i + 1) = theta(i) * w;
      p.num(i) = theta(n_ + i) * w;
    }
    return p;
  }

  // Output error y - y_op - loop output over the rows; false if the plant is not stable.
  bool output_error(const Eigen::VectorXd& theta, double ws, Eigen::VectorXd& e) {
    const Polynomials p = physical(theta, ws);
    if (!hurwitz(p.den)) return false;
    ++evaluations_;
    loop_.simulate(realize(p), kp_, excitation_, sim_);
    e.resize(samples());
    const double offset = theta(2 * n_);
    for (Eigen::Index i = 0; i < e.size(); ++i)
      e(i) = measured_(i) - offset - sim_(rows_[static_cast<std::size_t>(i)]);
    return e.allFinite();
  }

  // The criterion's residual: the output error through the whitening filter A(q) of the noise
  // model (the identity before one is set).
  bool residual(const Eigen::VectorXd& theta, double ws, Eigen::VectorXd& eps) {
    if (!output_error(theta, ws, raw_)) return false;
    whiten(raw_, eps);
    return eps.allFinite();
  }

  void whiten(const Eigen::VectorXd& e, Eigen::VectorXd& out) const {
    const Eigen::Index na = whitening_.size() - 1;
    out.resize(e.size());
    for (Eigen::Index j = 0; j < e.size(); ++j) {
      double v = e(j);
      for (Eigen::Index i = 1; i <= std::min(na, j); ++i) v += whitening_(i) * e(j - i);
      out(j) = v;
    }
  }

  // AR(order) noise model of the output error by Yule-Walker (Levinson-Durbin: the filter is
  // minimum phase): e(j) + a_1 e(j-1) + ... = white. Its inverse whitens the criterion, which
  // keeps the fit consistent (r is independent of the noise, whatever the fixed filter) and makes
  // it efficient: the loop feeds the measurement noise back, so the output error is coloured.
  void set_noise_model(const Eigen::VectorXd& e, int order) {
    const Eigen::Index ns = e.size();
    order = static_cast<int>(std::min<Eigen::Index>(order, ns / 4));
    Eigen::VectorXd gamma(order + 1);
    const double mean = e.mean();
    const Eigen::VectorXd c = e.array() - mean;
    for (int l = 0; l <= order; ++l)
      gamma(l) = c.head(ns - l).dot(c.tail(ns - l)) / static_cast<double>(ns);
    Eigen::VectorXd a = Eigen::VectorXd::Zero(order + 1);
    a(0) = 1.0;
    double err = gamma(0);
    for (int k = 1; k <= order && err > 0.0; ++k) {
      double acc = gamma(k);
      for (int i = 1; i < k; ++i) acc += a(i) * gamma(k - i);
      const double reflection = -acc / err;
      const Eigen::VectorXd prev = a;
      for (int i = 1; i < k; ++i) a(i) = prev(i) + reflection * prev(k - i);
      a(k) = reflection;
      err *= 1.0 - reflection * reflection;
    }
    whitening_ = a.allFinite() ? a : Eigen::VectorXd::Ones(1);
  }
  int noise_model_order() const { return static_cast<int>(whitening_.size() - 1); }

 private:
  loop::ProportionalLoop loop_;
  double kp_;
  int n_;
  Eigen::VectorXd excitation_, measured_, sim_, raw_, whitening_;
  std::vector<Eigen::Index> rows_;
  int evaluations_ = 0;
};

double mean_square(const Eigen::VectorXd& e) {
  return e.squaredNorm() / static_cast<double>(e.size());
}

// Two-sided standard normal quantile: z with P(|Z| <= z) = level (bisection on erfc).
double normal_quantile_two_sided(double level) {
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (std::erfc(mid / std::sqrt(2.0)) > 1.0 - level) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

// Jacobian of the criterion's residual `e` at theta: forward differences for the plant (backward
// at the stability edge), -A(1)-filtered ones for y_op. False if neither side is finite.
bool residual_jacobian(OutputErrorProblem& problem, const Eigen::VectorXd& theta, double ws,
                       const Eigen::VectorXd& e, Eigen::MatrixXd& jac) {
  const int n2 = problem.parameters() - 1;
  jac.resize(e.size(), n2 + 1);
  Eigen::VectorXd et;
  for (int i = 0; i < n2; ++i) {
    Eigen::VectorXd tp = theta;
    const double h = kRelativeDifferenceStep * (std::abs(theta(i)) + 1.0);
    tp(i) += h;
    if (problem.residual(tp, ws, et)) {
      jac.col(i) = (et - e) / h;
      continue;
    }
    tp(i) = theta(i) - h;
    if (!problem.residual(tp, ws, et)) return false;
    jac.col(i) = (e - et) / h;
  }
  Eigen::VectorXd ones = -Eigen::VectorXd::Ones(e.size()), filtered;
  problem.whiten(ones, filtered);
  jac.col(n2) = filtered;
  return true;
}

// Levenberg-Marquardt on the problem's current criterion from theta (updated). Sets status and
// reason on failure; returns the accepted steps.
int levenberg_marquardt(OutputErrorProblem& problem, Eigen::VectorXd& theta, double ws,
                        const OutputErrorOptions& o, OutputErrorFit& fit) {
  const int np = problem.parameters();
  Eigen::VectorXd e, et;
  if (!problem.residual(theta, ws, e)) {
    fit.status = OutputErrorStatus::unstable_start;
    fit.reason = "the start model's loop simulation is not finite";
    return 0;
  }
  double cost = mean_square(e);
  Eigen::MatrixXd jac;
  Eigen::VectorXd scale(np);
  double damping = kInitialDamping;
  int accepted = 0;
  fit.status = OutputErrorStatus::max_iterations;
  fit.reason = "not converged after " + std::to_string(o.max_iterations) + " iterations";
  for (int it = 0; it < o.max_iterations; ++it) {
    if (!residual_jacobian(problem, theta, ws, e, jac)) {
      fit.status = OutputErrorStatus::ill_conditioned;
      fit.reason = "the loop is not finite next to the current plant";
      return accepted;
    }
    for (int i = 0; i < np; ++i) scale(i) = std::max(jac.col(i).norm(), 1e-300);
    const Eigen::MatrixXd js = jac * scale.cwiseInverse().asDiagonal();
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(js);
    const Eigen::MatrixXd r = qr.matrixQR().topRows(np).triangularView<Eigen::Upper>();
    const Eigen::VectorXd qte = (qr.householderQ().transpose() * e).head(np);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(r);
    const double smax = svd.singularValues()(0), smin = svd.singularValues()(np - 1);
    fit.jacobian_condition = smin > 0.0 ? smax / smin : std::numeric_limits<double>::infinity();
    if (!(fit.jacobian_condition <= o.max_condition)) {
      fit.status = OutputErrorStatus::ill_conditioned;
      fit.reason = "the column-scaled Jacobian's condition estimate " +
                   std::to_string(fit.jacobian_condition) + " exceeds " +
                   std::to_string(o.max_condition) + ": the data do not determine the " +
                   std::to_string(np) + " parameters (order too high?)";
      return accepted;
    }
    // Damped steps: min || [R; sqrt(lambda) I] d + [Q'e; 0] || by QR of the small stacked system.
    bool stepped = false;
    while (damping <= kMaxDamping) {
      Eigen::MatrixXd stacked(2 * np, np);
      stacked.topRows(np) = r;
      stacked.bottomRows(np) = std::sqrt(damping) * Eigen::MatrixXd::Identity(np, np);
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * np);
      rhs.head(np) = -qte;
      const Eigen::VectorXd ds = stacked.householderQr().solve(rhs);
      const Eigen::VectorXd trial = theta + ds.cwiseQuotient(scale);
      if (problem.residual(trial, ws, et)) {
        const double c = mean_square(et);
        if (c < cost) {
          const double decrease = (cost - c) / cost;
          const double rel_step = ds.norm() / std::max(theta.cwiseProduct(scale).norm(), 1e-300);
          const bool gauss_newton = damping < 1.0;
          theta = trial;
          e = et;
          cost = c;
          ++accepted;
          damping = std::max(damping * 0.1, 1e-12);
          stepped = true;
          // A small decrease means convergence only for a nearly Gauss-Newton step.
          if ((decrease < o.cost_tolerance && gauss_newton) || rel_step < o.step_tolerance) {
            fit.status = OutputErrorStatus::converged;
            fit.reason.clear();
            return accepted;
          }
          break;
        }
      }
      damping *= 10.0;
    }
    if (!stepped) {
      // No damped step lowers the cost: at a minimum if the gradient is negligible.
      const double gradient = (js.transpose() * e).cwiseAbs().maxCoeff();
      if (gradient <= 1e-6 * std::max(e.norm(), 1e-300) * std::sqrt(static_cast<double>(np))) {
        fit.status = OutputErrorStatus::converged;
        fit.reason.clear();
      } else {
        fit.status = OutputErrorStatus::no_descent;
        fit.reason = "no damped step lowered the cost (gradient " + std::to_string(gradient) + ")";
      }
      return accepted;
    }
  }
  return accepted;
}

}  // namespace

OutputErrorFit refine_output_error(const lti::StateSpace& start, const MultirateRecord& record,
                                   double kp, const OutputErrorOptions& o) {
  validate(record);
  lti::validate(start);
  if (start.is_discrete() || !start.is_siso())
    throw InvalidArgument("output-error refinement: the start plant must be continuous and SISO");
  if (start.order() < 1)
    throw InvalidArgument("output-error refinement: the start plant has no dynamics");
  if (!(std::isfinite(kp) && kp != 0.0))
    throw InvalidArgument("output-error refinement: kp must be a finite nonzero gain");
  if (o.max_iterations < 1 || !(o.cost_tolerance > 0.0) || !(o.step_tolerance > 0.0) ||
      !(o.max_condition > 1.0) || !std::isfinite(o.reference_nominal) || o.first_tick < 0 ||
      o.covariance_lags < 0 || o.noise_model_order < 0)
    throw InvalidArgument("output-error refinement: bad options");

  OutputErrorFit fit;
  const int n = static_cast<int>(start.order());
  fit.order = n;
  const lti::TransferFunction tf = lti::normalized(lti::to_transfer_function(start));
  Polynomials p0;
  p0.den = tf.den;
  p0.num = Eigen::VectorXd::Zero(n);
  {
    const Eigen::Index m = std::min<Eigen::Index>(tf.num.size(), n);
    p0.num.tail(m) = tf.num.tail(m);  // the s^n coefficient (the direct term) is dropped
  }
  fit.plant = lti::TransferFunction{p0.num, p0.den, 0.0};
  if (p0.den.size() != n + 1 || !hurwitz(p0.den)) {
    fit.status = OutputErrorStatus::unstable_start;
    fit.reason = "the start model is not a stable continuous plant of order " + std::to_string(n);
    return fit;
  }
  const double ws = std::pow(std::abs(p0.den(n)), 1.0 / n);
  fit.frequency_scale = ws;
  const int np = 2 * n + 1;
  Eigen::VectorXd theta(np);
  for (int i = 0; i < n; ++i) {
    const double w = std::pow(ws, i + 1);
    theta(i) = p0.den(i + 1) / w;
    theta(n + i) = p0.num(i) / w;
  }
  theta(2 * n) = 0.0;

  OutputErrorProblem problem(record, kp, o, n);
  fit.samples = static_cast<int>(problem.samples());
  if (problem.samples() < 3 * np + 4 * o.noise_model_order) {
    fit.status = OutputErrorStatus::insufficient_data;
    fit.reason = std::to_string(problem.samples()) + " measurements after the transient for " +
                 std::to_string(np) + " parameters and a noise model of order " +
                 std::to_string(o.noise_model_order);
    return fit;
  }
  Eigen::VectorXd e;
  if (!problem.output_error(theta, ws, e)) {
    fit.status = OutputErrorStatus::unstable_start;
    fit.reason = "the start model's loop simulation is not finite";
    return fit;
  }
  theta(2 * n) = e.mean();  // the operating point that best fits the start
  {
    // A start whose bench loop diverges (the cover's model unstable in the multirate loop the
    // experiment ran stably) is no start: nothing to descend from.
    const double spread = std::sqrt((record.y.array() - record.y.mean()).square().mean());
    const double rms = std::sqrt((e.array() - e.mean()).square().mean());
    if (!(rms < kDivergedStart * (spread + 1.0))) {
      fit.status = OutputErrorStatus::unstable_start;
      fit.reason = "the start model's bench loop diverges (output error RMS " +
                   std::to_string(rms) + " deg against a measured spread of " +
                   std::to_string(spread) + " deg)";
      fit.evaluations = problem.evaluations();
      return fit;
    }
  }
  const Eigen::VectorXd theta_start = theta;

  // Output error first, then (noise_model_passes times) the noise model of its residual and the
  // fit again through its whitening filter.
  int accepted = levenberg_marquardt(problem, theta, ws, o, fit);
  for (int pass = 0; pass < o.noise_model_passes && o.noise_model_order > 0 && fit.converged();
       ++pass) {
    problem.output_error(theta, ws, e);
    problem.set_noise_model(e, o.noise_model_order);
    accepted += levenberg_marquardt(problem, theta, ws, o, fit);
  }
  fit.noise_model_order = problem.noise_model_order();
  fit.iterations = accepted;
  // Costs in the final criterion (whitened with the final noise model), at the start and the end.
  Eigen::VectorXd eps;
  if (problem.residual(theta_start, ws, eps)) fit.initial_cost = mean_square(eps);
  const bool finite_end = problem.residual(theta, ws, eps);
  fit.final_cost = finite_end ? mean_square(eps) : fit.initial_cost;
  problem.output_error(theta, ws, e);
  fit.output_rms = std::sqrt(mean_square(e));
  fit.evaluations = problem.evaluations();
  if (!fit.converged()) return fit;
  if (!finite_end) {
    fit.status = OutputErrorStatus::ill_conditioned;
    fit.reason = "the fitted plant's loop is not finite";
    return fit;
  }

  const Polynomials p = problem.physical(theta, ws);
  fit.plant = lti::TransferFunction{p.num, p.den, 0.0};
  fit.output_offset = theta(2 * n);
  fit.parameters.resize(np);
  fit.parameter_names.clear();
  Eigen::VectorXd to_physical(np);
  for (int i = 0; i < n; ++i) {
    fit.parameters(i) = p.den(i + 1);
    fit.parameters(n + i) = p.num(i);
    to_physical(i) = to_physical(n + i) = std::pow(ws, i + 1);
    fit.parameter_names.push_back("a" + std::to_string(n - 1 - i));
  }
  for (int i = 0; i < n; ++i) fit.parameter_names.push_back("b" + std::to_string(n - 1 - i));
  fit.parameters(2 * n) = fit.output_offset;
  to_physical(2 * n) = 1.0;
  fit.parameter_names.push_back("y_op");

  // Covariance at the solution: sandwich (J'J)^-1 J' Phi J (J'J)^-1 of the whitened criterion, Phi
  // the autocovariance of its residual with a Bartlett taper (what whitening left is allowed for,
  // not assumed away).
  Eigen::MatrixXd jac;
  if (!residual_jacobian(problem, theta, ws, eps, jac)) {
    fit.status = OutputErrorStatus::ill_conditioned;
    fit.reason = "the loop is not finite next to the fitted plant";
    return fit;
  }
  fit.evaluations = problem.evaluations();
  const Eigen::Index ns = eps.size();
  int lags = o.covariance_lags;
  if (lags == 0) {
    const double span = record.y_time(record.y_time.size() - 1) - record.y_time(0);
    const double slow = span / static_cast<double>(std::max<Eigen::Index>(record.y.size() - 1, 1));
    lags = static_cast<int>(std::lround(kDefaultCovarianceSeconds / slow));
  }
  lags = std::clamp(lags, 0, static_cast<int>(ns / 4));
  Eigen::MatrixXd middle = Eigen::MatrixXd::Zero(np, np);
  for (int l = 0; l <= lags; ++l) {
    const Eigen::Index len = ns - l;
    const double gamma = eps.head(len).dot(eps.tail(len)) / static_cast<double>(ns);
    const double weight = 1.0 - static_cast<double>(l) / (lags + 1.0);
    const Eigen::MatrixXd cross = jac.topRows(len).transpose() * jac.bottomRows(len);
    if (l == 0) {
      middle += gamma * cross;
    } else {
      middle += weight * gamma * (cross + cross.transpose());
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> jsvd(jac, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sv = jsvd.singularValues();
  if (!(sv(np - 1) > 0.0) || !(sv(0) / sv(np - 1) < 1e14)) {
    fit.status = OutputErrorStatus::ill_conditioned;
    fit.reason = "the Jacobian at the fit is singular";
    return fit;
  }
  const Eigen::MatrixXd jtj_inv = jsvd.matrixV() *
                                  sv.array().square().inverse().matrix().asDiagonal() *
                                  jsvd.matrixV().transpose();
  const Eigen::MatrixXd cov =
      to_physical.asDiagonal() * (jtj_inv * middle * jtj_inv) * to_physical.asDiagonal();
  fit.covariance = 0.5 * (cov + cov.transpose());  // exactly symmetric
  return fit;
}

FrequencyBand frequency_response_band(const OutputErrorFit& fit, const std::vector<double>& f_hz,
                                      double level) {
  if (!fit.converged() || fit.covariance.rows() != 2 * fit.order + 1)
    throw InvalidArgument("frequency band: the fit did not converge");
  if (!(level > 0.0 && level < 1.0)) throw InvalidArgument("frequency band: level in (0, 1)");
  const double z = normal_quantile_two_sided(level);
  const int n = fit.order;
  const Eigen::MatrixXd cov = fit.covariance.topLeftCorner(2 * n, 2 * n);
  FrequencyBand band;
  band.f_hz = f_hz;
  double previous = 0.0;
  for (std::size_t k = 0; k < f_hz.size(); ++k) {
    const std::complex<double> s(0.0, 2.0 * std::numbers::pi * f_hz[k]);
    std::complex<double> a = 1.0, b = 0.0;
    for (int i = 1; i <= n; ++i) a = a * s + fit.plant.den(i);
    for (int i = 0; i < n; ++i) b = b * s + fit.plant.num(i);
    // d ln G / d a_{n-1-i} = -s^(n-1-i) / A, d ln G / d b_{n-1-i} = s^(n-1-i) / B.
    Eigen::VectorXcd grad(2 * n);
    for (int i = 0; i < n; ++i) {
      const std::complex<double> power = std::pow(s, n - 1 - i);
      grad(i) = -power / a;
      grad(n + i) = power / b;
    }
    const double var_mag = grad.real().dot(cov * grad.real());
    const double var_arg = grad.imag().dot(cov * grad.imag());
    const std::complex<double> g = b / a;
    const double mag = std::abs(g);
    double phase = std::arg(g) * 180.0 / std::numbers::pi;
    if (k > 0) phase += 360.0 * std::round((previous - phase) / 360.0);  // unwrapped
    previous = phase;
    const double sm = std::sqrt(std::max(var_mag, 0.0)), sa = std::sqrt(std::max(var_arg, 0.0));
    band.mag.push_back(mag);
    band.mag_lo.push_back(mag * std::exp(-z * sm));
    band.mag_hi.push_back(mag * std::exp(z * sm));
    band.phase_deg.push_back(phase);
    band.phase_lo_deg.push_back(phase - z * sa * 180.0 / std::numbers::pi);
    band.phase_hi_deg.push_back(phase + z * sa * 180.0 / std::numbers::pi);
  }
  return band;
}

}  // namespace vvt::ident
