#include "fusion/covariance_kernels.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstddef>
#include <cstring>
#include <utility>

// The AVX2 + FMA build of each kernel is a function with the target attribute; the loops
// are one template, inlined into both builds. This file is compiled with
// -ffp-contract=fast (fusion/CMakeLists.txt) so that the AVX2 build's multiply-adds fuse.
// NOLINTBEGIN(cppcoreguidelines-macro-usage): it selects code before compilation
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define TWINSPIN_KERNELS_AVX2 1
#else
#define TWINSPIN_KERNELS_AVX2 0
#endif
// NOLINTEND(cppcoreguidelines-macro-usage)

namespace twinspin::kernels {
namespace {

using state::kNF;

// Four doubles, loaded and stored unaligned: one register with AVX, two in the baseline
// build. Taken and given by reference only (a 32-byte vector by value changes the ABI
// between the builds).
using Pack = double __attribute__((vector_size(32)));
constexpr int kLanes = 4;

// The offset of entry (row, col) of a column-major matrix with leading dimension ld.
constexpr std::ptrdiff_t at(int row, int col, int ld = kNF) { return std::ptrdiff_t{col} * ld + row; }

[[gnu::always_inline]] inline void load(Pack& v, const double* p) { std::memcpy(&v, p, sizeof v); }
[[gnu::always_inline]] inline void store(double* p, const Pack& v) { std::memcpy(p, &v, sizeof v); }

// P and Nt column-major kNF x kNF and kNF x n; A(i, c) = A[c lda + i] (lda = kMaxDynRows
// for A_rows, 1 for a vector): A(i0 .. i0 + K - 1, c) are contiguous.

// Rows r .. r + kLanes W - 1 of Nt's columns i0 .. i0 + K - 1: every live column of P is
// loaded once and multiplied by K entries of A.
template <int K, int W>
[[gnu::always_inline]] inline void product_block(const double* P, const double* A, int lda, int i0, int r,
                                                 const LiveStates& live, double* Nt) {
  Pack acc[K][W] = {};
  for (int b = 0; b < live.n; ++b) {
    for (int c = live.begin[b]; c < live.end[b]; ++c) {
      Pack p[W];
#pragma GCC unroll 8
      for (int w = 0; w < W; ++w) load(p[w], P + at(r + kLanes * w, c));
      const double* a = A + at(i0, c, lda);
#pragma GCC unroll 8
      for (int k = 0; k < K; ++k) {
        const double s = a[k];
#pragma GCC unroll 8
        for (int w = 0; w < W; ++w) acc[k][w] += p[w] * s;
      }
    }
  }
#pragma GCC unroll 8
  for (int k = 0; k < K; ++k) {
#pragma GCC unroll 8
    for (int w = 0; w < W; ++w) store(Nt + at(r + kLanes * w, i0 + k), acc[k][w]);
  }
}

// One row r of the same (the rows left after the blocks of kLanes).
template <int K>
[[gnu::always_inline]] inline void product_row(const double* P, const double* A, int lda, int i0, int r,
                                               const LiveStates& live, double* Nt) {
  double acc[K] = {};
  for (int b = 0; b < live.n; ++b) {
    for (int c = live.begin[b]; c < live.end[b]; ++c) {
      const double p = P[at(r, c)];
      const double* a = A + at(i0, c, lda);
#pragma GCC unroll 8
      for (int k = 0; k < K; ++k) acc[k] += p * a[k];
    }
  }
#pragma GCC unroll 8
  for (int k = 0; k < K; ++k) Nt[at(r, i0 + k)] = acc[k];
}

// Columns i0 .. i0 + K - 1 of Nt over the live rows, W packs of rows at a time.
template <int K, int W>
[[gnu::always_inline]] inline void product_pass(const double* P, const double* A, int lda, int i0,
                                                const LiveStates& live, double* Nt) {
  for (int a = 0; a < live.n; ++a) {
    const int end = live.end[a];
    int r = live.begin[a];
    for (; r + kLanes * W <= end; r += kLanes * W) product_block<K, W>(P, A, lda, i0, r, live, Nt);
    if constexpr (W > 1)
      for (; r + kLanes <= end; r += kLanes) product_block<K, 1>(P, A, lda, i0, r, live, Nt);
    for (; r < end; ++r) product_row<K>(P, A, lda, i0, r, live, Nt);
  }
}

// product_pass<k, W> for the k among Ks.
template <int W, int... Ks>
[[gnu::always_inline]] inline void product_pass_of(int k, const double* P, const double* A, int i0,
                                                   const LiveStates& live, double* Nt,
                                                   std::integer_sequence<int, Ks...> /*ks*/) {
  (void)((k == Ks && (product_pass<Ks, W>(P, A, kMaxDynRows, i0, live, Nt), true)) || ...);
}

// W packs of rows per block: the accumulators (K W packs), W loads of P and a broadcast
// fit the 16 vector registers of either build for K <= 5.
template <int W>
[[gnu::always_inline]] inline void rows_product_loops(const double* P, const double* A, int n, const LiveStates& live,
                                                      double* Nt) {
  std::memset(Nt, 0, sizeof(double) * kNF * static_cast<std::size_t>(n));
  // Groups of rows of A: 5 = 5, 7 = 4 + 3, 6 = 4 + 2.
  for (int i0 = 0; i0 < n;) {
    const int k = n - i0 == 5 ? 5 : std::min(n - i0, 4);
    product_pass_of<W>(k, P, A, i0, live, Nt, std::integer_sequence<int, 1, 2, 3, 4, 5>{});
    i0 += k;
  }
}

// One vector: more rows per block, as only W loads of P and one broadcast share a column.
template <int W>
[[gnu::always_inline]] inline void vector_product_loops(const double* P, const double* v, const LiveStates& live,
                                                        double* out) {
  std::memset(out, 0, sizeof(double) * kNF);
  product_pass<1, W>(P, v, 1, 0, live, out);
}

// col[start .. start + len) += sum_k coef[k] c[k][start ..]: one load and store of P per
// K multiply-adds.
template <int K>
[[gnu::always_inline]] inline void rank_segment(double* col, const double* const* c, const double* coef, int start,
                                                int len) {
  const int end = start + len;
  int r = start;
  for (; r + kLanes <= end; r += kLanes) {
    Pack p;
    load(p, col + r);
#pragma GCC unroll 8
    for (int k = 0; k < K; ++k) {
      Pack ck;
      load(ck, c[k] + r);
      p += ck * coef[k];
    }
    store(col + r, p);
  }
  for (; r < end; ++r) {
    double p = col[r];
#pragma GCC unroll 8
    for (int k = 0; k < K; ++k) p += c[k][r] * coef[k];
    col[r] = p;
  }
}

// P += sum_k alpha[k] c[k] c[k]^T on the live lower triangle, column by column. Column j's
// segment starts at the pack of its range that holds row j, so every column has the same
// packs and tail; the rows above j it also changes are upper-triangle entries, which
// the caller mirrors from the lower triangle afterwards.
template <int K>
[[gnu::always_inline]] inline void lower_rank_loops(double* P, const double* const* c, const double* alpha,
                                                    const LiveStates& live) {
  const double* cl[K];
#pragma GCC unroll 8
  for (int k = 0; k < K; ++k) cl[k] = c[k];
  for (int a = 0; a < live.n; ++a) {
    for (int j = live.begin[a]; j < live.end[a]; ++j) {
      double coef[K];
#pragma GCC unroll 8
      for (int k = 0; k < K; ++k) coef[k] = alpha[k] * cl[k][j];
      double* col = P + at(0, j);
      const int start = j - (j - live.begin[a]) % kLanes;
      rank_segment<K>(col, cl, coef, start, live.end[a] - start);
      for (int b = a + 1; b < live.n; ++b) rank_segment<K>(col, cl, coef, live.begin[b], live.end[b] - live.begin[b]);
    }
  }
}

// The transpose of the 4 x 4 tile of P with columns j .. j + 3 and rows r .. r + 3 written
// to its mirror (columns r .. r + 3, rows j .. j + 3).
[[gnu::always_inline]] inline void mirror_tile(double* P, int j, int r) {
  Pack c0, c1, c2, c3;
  load(c0, P + at(r, j));
  load(c1, P + at(r, j + 1));
  load(c2, P + at(r, j + 2));
  load(c3, P + at(r, j + 3));
  const Pack t0 = __builtin_shufflevector(c0, c1, 0, 4, 2, 6);
  const Pack t1 = __builtin_shufflevector(c0, c1, 1, 5, 3, 7);
  const Pack t2 = __builtin_shufflevector(c2, c3, 0, 4, 2, 6);
  const Pack t3 = __builtin_shufflevector(c2, c3, 1, 5, 3, 7);
  const Pack r0 = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
  const Pack r1 = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
  const Pack r2 = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
  const Pack r3 = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
  store(P + at(j, r), r0);
  store(P + at(j, r + 1), r1);
  store(P + at(j, r + 2), r2);
  store(P + at(j, r + 3), r3);
}

// P(j, r) = P(r, j) for the live r > j, in tiles of 4 x 4 where they fit.
[[gnu::always_inline]] inline void mirror_loops(double* P, const LiveStates& live) {
  const auto mirror = [P](int j, int r) { P[at(j, r)] = P[at(r, j)]; };
  for (int a = 0; a < live.n; ++a) {
    const int ea = live.end[a];
    int j = live.begin[a];
    for (; j + kLanes <= ea; j += kLanes) {
      for (int w = 0; w < kLanes; ++w)
        for (int r = j + w + 1; r < j + kLanes; ++r) mirror(j + w, r);
      for (int b = a; b < live.n; ++b) {
        const int eb = live.end[b];
        int r = b == a ? j + kLanes : live.begin[b];
        for (; r + kLanes <= eb; r += kLanes) mirror_tile(P, j, r);
        for (; r < eb; ++r)
          for (int w = 0; w < kLanes; ++w) mirror(j + w, r);
      }
    }
    for (; j < ea; ++j) {
      for (int r = j + 1; r < ea; ++r) mirror(j, r);
      for (int b = a + 1; b < live.n; ++b)
        for (int r = live.begin[b]; r < live.end[b]; ++r) mirror(j, r);
    }
  }
}

[[gnu::always_inline]] inline void lower_rank_dispatch(double* P, const double* const* c, const double* alpha, int k,
                                                       const LiveStates& live) {
  switch (k) {
    case 1: lower_rank_loops<1>(P, c, alpha, live); break;
    case 2: lower_rank_loops<2>(P, c, alpha, live); break;
    default: lower_rank_loops<3>(P, c, alpha, live); break;
  }
}

// Each kernel in each build.
struct Build {
  void (*rows_product)(const double* P, const double* A, int n, const LiveStates& live, double* Nt);
  void (*vector_product)(const double* P, const double* v, const LiveStates& live, double* out);
  void (*lower_rank_update)(double* P, const double* const* c, const double* alpha, int k, const LiveStates& live);
  void (*mirror_lower)(double* P, const LiveStates& live);
};

constexpr Build kBaselineBuild{
    [](const double* P, const double* A, int n, const LiveStates& live, double* Nt) {
      rows_product_loops<1>(P, A, n, live, Nt);
    },
    [](const double* P, const double* v, const LiveStates& live, double* out) {
      vector_product_loops<2>(P, v, live, out);
    },
    [](double* P, const double* const* c, const double* alpha, int k, const LiveStates& live) {
      lower_rank_dispatch(P, c, alpha, k, live);
    },
    [](double* P, const LiveStates& live) { mirror_loops(P, live); },
};

#if TWINSPIN_KERNELS_AVX2
[[gnu::target("avx2,fma")]] void rows_product_avx2(const double* P, const double* A, int n, const LiveStates& live,
                                                   double* Nt) {
  rows_product_loops<2>(P, A, n, live, Nt);
}
[[gnu::target("avx2,fma")]] void vector_product_avx2(const double* P, const double* v, const LiveStates& live,
                                                     double* out) {
  vector_product_loops<4>(P, v, live, out);
}
[[gnu::target("avx2,fma")]] void lower_rank_update_avx2(double* P, const double* const* c, const double* alpha, int k,
                                                        const LiveStates& live) {
  lower_rank_dispatch(P, c, alpha, k, live);
}
[[gnu::target("avx2,fma")]] void mirror_lower_avx2(double* P, const LiveStates& live) { mirror_loops(P, live); }
constexpr Build kAvx2Build{rows_product_avx2, vector_product_avx2, lower_rank_update_avx2, mirror_lower_avx2};
#endif

const Build& build(Isa isa) {
  assert(supported(isa));
#if TWINSPIN_KERNELS_AVX2
  if (isa == Isa::kAvx2Fma) return kAvx2Build;
#else
  (void)isa;
#endif
  return kBaselineBuild;
}

}  // namespace

bool supported(Isa isa) {
  if (isa == Isa::kBaseline) return true;
#if TWINSPIN_KERNELS_AVX2
  __builtin_cpu_init();
  // libgcc's and compiler-rt's checks include the operating system's saving of the AVX state.
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

Isa selected() {
  static const Isa isa = supported(Isa::kAvx2Fma) ? Isa::kAvx2Fma : Isa::kBaseline;
  return isa;
}

const char* name(Isa isa) { return isa == Isa::kAvx2Fma ? "avx2+fma" : "baseline"; }

void rows_product(const FilterMat& P, const DynRowsMat& A, int n, const LiveStates& live, DynColsMat& Nt, Isa isa) {
  assert(n >= 1 && n <= kMaxDynRows);
  build(isa).rows_product(P.data(), A.data(), n, live, Nt.data());
}

void live_product(const FilterMat& P, const FilterVec& v, const LiveStates& live, FilterVec& out, Isa isa) {
  build(isa).vector_product(P.data(), v.data(), live, out.data());
}

void lower_rank_update(FilterMat& P, std::span<const FilterVec> c, std::span<const double> alpha,
                       const LiveStates& live, Isa isa) {
  assert(!c.empty() && c.size() <= kMaxRankUpdate && alpha.size() == c.size());
  std::array<const double*, kMaxRankUpdate> cs{};
  for (std::size_t k = 0; k < c.size(); ++k) cs.at(k) = c[k].data();
  build(isa).lower_rank_update(P.data(), cs.data(), alpha.data(), static_cast<int>(c.size()), live);
}

void mirror_lower(FilterMat& P, const LiveStates& live, Isa isa) { build(isa).mirror_lower(P.data(), live); }

}  // namespace twinspin::kernels
