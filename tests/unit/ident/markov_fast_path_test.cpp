// The least-squares and instrumental-variable Markov estimators build Z' Phi, Z' y and the
// residual from lagged sums (stride recurrence for periodic instants) without forming the
// regressor matrices. Checked here against the plain definition: Phi and Z formed row by row in
// the test, least squares by QR, the IV system Z' Phi theta = Z' y by QR, on on-grid, off-grid
// periodic (900 rpm) and non-uniform instants.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "vvt/ident/markov_estimation.hpp"
#include "vvt/portable_random.hpp"

namespace vvt::ident {
namespace {

struct Data {
  Eigen::VectorXd z;  // instrument: random +-1 digits
  Eigen::VectorXd x;  // regressor: z filtered plus its own noise (correlated with z)
  Eigen::VectorXd h;  // true FIR, h_0 .. h_{L-1}
};

Data make_data(Eigen::Index n, int taps, unsigned seed) {
  PortableRandom rng(seed);
  Data d;
  d.z.resize(n);
  d.x.resize(n);
  double state = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    d.z(k) = rng.uniform(-1.0, 1.0) > 0.0 ? 1.0 : -1.0;
    state = 0.6 * state + d.z(k);
    d.x(k) = state + 0.3 * rng.uniform(-1.0, 1.0);
  }
  d.h.resize(taps);
  for (int l = 0; l < taps; ++l) d.h(l) = std::exp(-0.05 * l) * std::sin(0.3 * l + 0.2);
  return d;
}

// Output at the instants: the interpolated FIR response plus offset, drift and noise.
OutputInstants make_instants(const Data& d, const std::vector<double>& ticks_real, unsigned seed) {
  PortableRandom rng(seed);
  Eigen::VectorXd t(static_cast<Eigen::Index>(ticks_real.size()));
  for (size_t j = 0; j < ticks_real.size(); ++j) t(static_cast<Eigen::Index>(j)) = ticks_real[j];
  OutputInstants in = place_on_grid(t, Eigen::VectorXd::Zero(t.size()), 1.0);
  const Eigen::VectorXd fir = predict_from_markov(d.x, d.h, in);
  for (Eigen::Index j = 0; j < t.size(); ++j)
    in.y(j) = fir(j) + 3.0 + 1e-4 * j + 0.05 * rng.normal();
  return in;
}

// The design of markov_estimation.hpp, formed explicitly: lag columns first_lag .. first_lag +
// lags - 1 of the interpolated signal, then 1 and (optionally) the drift column.
struct Dense {
  Eigen::MatrixXd phi, zeta;
  Eigen::VectorXd y;
};

Dense dense_design(const Eigen::VectorXd& x, const Eigen::VectorXd& z, const OutputInstants& in,
                   const LeastSquaresOptions& o) {
  const Eigen::Index n = x.size();
  const int max_lag = o.first_lag + o.lags - 1;
  std::vector<Eigen::Index> rows;
  for (Eigen::Index j = 0; j < in.tick.size(); ++j) {
    const long k = in.tick(j);
    if (k < o.first_sample || k - max_lag < 0) continue;
    if (in.frac(j) > 0.0 && k + 1 - o.first_lag >= n) continue;
    if (k - o.first_lag >= n) continue;
    rows.push_back(j);
  }
  const Eigen::Index cols = o.lags + 1 + (o.drift ? 1 : 0);
  const auto nr = static_cast<Eigen::Index>(rows.size());
  Dense d{Eigen::MatrixXd(nr, cols), Eigen::MatrixXd(nr, cols), Eigen::VectorXd(nr)};
  const double j_mid = 0.5 * static_cast<double>(in.tick.size() - 1);
  for (Eigen::Index r = 0; r < nr; ++r) {
    const Eigen::Index j = rows[static_cast<size_t>(r)];
    const long k = in.tick(j);
    const double a = in.frac(j);
    for (int i = 0; i < o.lags; ++i) {
      const long lag = o.first_lag + i;
      const auto at = [&](const Eigen::VectorXd& v) {
        return a > 0.0 ? (1.0 - a) * v(k - lag) + a * v(k + 1 - lag) : v(k - lag);
      };
      d.phi(r, i) = at(x);
      d.zeta(r, i) = at(z);
    }
    d.phi(r, o.lags) = d.zeta(r, o.lags) = 1.0;
    if (o.drift) {
      d.phi(r, o.lags + 1) = d.zeta(r, o.lags + 1) =
          (static_cast<double>(j) - j_mid) / std::max(1.0, j_mid);
    }
    d.y(r) = in.y(j);
  }
  return d;
}

void expect_fit_equals(const MarkovFit& fit, const Eigen::VectorXd& theta, const Dense& d,
                       const LeastSquaresOptions& o) {
  const Eigen::VectorXd h_ref = theta.head(o.lags);
  const double tol = 1e-9;
  EXPECT_EQ(fit.samples_used, d.y.size());
  ASSERT_EQ(fit.h.size(), o.first_lag + o.lags);
  EXPECT_TRUE(fit.h.head(o.first_lag).isZero(0.0));
  EXPECT_LE((fit.h.tail(o.lags) - h_ref).norm(), tol * h_ref.norm());
  EXPECT_NEAR(fit.offset, theta(o.lags), tol * std::abs(theta(o.lags)));
  if (o.drift) {
    EXPECT_NEAR(fit.drift, theta(o.lags + 1), tol * std::max(1.0, theta.norm()));
  }
  const double rms =
      std::sqrt((d.y - d.phi * theta).squaredNorm() / static_cast<double>(d.y.size()));
  EXPECT_NEAR(fit.residual_rms, rms, tol * rms);
}

void check_both_estimators(const Data& d, const OutputInstants& in, const LeastSquaresOptions& o) {
  const Dense dense = dense_design(d.x, d.z, in, o);
  {
    SCOPED_TRACE("least squares");
    const Eigen::VectorXd theta = dense.phi.colPivHouseholderQr().solve(dense.y);
    expect_fit_equals(least_squares_markov(d.x, in, o), theta, dense, o);
  }
  {
    SCOPED_TRACE("instrumental variable");
    const Eigen::MatrixXd m = dense.zeta.transpose() * dense.phi;
    const Eigen::VectorXd theta = m.colPivHouseholderQr().solve(dense.zeta.transpose() * dense.y);
    expect_fit_equals(instrumental_variable_markov(d.x, d.z, in, o), theta, dense, o);
  }
}

std::vector<double> uniform_ticks(int count, double stride, double phase) {
  std::vector<double> t;
  for (int j = 0; j < count; ++j) t.push_back(phase + stride * j);
  return t;
}

LeastSquaresOptions options(int first_lag, int lags, bool drift, int first_sample = 0) {
  LeastSquaresOptions o;
  o.first_lag = first_lag;
  o.lags = lags;
  o.drift = drift;
  o.first_sample = first_sample;
  return o;
}

TEST(MarkovFastPath, OnGridStrideFourMatchesTheDenseDesign) {
  const Data d = make_data(6000, 60, 1);
  const OutputInstants in = make_instants(d, uniform_ticks(1490, 4.0, 3.0), 2);
  check_both_estimators(d, in, options(1, 59, false));
  check_both_estimators(d, in, options(0, 60, true, 400));
}

TEST(MarkovFastPath, OnGridStrideOneAndStrideAboveTheLagCount) {
  const Data d = make_data(3000, 40, 3);
  check_both_estimators(d, make_instants(d, uniform_ticks(2990, 1.0, 0.0), 4),
                        options(1, 39, true));
  // Stride 50 > 40 lags: no recurrence, every entry is an explicit sum.
  const Data d2 = make_data(60000, 40, 5);
  check_both_estimators(d2, make_instants(d2, uniform_ticks(1190, 50.0, 7.0), 6),
                        options(1, 39, false));
}

TEST(MarkovFastPath, OffGridPeriodicInstantsAt900RpmMatchTheDenseDesign) {
  // 33.3 ms at T = 5 ms: 6.667 ticks, fractions 0, 2/3, 1/3 repeating every 20 ticks.
  const Data d = make_data(16000, 80, 7);
  std::vector<double> t;
  for (int j = 0; j < 2390; ++j) t.push_back(j * (0.1 / 3.0) / 0.005);
  const OutputInstants in = make_instants(d, t, 8);
  int stride = 0;
  ASSERT_FALSE(uniform_on_grid(in, &stride));
  check_both_estimators(d, in, options(1, 79, false));
  check_both_estimators(d, in, options(0, 80, true, 500));
}

TEST(MarkovFastPath, NonUniformInstantsMatchTheDenseDesign) {
  const Data d = make_data(12000, 50, 9);
  PortableRandom rng(10);
  std::vector<double> t{5.0};
  while (t.back() + 7.0 < 11999.0) t.push_back(t.back() + rng.uniform(2.0, 7.0));
  check_both_estimators(d, make_instants(d, t, 11), options(1, 49, true));
  // On-grid but with one skipped sample: not periodic, dense fallback.
  std::vector<double> skip = uniform_ticks(2900, 4.0, 2.0);
  skip.erase(skip.begin() + 1000);
  check_both_estimators(d, make_instants(d, skip, 12), options(1, 49, false));
}

}  // namespace
}  // namespace vvt::ident
