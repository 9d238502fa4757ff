#include "vvt/ident/markov_estimation.hpp"

#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <string>

#include "vvt/error.hpp"
#include "vvt/linalg/hankel_products.hpp"

namespace vvt::ident {

OutputInstants place_on_grid(const Eigen::VectorXd& y_time, const Eigen::VectorXd& y, double T) {
  if (y_time.size() != y.size()) throw InvalidArgument("place_on_grid: y and y_time sizes differ");
  if (!(T > 0.0)) throw InvalidArgument("place_on_grid: period must be positive");
  OutputInstants out;
  out.tick.resize(y.size());
  out.frac.resize(y.size());
  out.y = y;
  for (Eigen::Index j = 0; j < y.size(); ++j) {
    const double ticks = y_time(j) / T;
    double k = std::floor(ticks + 1e-9);
    double frac = ticks - k;
    if (frac < 1e-9) frac = 0.0;
    out.tick(j) = static_cast<int>(k);
    out.frac(j) = frac;
  }
  return out;
}

bool uniform_on_grid(const OutputInstants& instants, int* stride) {
  const Eigen::Index n = instants.tick.size();
  if (n < 2 || (instants.frac.array() != 0.0).any()) return false;
  const int step = instants.tick(1) - instants.tick(0);
  for (Eigen::Index j = 2; j < n; ++j) {
    if (instants.tick(j) - instants.tick(j - 1) != step) return false;
  }
  if (stride) *stride = step;
  return step > 0;
}

namespace {

// e(i) of an anti-periodic sequence (e(i + m) = -e(i)) for any integer i.
double anti_periodic(const Eigen::VectorXd& e, long m, long i) {
  const long n = static_cast<long>(e.size());
  double sign = 1.0;
  while (i < 0) {
    i += m;
    sign = -sign;
  }
  while (i >= n) {
    i -= m;
    sign = -sign;
  }
  return sign * e(i);
}

}  // namespace

bool operating_point_cancels(int stride, long count, int m) {
  return m > 0 && stride > 0 && stride % 2 == 1 && std::gcd(stride, m) == 1 && count > 0 &&
         count % (2L * m) == 0;
}

ExactCorrelationFit exact_correlation_fit(const Eigen::VectorXd& excitation, int m,
                                          double amplitude, const Eigen::VectorXi& ticks,
                                          const Eigen::VectorXd& y, std::optional<double> y_op,
                                          int lags) {
  if (m < 3 || excitation.size() < m) {
    throw DataError("exact correlation: the excitation must hold at least one PRBS period");
  }
  if (!(amplitude > 0.0)) throw DataError("exact correlation: PRBS amplitude must be positive");
  if (lags < 1 || lags > m) throw InvalidArgument("exact correlation: lags must be in 1..m");
  const Eigen::Index count = ticks.size();
  if (count != y.size()) throw InvalidArgument("exact correlation: ticks and y sizes differ");
  if (count == 0 || count % m != 0) {
    throw DataError("exact correlation needs a whole number of m = " + std::to_string(m) +
                    " output samples, got " + std::to_string(count));
  }
  const int stride = count > 1 ? ticks(1) - ticks(0) : 1;
  for (Eigen::Index j = 1; j < count; ++j) {
    if (ticks(j) - ticks(j - 1) != stride || stride < 1) {
      throw DataError("exact correlation needs output instants with one constant tick stride");
    }
  }
  if (std::gcd(stride, m) != 1) {
    throw DataError("exact correlation needs gcd(N, m) = 1; N = " + std::to_string(stride) +
                    ", m = " + std::to_string(m) + " (use least squares)");
  }
  if (ticks(count - 1) >= excitation.size() || ticks(0) < 0) {
    throw DataError("exact correlation: output instants outside the excitation record");
  }
  const double n = static_cast<double>(count);
  const double a2 = amplitude * amplitude;
  const double alpha = a2 * (1.0 + 1.0 / m);  // C = alpha (I - s s' / (m + 1)), s_l = (-1)^l
  const auto sign = [](long i) { return i % 2 == 0 ? 1.0 : -1.0; };
  ExactCorrelationFit out;
  if (y_op) {
    // Known operating point: the full m-lag deconvolution, f = C^-1 R = (R + s s'R) / alpha.
    const Eigen::VectorXd yd = y.array() - *y_op;
    Eigen::VectorXd r = Eigen::VectorXd::Zero(lags);
    for (Eigen::Index j = 0; j < count; ++j) {
      const long k = ticks(j);
      const double yk = yd(j);
      if (k - lags + 1 >= 0) {
        const auto window = excitation.segment(k - lags + 1, lags).reverse();
        r.noalias() += yk * window;
      } else {
        for (int tau = 0; tau < lags; ++tau) r(tau) += yk * anti_periodic(excitation, m, k - tau);
      }
    }
    r /= n;
    // S = sum_l (-1)^l R(l) over all m lags, from w(k) = sum_l (-1)^l e(k - l) = (-1)^k w(0).
    double w0 = 0.0;
    for (long l = 0; l < m; ++l) w0 += sign(l) * anti_periodic(excitation, m, -l);
    double s = 0.0;
    for (Eigen::Index j = 0; j < count; ++j) s += sign(ticks(j)) * yd(j);
    s *= w0 / n;
    out.f.resize(lags);
    for (int tau = 0; tau < lags; ++tau) out.f(tau) = (r(tau) + sign(tau) * s) / alpha;
    out.offset = *y_op;
    out.condition = m + 1.0;
    return out;
  }
  // Unknown operating point: the bordered normal equations of y = c + sum_{l<L} f_l e(k - l).
  // R(tau) = mean y e(k - tau), ubar(tau) = mean e(k - tau), ybar = mean y, over the instants.
  const int L = lags;
  Eigen::VectorXd r = Eigen::VectorXd::Zero(L), ubar = Eigen::VectorXd::Zero(L);
  for (Eigen::Index j = 0; j < count; ++j) {
    const long k = ticks(j);
    if (k - L + 1 >= 0) {
      const auto window = excitation.segment(k - L + 1, L).reverse();
      r.noalias() += y(j) * window;
      ubar += window;
    } else {
      for (int tau = 0; tau < L; ++tau) {
        const double e = anti_periodic(excitation, m, k - tau);
        r(tau) += y(j) * e;
        ubar(tau) += e;
      }
    }
  }
  r /= n;
  ubar /= n;
  const double ybar = y.mean();
  Eigen::VectorXd s(L);
  for (int l = 0; l < L; ++l) s(l) = sign(l);
  // C_L^-1 = (I + s s' / (m + 1 - L)) / alpha (Sherman-Morrison, s's = L).
  const double gamma = 1.0 / (m + 1.0 - L);
  const auto c_inv = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
    return (v + (gamma * s.dot(v)) * s) / alpha;
  };
  const Eigen::VectorXd w = c_inv(r), v = c_inv(ubar);
  const double schur = 1.0 - ubar.dot(v);
  out.offset_schur = schur;
  // Exact 1-norm condition of the scaled system D B D, D = diag(1/a, .., 1/a, 1) (unit diagonal
  // scale of the lag block), from its closed-form inverse (the lag block of B^-1 is
  // C_L^-1 + v v' / schur, its border -v / schur, its corner 1 / schur).
  double norm_b = 0.0, norm_inv = 0.0;
  {
    const double beta = 1.0 / (m + 1.0);
    const double lag_col = (1.0 + 1.0 / m) * ((1.0 - beta) + (L - 1) * beta);
    for (int l = 0; l < L; ++l) norm_b = std::max(norm_b, lag_col + std::abs(ubar(l)) / amplitude);
    norm_b = std::max(norm_b, ubar.cwiseAbs().sum() / amplitude + 1.0);
  }
  if (schur > 0.0) {
    for (int jc = 0; jc < L; ++jc) {
      double col = std::abs(v(jc)) * amplitude / schur;
      for (int i = 0; i < L; ++i) {
        const double entry =
            ((i == jc ? 1.0 : 0.0) + gamma * s(i) * s(jc)) / alpha + v(i) * v(jc) / schur;
        col += std::abs(entry) * a2;
      }
      norm_inv = std::max(norm_inv, col);
    }
    norm_inv = std::max(norm_inv, v.cwiseAbs().sum() * amplitude / schur + 1.0 / schur);
  }
  out.condition = schur > 0.0 ? norm_b * norm_inv : std::numeric_limits<double>::infinity();
  if (!(schur > 0.0) || !(out.condition <= kMarkovMaxCondition)) {
    throw DataError(
        "exact correlation: the operating point is not identifiable with the response at stride " +
        std::to_string(stride) + " over " + std::to_string(count) + " samples and " +
        std::to_string(L) + " of m = " + std::to_string(m) + " lags (condition estimate " +
        std::to_string(out.condition) +
        "; with all m lags one block has m equations for m + 1 unknowns, and at even N the "
        "constant is the alternating sum of the lag regressors): estimate fewer lags than m or "
        "give the measured operating point");
  }
  out.offset = (ybar - ubar.dot(w)) / schur;
  out.offset_estimated = true;
  out.f = w - out.offset * v;
  return out;
}

Eigen::VectorXd exact_correlation_markov(const Eigen::VectorXd& excitation, int m, double amplitude,
                                         const Eigen::VectorXi& ticks, const Eigen::VectorXd& y,
                                         std::optional<double> y_op, int lags) {
  return exact_correlation_fit(excitation, m, amplitude, ticks, y, y_op, lags).f;
}

Eigen::VectorXd predict_from_markov(const Eigen::VectorXd& x, const Eigen::VectorXd& h,
                                    const OutputInstants& instants) {
  const Eigen::Index n = x.size(), lags = h.size();
  Eigen::VectorXd out(instants.tick.size());
  for (Eigen::Index j = 0; j < instants.tick.size(); ++j) {
    const long k = instants.tick(j);
    const double a = instants.frac(j);
    if (k < 0 || k >= n || (a > 0.0 && k + 1 >= n)) {
      throw InvalidArgument("predict_from_markov: output instant beyond the input record");
    }
    auto at = [&](long i) { return i >= 0 ? x(i) : 0.0; };
    double sum = 0.0;
    for (Eigen::Index l = 0; l < lags && l <= k + 1; ++l) {
      const double xl = a > 0.0 ? (1.0 - a) * at(k - l) + a * at(k + 1 - l) : at(k - l);
      sum += h(l) * xl;
    }
    out(j) = sum;
  }
  return out;
}

namespace {

std::vector<Eigen::Index> usable_rows(const OutputInstants& in, Eigen::Index n,
                                      const LeastSquaresOptions& o) {
  const int max_lag = o.first_lag + o.lags - 1;
  std::vector<Eigen::Index> rows;
  for (Eigen::Index j = 0; j < in.tick.size(); ++j) {
    const long k = in.tick(j);
    if (k < o.first_sample || k - max_lag < 0) continue;
    if (in.frac(j) > 0.0 && k + 1 - o.first_lag >= n) continue;
    if (k - o.first_lag >= n) continue;
    rows.push_back(j);
  }
  return rows;
}

void check_options(const LeastSquaresOptions& o, Eigen::Index n) {
  if (o.first_lag < 0 || o.lags < 1) throw InvalidArgument("Markov fit: lags must be positive");
  if (o.first_lag + o.lags >= n) {
    throw DataError("too few samples: " + std::to_string(n) + " ticks for " +
                    std::to_string(o.first_lag + o.lags) + " Markov lags");
  }
}

void check_sample_count(size_t rows, Eigen::Index cols) {
  if (static_cast<Eigen::Index>(rows) < 2 * cols) {
    throw DataError("too few samples: " + std::to_string(rows) + " usable output samples for " +
                    std::to_string(cols) + " parameters (need at least twice as many)");
  }
}

// The lag window of a signal at one output instant, in tick order: element t is the interpolated
// value at lag first_lag + lags - 1 - t (so the window reversed is the regressor row).
struct LagWindow {
  Eigen::Index start;  // first tick of the window
  double a;            // interpolation fraction
};

LagWindow window_at(const OutputInstants& in, Eigen::Index j, const LeastSquaresOptions& o) {
  return {in.tick(j) - o.first_lag - o.lags + 1, in.frac(j)};
}

// Per-row weights of the constant, drift and output columns (drift 0 when not estimated).
double drift_value(const OutputInstants& in, Eigen::Index j) {
  const double j_mid = 0.5 * static_cast<double>(in.tick.size() - 1);
  return (static_cast<double>(j) - j_mid) / std::max(1.0, j_mid);
}

// Sum over the rows of w_j v~_j(lag) for the weights 1, d_j, y_j (the columns of the result, in
// lag order first_lag .. first_lag + lags - 1): the lag rows of [1 d y]' against the regressors.
Eigen::MatrixXd lag_sums(const Eigen::VectorXd& v, const OutputInstants& in,
                         const std::vector<Eigen::Index>& rows, const LeastSquaresOptions& o) {
  const Eigen::Index p = o.lags;
  Eigen::VectorXd s1 = Eigen::VectorXd::Zero(p), sd = Eigen::VectorXd::Zero(p),
                  sy = Eigen::VectorXd::Zero(p), win(p);
  for (const Eigen::Index j : rows) {
    const LagWindow w = window_at(in, j, o);
    if (w.a > 0.0) {
      win.noalias() = (1.0 - w.a) * v.segment(w.start, p) + w.a * v.segment(w.start + 1, p);
    } else {
      win = v.segment(w.start, p);
    }
    s1 += win;
    sy += in.y(j) * win;
    if (o.drift) sd += drift_value(in, j) * win;
  }
  Eigen::MatrixXd out(p, 3);
  out.col(0) = s1.reverse();
  out.col(1) = sd.reverse();
  out.col(2) = sy.reverse();
  return out;
}

// Lagged (interpolated) regressors of x at the given rows (lag columns only). Only for the dense
// fallback of lag_products (instants that are not periodic).
Eigen::MatrixXd lag_regressors(const Eigen::VectorXd& x, const OutputInstants& in,
                               const std::vector<Eigen::Index>& rows,
                               const LeastSquaresOptions& o) {
  Eigen::MatrixXd phi(static_cast<Eigen::Index>(rows.size()), o.lags);
  for (size_t r = 0; r < rows.size(); ++r) {
    const LagWindow w = window_at(in, rows[r], o);
    const auto row = static_cast<Eigen::Index>(r);
    phi.row(row) = x.segment(w.start, o.lags).reverse().transpose();
    if (w.a > 0.0) {
      phi.row(row) *= (1.0 - w.a);
      phi.row(row) += w.a * x.segment(w.start + 1, o.lags).reverse().transpose();
    }
  }
  return phi;
}

// Periodic instants: rows r and r + K are P ticks apart with the same fraction, for every r. The
// rows then fall into K classes (r mod K), each an on-grid stride-P sampling of the signal
// interpolated at that class's fraction.
struct Periodicity {
  int classes = 0;  // K
  int ticks = 0;    // P
};

constexpr int kMaxClasses = 16;
// Fractions equal to within the grid tolerance of place_on_grid (1e-9 of a tick) count as equal:
// times like j / 30 s carry ~1e-11 tick rounding that is not a different instant.
constexpr double kFracTolerance = 1e-9;

bool find_periodicity(const OutputInstants& in, const std::vector<Eigen::Index>& rows,
                      Periodicity* out) {
  const auto n = static_cast<Eigen::Index>(rows.size());
  for (Eigen::Index r = 1; r < n; ++r) {
    if (rows[static_cast<size_t>(r)] != rows[0] + r) return false;  // not one contiguous range
  }
  const Eigen::Index r0 = rows.front();
  for (int k = 1; k <= kMaxClasses && 2 * k <= n; ++k) {
    const int period = in.tick(r0 + k) - in.tick(r0);
    if (period < 1) return false;
    bool ok = true;
    for (Eigen::Index r = r0; r + k < r0 + n && ok; ++r) {
      ok = in.tick(r + k) - in.tick(r) == period &&
           std::abs(in.frac(r + k) - in.frac(r)) <= kFracTolerance;
    }
    if (ok) {
      *out = {k, period};
      return true;
    }
  }
  return false;
}

// One class of periodic rows: the signal interpolated at the class fraction, split into its P
// polyphase components, so the class's samples at any fixed lag are one contiguous segment and the
// samples at lags s, s + P, s + 2P, .. are the columns of a Hankel matrix over one component.
class PolyphaseSignal {
 public:
  PolyphaseSignal(const Eigen::VectorXd& v, double a, int period) : period_(period) {
    const Eigen::Index n = v.size();
    phases_.resize(static_cast<size_t>(period));
    for (int r = 0; r < period; ++r) {
      const Eigen::Index len = r < n ? (n - r + period - 1) / period : 0;
      Eigen::VectorXd& ph = phases_[static_cast<size_t>(r)];
      ph.resize(len);
      for (Eigen::Index m = 0; m < len; ++m) {
        const Eigen::Index t = r + m * period;
        ph(m) = a > 0.0 ? (1.0 - a) * v(t) + (t + 1 < n ? a * v(t + 1) : 0.0) : v(t);
      }
    }
  }
  // The interpolated values at ticks t0, t0 + P, .. (count of them), t0 >= 0.
  auto samples(Eigen::Index t0, Eigen::Index count) const {
    return phases_[static_cast<size_t>(t0 % period_)].segment(t0 / period_, count);
  }
  double at(Eigen::Index t) const { return phases_[static_cast<size_t>(t % period_)](t / period_); }

 private:
  int period_;
  std::vector<Eigen::VectorXd> phases_;
};

// The lag block of Z' Phi and the lag sums of both sides, accumulated class by class.
// (The p x p lag block of Z' Phi itself is written straight into the caller's matrix.)
struct LagProducts {
  Eigen::MatrixXd sums;    // p x 3: sum_j [1 d_j y_j] z~_j(lag), as lag_sums
  Eigen::MatrixXd x_sums;  // the same for x (empty when z is x)
};

// For every lag index i = s + P t (t = 0 .. T_s - 1) of residue s: rows of hankel' * rhs, i.e.
// out(i, :) += sum over the class of v~(lag i) rhs(row, :), and sums(i) += sum of v~(lag i).
void accumulate_lag_rows(const PolyphaseSignal& v, Eigen::Index k_first, Eigen::Index count,
                         const LeastSquaresOptions& o, int period, const Eigen::MatrixXd& rhs,
                         Eigen::MatrixXd& out, Eigen::VectorXd& sums) {
  const Eigen::Index p = o.lags;
  Eigen::MatrixXd prod;
  Eigen::VectorXd sum;
  for (Eigen::Index s = 0; s < std::min<Eigen::Index>(period, p); ++s) {
    const Eigen::Index cols = (p - 1 - s) / period + 1;
    // Lag index s + P (cols - 1 - c) sits at tick k_first - first_lag - s - P (cols - 1 - c).
    const Eigen::Index t0 = k_first - o.first_lag - s - period * (cols - 1);
    const auto window = v.samples(t0, count + cols - 1);
    prod.setZero(cols, rhs.cols());
    linalg::add_hankel_products(window, rhs, prod);
    sum.setZero(cols);
    linalg::add_hankel_sums(window, count, sum);
    for (Eigen::Index c = 0; c < cols; ++c) {
      out.row(s + period * (cols - 1 - c)) += prod.row(c);
      sums(s + period * (cols - 1 - c)) += sum(c);
    }
  }
}

// M(i, l) = sum over rows of z~(lag first_lag + i) x~(lag first_lag + l), the lag block of Z' Phi,
// with the lag sums of z and x (columns 1, d, y as lag_sums). Periodic rows: shifting both lags by
// P shifts every class by one sample, so
//   M(i + P, l + P) = M(i, l) + sum_c [z~_c,-1(i) x~_c,-1(l) - z~_c,last(i) x~_c,last(l)]
// (c,-1: the class's instant one period before its first; c,last: its last one). Only the first P
// rows and columns are explicit sums, O(P p n_s) instead of O(p^2 n_s), done as products of Hankel
// views of the polyphase components (no n_s x p regressor matrix is formed). Other instants fall
// back to the dense product of the regressor matrices. x_sums is left empty when z is x.
bool periodic_lag_products(const Eigen::VectorXd& z, const Eigen::VectorXd& x,
                           const OutputInstants& in, const std::vector<Eigen::Index>& rows,
                           const LeastSquaresOptions& o, Eigen::Ref<Eigen::MatrixXd> m,
                           LagProducts& out) {
  Periodicity per;
  if (!find_periodicity(in, rows, &per)) return false;
  const bool same = &z == &x;
  const Eigen::Index p = o.lags;
  const int K = per.classes;
  const Eigen::Index P = std::min<Eigen::Index>(per.ticks, p);
  const auto n_rows = static_cast<Eigen::Index>(rows.size());
  const Eigen::Index r0 = rows.front();
  const Eigen::Index tail = p - P;
  // Products with [y (d) | the other side's lags 0..P-1]: z side gives Z'y (Z'd) and M(i, 0..P-1),
  // the x side Phi'y (Phi'd) and M(0..P-1, l)'; both sides' lag sums of 1 come with them.
  const Eigen::Index lead = o.drift ? 2 : 1;
  const Eigen::Index width = lead + P;
  Eigen::MatrixXd z_side = Eigen::MatrixXd::Zero(p, width);
  // The x side needs no Phi'y (only least squares uses it, and there x is z).
  const Eigen::Index lead_x = o.drift ? 1 : 0;
  Eigen::MatrixXd x_side = Eigen::MatrixXd::Zero(same ? 0 : p, lead_x + P);
  Eigen::VectorXd z_ones = Eigen::VectorXd::Zero(p), x_ones = Eigen::VectorXd::Zero(p);
  // Boundary samples of each class for lag indices 0 .. p - P - 1 (added: one period before the
  // first instant; removed: the last instant).
  Eigen::MatrixXd za(tail, K), xa(tail, K), zr(tail, K), xr(tail, K);
  const auto lag = [&](Eigen::Index i) { return o.first_lag + i; };
  for (int c = 0; c < K; ++c) {
    const Eigen::Index first = r0 + c;
    const Eigen::Index count = (n_rows - c + K - 1) / K;
    const Eigen::Index k_first = in.tick(first);
    const Eigen::Index k_last = in.tick(first + (count - 1) * K);
    const double a = in.frac(first);
    const PolyphaseSignal xs(x, a, per.ticks);
    std::optional<PolyphaseSignal> zs_own;
    if (!same) zs_own.emplace(z, a, per.ticks);
    const PolyphaseSignal& zs = zs_own ? *zs_own : xs;
    // Right-hand sides: y (and d) of the class rows, then the other side's first P lags.
    Eigen::MatrixXd rhs_z(count, width), rhs_x(same ? 0 : count, lead_x + P);
    for (Eigen::Index mm = 0; mm < count; ++mm) {
      const Eigen::Index j = first + mm * K;
      rhs_z(mm, 0) = in.y(j);
      if (o.drift) rhs_z(mm, 1) = drift_value(in, j);
    }
    for (Eigen::Index l = 0; l < P; ++l) {
      rhs_z.col(lead + l) = xs.samples(k_first - lag(l), count);
    }
    accumulate_lag_rows(zs, k_first, count, o, per.ticks, rhs_z, z_side, z_ones);
    if (!same) {
      if (o.drift) rhs_x.col(0) = rhs_z.col(1);
      for (Eigen::Index l = 0; l < P; ++l) {
        rhs_x.col(lead_x + l) = zs.samples(k_first - lag(l), count);
      }
      accumulate_lag_rows(xs, k_first, count, o, per.ticks, rhs_x, x_side, x_ones);
    }
    for (Eigen::Index i = 0; i < tail; ++i) {
      za(i, c) = zs.at(k_first - per.ticks - lag(i));
      xa(i, c) = xs.at(k_first - per.ticks - lag(i));
      zr(i, c) = zs.at(k_last - lag(i));
      xr(i, c) = xs.at(k_last - lag(i));
    }
  }
  m.leftCols(P) = z_side.middleCols(lead, P);
  m.topRows(P) =
      same ? z_side.middleCols(lead, P).transpose() : x_side.middleCols(lead_x, P).transpose();
  for (Eigen::Index l = P; l < p; ++l) {
    m.col(l).tail(tail) = m.col(l - P).head(tail);
    m.col(l).tail(tail).noalias() += za * xa.row(l - P).transpose();
    m.col(l).tail(tail).noalias() -= zr * xr.row(l - P).transpose();
  }
  // As lag_sums: columns 1, d, y.
  out.sums = Eigen::MatrixXd::Zero(p, 3);
  out.sums.col(0) = z_ones;
  if (o.drift) out.sums.col(1) = z_side.col(1);
  out.sums.col(2) = z_side.col(0);
  if (!same) {
    out.x_sums = Eigen::MatrixXd::Zero(p, 3);  // column y (Phi'y) unused by the IV system
    out.x_sums.col(0) = x_ones;
    if (o.drift) out.x_sums.col(1) = x_side.col(0);
  }
  return true;
}

LagProducts lag_products(const Eigen::VectorXd& z, const Eigen::VectorXd& x,
                         const OutputInstants& in, const std::vector<Eigen::Index>& rows,
                         const LeastSquaresOptions& o, Eigen::Ref<Eigen::MatrixXd> m) {
  LagProducts out;
  if (periodic_lag_products(z, x, in, rows, o, m, out)) return out;
  const Eigen::MatrixXd phi = lag_regressors(x, in, rows, o);
  if (&z == &x) {
    m.noalias() = phi.transpose() * phi;
  } else {
    m.noalias() = lag_regressors(z, in, rows, o).transpose() * phi;
    out.x_sums = lag_sums(x, in, rows, o);
  }
  out.sums = lag_sums(z, in, rows, o);
  return out;
}

// Z' Phi and Z' y of the full design [lags, 1, d]: the lag block from lag_products, the constant
// and drift rows and columns and the right-hand side from lag_sums.
struct CorrelationSystem {
  Eigen::MatrixXd m;
  Eigen::VectorXd rhs;
};

CorrelationSystem correlation_system(const Eigen::VectorXd& z, const Eigen::VectorXd& x,
                                     const OutputInstants& in,
                                     const std::vector<Eigen::Index>& rows,
                                     const LeastSquaresOptions& o) {
  const Eigen::Index p = o.lags;
  const Eigen::Index cols = p + 1 + (o.drift ? 1 : 0);
  CorrelationSystem s;
  s.m.resize(cols, cols);
  const LagProducts lp = lag_products(z, x, in, rows, o, s.m.topLeftCorner(p, p));
  const Eigen::MatrixXd& zs = lp.sums;
  const Eigen::MatrixXd& xs = &z == &x ? lp.sums : lp.x_sums;
  double sum_d = 0.0, sum_dd = 0.0, sum_y = 0.0, sum_dy = 0.0;
  for (const Eigen::Index j : rows) {
    const double d = o.drift ? drift_value(in, j) : 0.0;
    sum_d += d;
    sum_dd += d * d;
    sum_y += in.y(j);
    sum_dy += d * in.y(j);
  }
  s.m.col(p).head(p) = zs.col(0);
  s.m.row(p).head(p) = xs.col(0).transpose();
  s.m(p, p) = static_cast<double>(rows.size());
  s.rhs.resize(cols);
  s.rhs.head(p) = zs.col(2);
  s.rhs(p) = sum_y;
  if (o.drift) {
    s.m.col(p + 1).head(p) = zs.col(1);
    s.m.row(p + 1).head(p) = xs.col(1).transpose();
    s.m(p, p + 1) = sum_d;
    s.m(p + 1, p) = sum_d;
    s.m(p + 1, p + 1) = sum_dd;
    s.rhs(p + 1) = sum_dy;
  }
  return s;
}

// RMS of y - Phi theta over the rows, with the FIR part evaluated window by window.
double residual_rms(const Eigen::VectorXd& x, const OutputInstants& in,
                    const std::vector<Eigen::Index>& rows, const LeastSquaresOptions& o,
                    const Eigen::VectorXd& theta) {
  const Eigen::Index p = o.lags;
  const Eigen::VectorXd h_window = theta.head(p).reverse();  // tick order of a LagWindow
  double sum = 0.0;
  for (const Eigen::Index j : rows) {
    const LagWindow w = window_at(in, j, o);
    double pred = x.segment(w.start, p).dot(h_window);
    if (w.a > 0.0) pred = (1.0 - w.a) * pred + w.a * x.segment(w.start + 1, p).dot(h_window);
    pred += theta(p);
    if (o.drift) pred += theta(p + 1) * drift_value(in, j);
    const double e = in.y(j) - pred;
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(rows.size()));
}

MarkovFit unpack(const Eigen::VectorXd& theta, const LeastSquaresOptions& o,
                 const Eigen::VectorXd& x, const OutputInstants& in,
                 const std::vector<Eigen::Index>& rows) {
  if (!theta.allFinite()) throw NumericalError("Markov fit produced non-finite parameters");
  MarkovFit fit;
  fit.h = Eigen::VectorXd::Zero(o.first_lag + o.lags);
  fit.h.tail(o.lags) = theta.head(o.lags);
  fit.offset = theta(o.lags);
  if (o.drift) fit.drift = theta(o.lags + 1);
  fit.samples_used = static_cast<int>(rows.size());
  fit.residual_rms = residual_rms(x, in, rows, o, theta);
  return fit;
}

}  // namespace

MarkovFit least_squares_markov(const Eigen::VectorXd& x, const OutputInstants& instants,
                               const LeastSquaresOptions& options) {
  check_options(options, x.size());
  const auto rows = usable_rows(instants, x.size(), options);
  const Eigen::Index cols = options.lags + 1 + (options.drift ? 1 : 0);
  check_sample_count(rows.size(), cols);
  const std::string not_excited =
      "regressors not excited: the input has too little variation "
      "to estimate " +
      std::to_string(options.lags) + " Markov parameters";
  {
    // Fast path: Cholesky of the Jacobi-scaled Gram matrix. The inverse PRBS regressors are
    // nearly orthogonal, and then this is as accurate as QR; the rcond estimate decides.
    CorrelationSystem sys = correlation_system(x, x, instants, rows, options);
    const Eigen::VectorXd scale = sys.m.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    Eigen::MatrixXd& scaled = sys.m;  // scaled and factored in place (no copies of the 301 x 301)
    scaled = scale.asDiagonal() * scaled * scale.asDiagonal();
    const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(scaled);
    if (llt.info() == Eigen::Success) {
      const double rcond = llt.rcond();  // 1-norm estimate, O(n^2) on the factor
      if (rcond > 0.0 && 1.0 / rcond <= kNormalEquationsMaxCondition) {
        const Eigen::VectorXd theta = scale.asDiagonal() * llt.solve(scale.asDiagonal() * sys.rhs);
        MarkovFit fit = unpack(theta, options, x, instants, rows);
        fit.condition = std::sqrt(1.0 / rcond);  // kappa(Phi) = sqrt(kappa(Phi' Phi))
        fit.solver = "normal-equations";
        return fit;
      }
    }
  }
  // QR of the dense regressor matrix [lags, 1, d], columns scaled to unit norm.
  Eigen::MatrixXd phi(static_cast<Eigen::Index>(rows.size()), cols);
  phi.leftCols(options.lags) = lag_regressors(x, instants, rows, options);
  Eigen::VectorXd y(phi.rows());
  for (size_t r = 0; r < rows.size(); ++r) {
    const auto i = static_cast<Eigen::Index>(r);
    phi(i, options.lags) = 1.0;
    if (options.drift) phi(i, options.lags + 1) = drift_value(instants, rows[r]);
    y(i) = instants.y(rows[r]);
  }
  const Eigen::VectorXd col_scale =
      phi.colwise().norm().transpose().cwiseMax(1e-300).cwiseInverse();
  phi = phi * col_scale.asDiagonal();
  const Eigen::ColPivHouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(phi);
  const Eigen::VectorXd r_diag = qr.matrixR().diagonal().cwiseAbs();
  const double condition = r_diag.maxCoeff() / std::max(r_diag.minCoeff(), 1e-300);
  if (qr.rank() < cols || !(condition <= kMarkovMaxCondition)) {
    throw DataError(not_excited + " (condition estimate " + std::to_string(condition) + ")");
  }
  const Eigen::VectorXd theta = col_scale.asDiagonal() * qr.solve(y);
  MarkovFit fit = unpack(theta, options, x, instants, rows);
  fit.condition = condition;  // |R_11| / |R_nn| of the pivoted QR: a lower bound on kappa(Phi)
  fit.solver = "qr";
  return fit;
}

MarkovFit instrumental_variable_markov(const Eigen::VectorXd& x, const Eigen::VectorXd& z,
                                       const OutputInstants& instants,
                                       const LeastSquaresOptions& options) {
  if (z.size() != x.size()) throw InvalidArgument("IV Markov fit: x and z sizes differ");
  check_options(options, x.size());
  const auto rows = usable_rows(instants, x.size(), options);
  const Eigen::Index cols = options.lags + 1 + (options.drift ? 1 : 0);
  check_sample_count(rows.size(), cols);
  // Square correlation system (Z' Phi) theta = Z' y, columns scaled to unit norm.
  CorrelationSystem sys = correlation_system(z, x, instants, rows, options);
  Eigen::MatrixXd& m = sys.m;
  const Eigen::VectorXd col_scale = m.colwise().norm().transpose().cwiseMax(1e-300).cwiseInverse();
  m = m * col_scale.asDiagonal();
  // Double-precision LU, always: its rcond is the reported condition and the refusal test (a
  // single-precision solve that converged used to skip both).
  const Eigen::PartialPivLU<Eigen::Ref<Eigen::MatrixXd>> lu(m);  // in place
  const double rcond = lu.rcond();
  if (!(rcond > 1.0 / kMarkovMaxCondition)) {
    throw DataError("instrumental-variable equations are singular (rcond " + std::to_string(rcond) +
                    "): the excitation does not reach the input");
  }
  const Eigen::VectorXd theta = col_scale.asDiagonal() * lu.solve(sys.rhs);
  MarkovFit fit = unpack(theta, options, x, instants, rows);
  fit.condition = 1.0 / rcond;
  fit.solver = "lu";
  return fit;
}

}  // namespace vvt::ident
