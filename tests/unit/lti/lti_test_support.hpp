#pragma once
// Small independent helpers for the LTI tests: polynomial arithmetic written out directly, so that
// the library's matrix methods are checked against a different computation.

#include <algorithm>
#include <complex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "reference_data.hpp"
#include "vvt/lti/state_space.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvt::lti::testing {

using cd = std::complex<double>;

// Horner evaluation of descending coefficients at x.
inline cd polyval(const Eigen::VectorXd& p, cd x) {
  cd acc = 0.0;
  for (Eigen::Index i = 0; i < p.size(); ++i) acc = acc * x + p(i);
  return acc;
}

inline Eigen::VectorXd polymul(const Eigen::VectorXd& p, const Eigen::VectorXd& q) {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(p.size() + q.size() - 1);
  for (Eigen::Index i = 0; i < p.size(); ++i)
    for (Eigen::Index j = 0; j < q.size(); ++j) r(i + j) += p(i) * q(j);
  return r;
}

// Left-pads with zeros to `size` coefficients.
inline Eigen::VectorXd pad(const Eigen::VectorXd& p, Eigen::Index size) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(std::max(size, p.size()));
  out.tail(p.size()) = p;
  return out;
}

inline Eigen::VectorXd polyadd(const Eigen::VectorXd& p, const Eigen::VectorXd& q) {
  const Eigen::Index n = std::max(p.size(), q.size());
  return pad(p, n) + pad(q, n);
}

// Norm-wise relative difference of two coefficient vectors (after left-padding).
inline double rel_diff(const Eigen::VectorXd& got, const Eigen::VectorXd& want) {
  const Eigen::Index n = std::max(got.size(), want.size());
  return (pad(got, n) - pad(want, n)).norm() / pad(want, n).norm();
}

// Largest per-coefficient relative difference (each coefficient against its own size).
inline double max_coef_rel_diff(const Eigen::VectorXd& got, const Eigen::VectorXd& want) {
  const Eigen::Index n = std::max(got.size(), want.size());
  const Eigen::VectorXd g = pad(got, n), w = pad(want, n);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    worst = std::max(worst, std::abs(g(i) - w(i)) / std::max(std::abs(w(i)), 1e-300));
  }
  return worst;
}

// Transfer function num/den made monic (for comparing against normalized library output).
inline TransferFunction monic(const Eigen::VectorXd& num, const Eigen::VectorXd& den,
                              double ts = 0.0) {
  return TransferFunction{num / den(0), den / den(0), ts};
}

inline TransferFunction paper_tf(const std::string& name) {
  const auto m = vvt::testing::paper_model(name);
  return TransferFunction{m.num, m.den, 0.0};
}

inline StateSpace paper_ss(const std::string& name) {
  return to_state_space(paper_tf(name));
}

// Sorts complex numbers by (real, imag) to compare sets.
inline std::vector<cd> sorted(const Eigen::VectorXcd& v) {
  std::vector<cd> out(v.data(), v.data() + v.size());
  std::sort(out.begin(), out.end(), [](cd x, cd y) {
    return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag();
  });
  return out;
}

// Each element of `got` matched to a distinct element of `want` within rel_tol * |want| (greedy).
inline void expect_same_set(const Eigen::VectorXcd& got, const std::vector<cd>& want,
                            double rel_tol) {
  ASSERT_EQ(static_cast<size_t>(got.size()), want.size());
  std::vector<bool> used(want.size(), false);
  for (Eigen::Index i = 0; i < got.size(); ++i) {
    size_t best = want.size();
    double best_err = 0.0;
    for (size_t k = 0; k < want.size(); ++k) {
      if (used[k]) continue;
      const double err = std::abs(got(i) - want[k]) / std::max(1.0, std::abs(want[k]));
      if (best == want.size() || err < best_err) {
        best = k;
        best_err = err;
      }
    }
    used[best] = true;
    EXPECT_LT(best_err, rel_tol) << "element " << got(i) << " vs " << want[best];
  }
}

inline Eigen::MatrixXd mat(std::initializer_list<std::initializer_list<double>> rows) {
  const auto r = static_cast<Eigen::Index>(rows.size());
  const auto c = static_cast<Eigen::Index>(rows.begin()->size());
  Eigen::MatrixXd m(r, c);
  Eigen::Index i = 0;
  for (const auto& row : rows) {
    Eigen::Index j = 0;
    for (double v : row) m(i, j++) = v;
    ++i;
  }
  return m;
}

inline Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v(i++) = x;
  return v;
}

// Expects `f()` to throw E with a message containing `needle`.
template <class E, class F>
void expect_throw_with(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "expected an exception mentioning '" << needle << "'";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << "message: " << e.what();
  }
}

}  // namespace vvt::lti::testing
