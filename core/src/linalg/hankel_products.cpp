#include "vvt/linalg/hankel_products.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vvt/error.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define VVT_X86_KERNELS 1
#endif

namespace vvt::linalg {

namespace {

using Index = Eigen::Index;

void portable_products(const double* v, const Eigen::Ref<const Eigen::MatrixXd>& w,
                       Eigen::Ref<Eigen::MatrixXd> out) {
  using HankelMap = Eigen::Map<const Eigen::MatrixXd, Eigen::Unaligned, Eigen::OuterStride<>>;
  const HankelMap h(v, w.rows(), out.rows(), Eigen::OuterStride<>(1));  // columns overlap
  out.noalias() += h.transpose() * w;
}

#ifdef VVT_X86_KERNELS

// The AVX2 kernel vectorises over the output rows i (four lags per register): for each sample j
// one unaligned load of v(i + j .. i + j + 3) serves every column, and each column's w(j, c) is one
// broadcast, so there is no horizontal sum and no packing. Blocks of Rows x C accumulators stay in
// registers (3 x 4 = 12 of the 16); the samples run in chunks that keep W's rows in L1.
constexpr Index kSampleChunk = 512;

// Rows x C accumulators; when `partial` < 4 the last vector covers only that many rows (masked
// loads and stores: no access beyond the end of v or out).
template <int Vectors, int C>
__attribute__((target("avx2,fma"))) void avx2_block(const double* v, const double* w, Index ldw,
                                                    Index n, double* out, Index ldo, int partial) {
  const __m256i mask = _mm256_setr_epi64x(0 < partial ? -1 : 0, 1 < partial ? -1 : 0,
                                          2 < partial ? -1 : 0, 3 < partial ? -1 : 0);
  constexpr int last = Vectors - 1;
  __m256d acc[C][Vectors];
#pragma GCC unroll 4
  for (int c = 0; c < C; ++c) {
#pragma GCC unroll 4
    for (int k = 0; k < Vectors; ++k) acc[c][k] = _mm256_setzero_pd();
  }
  for (Index j = 0; j < n; ++j) {
    __m256d a[Vectors];
#pragma GCC unroll 4
    for (int k = 0; k < last; ++k) a[k] = _mm256_loadu_pd(v + j + 4 * k);
    a[last] = partial == 4 ? _mm256_loadu_pd(v + j + 4 * last)
                           : _mm256_maskload_pd(v + j + 4 * last, mask);
#pragma GCC unroll 4
    for (int c = 0; c < C; ++c) {
      const __m256d b = _mm256_broadcast_sd(w + c * ldw + j);
#pragma GCC unroll 4
      for (int k = 0; k < Vectors; ++k) acc[c][k] = _mm256_fmadd_pd(a[k], b, acc[c][k]);
    }
  }
#pragma GCC unroll 4
  for (int c = 0; c < C; ++c) {
#pragma GCC unroll 4
    for (int k = 0; k < last; ++k) {
      double* o = out + c * ldo + 4 * k;
      _mm256_storeu_pd(o, _mm256_add_pd(_mm256_loadu_pd(o), acc[c][k]));
    }
    double* o = out + c * ldo + 4 * last;
    _mm256_maskstore_pd(o, mask, _mm256_add_pd(_mm256_maskload_pd(o, mask), acc[c][last]));
  }
}

template <int Vectors>
void avx2_block_columns(int columns, const double* v, const double* w, Index ldw, Index n,
                        double* out, Index ldo, int partial) {
  switch (columns) {
    case 1:
      avx2_block<Vectors, 1>(v, w, ldw, n, out, ldo, partial);
      break;
    case 2:
      avx2_block<Vectors, 2>(v, w, ldw, n, out, ldo, partial);
      break;
    case 3:
      avx2_block<Vectors, 3>(v, w, ldw, n, out, ldo, partial);
      break;
    default:
      avx2_block<Vectors, 4>(v, w, ldw, n, out, ldo, partial);
      break;
  }
}

void avx2_products(const double* v, const Eigen::Ref<const Eigen::MatrixXd>& w,
                   Eigen::Ref<Eigen::MatrixXd> out) {
  const Index rows = out.rows(), cols = out.cols(), n = w.rows();
  const Index ldw = w.outerStride(), ldo = out.outerStride();
  for (Index j0 = 0; j0 < n; j0 += kSampleChunk) {
    const Index len = std::min(kSampleChunk, n - j0);
    for (Index c0 = 0; c0 < cols; c0 += 4) {
      const int cc = static_cast<int>(std::min<Index>(4, cols - c0));
      const double* wc = w.data() + c0 * ldw + j0;
      double* oc = out.data() + c0 * ldo;
      Index i = 0;
      for (; i + 12 <= rows; i += 12) {
        avx2_block_columns<3>(cc, v + j0 + i, wc, ldw, len, oc + i, ldo, 4);
      }
      // 1 .. 11 rows left: one block of up to three vectors, the last one masked.
      const Index left = rows - i;
      if (left == 0) continue;
      const int partial = static_cast<int>((left - 1) % 4 + 1);
      switch ((left + 3) / 4) {
        case 1:
          avx2_block_columns<1>(cc, v + j0 + i, wc, ldw, len, oc + i, ldo, partial);
          break;
        case 2:
          avx2_block_columns<2>(cc, v + j0 + i, wc, ldw, len, oc + i, ldo, partial);
          break;
        default:
          avx2_block_columns<3>(cc, v + j0 + i, wc, ldw, len, oc + i, ldo, partial);
          break;
      }
    }
  }
}

bool processor_has_avx2_fma() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}

#else

bool processor_has_avx2_fma() {
  return false;
}

#endif

}  // namespace

KernelPath best_kernel_path() {
  return processor_has_avx2_fma() ? KernelPath::avx2_fma : KernelPath::portable;
}

const char* to_string(KernelPath path) {
  return path == KernelPath::avx2_fma ? "avx2_fma" : "portable";
}

void add_hankel_products(Eigen::Ref<const Eigen::VectorXd> v, Eigen::Ref<const Eigen::MatrixXd> w,
                         Eigen::Ref<Eigen::MatrixXd> out, KernelPath path) {
  if (out.cols() != w.cols()) {
    throw InvalidArgument("add_hankel_products: out has " + std::to_string(out.cols()) +
                          " columns, w has " + std::to_string(w.cols()));
  }
  if (out.rows() == 0 || w.rows() == 0 || w.cols() == 0) return;
  if (v.size() < w.rows() + out.rows() - 1) {
    throw InvalidArgument("add_hankel_products: v has " + std::to_string(v.size()) +
                          " values, needs " + std::to_string(w.rows() + out.rows() - 1));
  }
  if (path == KernelPath::avx2_fma && !processor_has_avx2_fma()) {
    throw InvalidArgument("add_hankel_products: this processor has no AVX2 + FMA");
  }
#ifdef VVT_X86_KERNELS
  if (path == KernelPath::avx2_fma) {
    avx2_products(v.data(), w, out);
    return;
  }
#endif
  portable_products(v.data(), w, out);
}

void add_hankel_sums(Eigen::Ref<const Eigen::VectorXd> v, Eigen::Index n,
                     Eigen::Ref<Eigen::VectorXd> out) {
  if (n < 1 || out.size() == 0) return;
  if (v.size() < n + out.size() - 1) {
    throw InvalidArgument("add_hankel_sums: v has " + std::to_string(v.size()) + " values, needs " +
                          std::to_string(n + out.size() - 1));
  }
  // Neumaier's compensated sum: the window slides by adding one value and removing one, so the
  // rounding of all earlier windows would otherwise accumulate.
  double sum = 0.0, compensation = 0.0;
  const auto add = [&](double x) {
    const double t = sum + x;
    compensation += std::abs(sum) >= std::abs(x) ? (sum - t) + x : (x - t) + sum;
    sum = t;
  };
  for (Index j = 0; j < n; ++j) add(v(j));
  out(0) += sum + compensation;
  for (Index i = 1; i < out.size(); ++i) {
    add(v(i + n - 1));
    add(-v(i - 1));
    out(i) += sum + compensation;
  }
}

}  // namespace vvt::linalg
