// Output instants on the input tick grid (algorithms.md §2.1), and the FIR prediction at them.
#include "vvt/ident/markov_estimation.hpp"

#include "vvt/error.hpp"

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

}  // namespace vvt::ident
