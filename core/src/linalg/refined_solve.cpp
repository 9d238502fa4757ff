#include "vvt/linalg/refined_solve.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "vvt/error.hpp"

namespace vvt::linalg {

namespace {

constexpr int kMaxRefinements = 30;  // as dsgesv's ITERMAX

}  // namespace

std::optional<RefinedSolution> solve_single_precision_refined(const Eigen::MatrixXd& a,
                                                              const Eigen::VectorXd& b) {
  const Eigen::Index n = a.rows();
  if (a.cols() != n) throw InvalidArgument("refined solve: the matrix is not square");
  if (b.size() != n) {
    throw InvalidArgument("refined solve: b has " + std::to_string(b.size()) + " entries, A has " +
                          std::to_string(n) + " rows");
  }
  if (!a.allFinite() || !b.allFinite()) {
    throw InvalidArgument("refined solve: non-finite values in A or b");
  }
  if (n == 0) return RefinedSolution{};
  const Eigen::MatrixXf af = a.cast<float>();
  if (!af.allFinite()) return std::nullopt;  // entries beyond the single-precision range
  const Eigen::PartialPivLU<Eigen::MatrixXf> lu(af);
  // dsgesv's stopping rule: ||r|| <= ||x|| ||A|| eps sqrt(n), infinity norms.
  const double a_norm = a.cwiseAbs().rowwise().sum().maxCoeff();
  const double tolerance =
      std::sqrt(static_cast<double>(n)) * a_norm * std::numeric_limits<double>::epsilon();
  RefinedSolution out;
  out.x = lu.solve(b.cast<float>()).cast<double>();
  Eigen::VectorXd r(n);
  for (int it = 0; it <= kMaxRefinements; ++it) {
    if (!out.x.allFinite()) return std::nullopt;
    r.noalias() = b - a * out.x;
    if (r.cwiseAbs().maxCoeff() <= tolerance * out.x.cwiseAbs().maxCoeff()) return out;
    if (it == kMaxRefinements) break;
    out.x += lu.solve(r.cast<float>()).cast<double>();
    out.iterations = it + 1;
  }
  return std::nullopt;
}

}  // namespace vvt::linalg
