#pragma once
// Products H' W of a Hankel matrix H(j, i) = v(i + j) with a few columns W, without forming H: the
// lagged correlations of one signal against several others, the inner loop of the Markov
// parameter fits. The shape is skinny (tens of lags, a handful of columns, thousands of samples),
// where a general matrix product spends its time packing, so there is a kernel of its own.

#include <Eigen/Dense>

namespace vvt::linalg {

enum class KernelPath {
  portable,  // Eigen's matrix product on a Hankel view (any processor)
  avx2_fma,  // x86-64 AVX2 + FMA, register-blocked (chosen at run time when the processor has it)
};

// The fastest path this processor runs.
KernelPath best_kernel_path();
const char* to_string(KernelPath path);

// out(i, c) += sum_{j < n} v(i + j) w(j, c) for i < out.rows(), c < out.cols(), n = w.rows().
// v must hold at least n + out.rows() - 1 values. Throws InvalidArgument on mismatched sizes or
// when `path` is not available on this processor.
void add_hankel_products(Eigen::Ref<const Eigen::VectorXd> v, Eigen::Ref<const Eigen::MatrixXd> w,
                         Eigen::Ref<Eigen::MatrixXd> out, KernelPath path = best_kernel_path());

// out(i) += sum_{j < n} v(i + j) for i < out.size(): the column sums of the same Hankel matrix, by
// a compensated running sum in O(n + out.size()). v must hold at least n + out.size() - 1 values.
void add_hankel_sums(Eigen::Ref<const Eigen::VectorXd> v, Eigen::Index n,
                     Eigen::Ref<Eigen::VectorXd> out);

}  // namespace vvt::linalg
