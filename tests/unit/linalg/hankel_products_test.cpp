#include "vvt/linalg/hankel_products.hpp"

#include <gtest/gtest.h>

#include "random_systems.hpp"
#include "vvt/error.hpp"

namespace vvt::linalg {
namespace {

using vvt::test::random_matrix;

// The definition, term by term.
Eigen::MatrixXd reference_products(const Eigen::VectorXd& v, const Eigen::MatrixXd& w,
                                   Eigen::Index rows) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(rows, w.cols());
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index c = 0; c < w.cols(); ++c) {
      for (Eigen::Index j = 0; j < w.rows(); ++j) out(i, c) += v(i + j) * w(j, c);
    }
  }
  return out;
}

std::vector<KernelPath> available_paths() {
  std::vector<KernelPath> paths{KernelPath::portable};
  if (best_kernel_path() == KernelPath::avx2_fma) paths.push_back(KernelPath::avx2_fma);
  return paths;
}

TEST(HankelProducts, EveryPathMatchesTheDefinition) {
  // Row counts around the 12/4-row blocks and the masked tail, column counts around the 4-column
  // chunks, sample counts around the 512-sample chunk.
  unsigned seed = 1;
  for (const KernelPath path : available_paths()) {
    for (const Eigen::Index rows : {1, 3, 4, 5, 11, 12, 13, 23, 75}) {
      for (const Eigen::Index cols : {1, 2, 4, 5, 9}) {
        for (const Eigen::Index n : {1, 7, 511, 512, 513, 1300}) {
          const Eigen::VectorXd v = random_matrix(static_cast<int>(n + rows - 1), 1, seed++);
          const Eigen::MatrixXd w =
              random_matrix(static_cast<int>(n), static_cast<int>(cols), seed++);
          Eigen::MatrixXd out =
              random_matrix(static_cast<int>(rows), static_cast<int>(cols), seed++);
          const Eigen::MatrixXd expected = out + reference_products(v, w, rows);
          add_hankel_products(v, w, out, path);
          const double scale = std::sqrt(static_cast<double>(n));
          EXPECT_LE((out - expected).cwiseAbs().maxCoeff(), 1e-13 * scale)
              << to_string(path) << " rows " << rows << " cols " << cols << " n " << n;
        }
      }
    }
  }
}

TEST(HankelProducts, StridedOperandsAndBlocksOfLargerMatrices) {
  // w and out as blocks of larger matrices (outer stride > rows): only the block is touched.
  const Eigen::VectorXd v = random_matrix(700, 1, 11);
  const Eigen::MatrixXd big_w = random_matrix(650, 8, 12);
  for (const KernelPath path : available_paths()) {
    Eigen::MatrixXd big_out = random_matrix(40, 9, 13);
    const Eigen::MatrixXd before = big_out;
    add_hankel_products(v.segment(5, 600 + 30 - 1), big_w.block(10, 2, 600, 5),
                        big_out.block(3, 1, 30, 5), path);
    Eigen::MatrixXd expected = before;
    expected.block(3, 1, 30, 5) +=
        reference_products(v.segment(5, 629), big_w.block(10, 2, 600, 5), 30);
    EXPECT_LE((big_out - expected).cwiseAbs().maxCoeff(), 1e-12) << to_string(path);
  }
}

TEST(HankelProducts, PathsAgreeToRounding) {
  if (best_kernel_path() != KernelPath::avx2_fma) GTEST_SKIP() << "no AVX2 + FMA here";
  const Eigen::VectorXd v = random_matrix(4096 + 74, 1, 21);
  const Eigen::MatrixXd w = random_matrix(4096, 6, 22);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(75, 6), b = a;
  add_hankel_products(v, w, a, KernelPath::portable);
  add_hankel_products(v, w, b, KernelPath::avx2_fma);
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-12 * a.cwiseAbs().maxCoeff());
}

TEST(HankelProducts, BadSizesAreErrors) {
  const Eigen::VectorXd v = Eigen::VectorXd::Ones(10);
  const Eigen::MatrixXd w = Eigen::MatrixXd::Ones(8, 2);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(4, 2);  // needs 8 + 4 - 1 = 11 values of v
  EXPECT_THROW(add_hankel_products(v, w, out), InvalidArgument);
  Eigen::MatrixXd wrong_cols = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_THROW(add_hankel_products(v, w, wrong_cols), InvalidArgument);
  Eigen::MatrixXd fits = Eigen::MatrixXd::Zero(3, 2);
  EXPECT_NO_THROW(add_hankel_products(v, w, fits));
  EXPECT_DOUBLE_EQ(fits(2, 1), 8.0);
  Eigen::VectorXd sums = Eigen::VectorXd::Zero(4);
  EXPECT_THROW(add_hankel_sums(v, 8, sums), InvalidArgument);
}

TEST(HankelSums, MatchTheDefinitionWithoutDrift) {
  // A large offset with small variations: a plain running sum would accumulate the rounding of
  // every earlier window; the compensated one stays at the rounding of one sum.
  const Eigen::Index n = 4096, rows = 300;
  Eigen::VectorXd v = random_matrix(static_cast<int>(n + rows - 1), 1, 31);
  v.array() += 1e6;
  Eigen::VectorXd out = Eigen::VectorXd::Constant(rows, 2.0);
  add_hankel_sums(v, n, out);
  for (Eigen::Index i = 0; i < rows; ++i) {
    long double exact = 2.0L;
    for (Eigen::Index j = 0; j < n; ++j) exact += v(i + j);
    EXPECT_NEAR(out(i), static_cast<double>(exact), 4e-16 * 4096e6) << i;
  }
}

}  // namespace
}  // namespace vvt::linalg
