// The correlation engine of the Markov estimators: lagged regressors of the input at the output
// instants and their products Z' Phi, by polyphase Hankel products where the instants are
// periodic (every multirate experiment), by the dense regressor matrix otherwise.
#include "lag_correlation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vvt/error.hpp"
#include "vvt/linalg/hankel_products.hpp"

namespace vvt::ident::lag_correlation {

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

namespace {

// The lag window of a signal at one output instant, in tick order: element t is the interpolated
// value at lag first_lag + lags - 1 - t (so the window reversed is the regressor row).
struct LagWindow {
  Eigen::Index start;  // first tick of the window
  double a;            // interpolation fraction
};

LagWindow window_at(const OutputInstants& in, Eigen::Index j, const LeastSquaresOptions& o) {
  return {in.tick(j) - o.first_lag - o.lags + 1, in.frac(j)};
}

}  // namespace

// Per-row weights of the constant, drift and output columns (drift 0 when not estimated).
double drift_value(const OutputInstants& in, Eigen::Index j) {
  const double j_mid = 0.5 * static_cast<double>(in.tick.size() - 1);
  return (static_cast<double>(j) - j_mid) / std::max(1.0, j_mid);
}

namespace {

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

}  // namespace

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

namespace {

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

}  // namespace

// Z' Phi and Z' y of the full design [lags, 1, d]: the lag block from lag_products, the constant
// and drift rows and columns and the right-hand side from lag_sums.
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

namespace {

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

}  // namespace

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

}  // namespace vvt::ident::lag_correlation
