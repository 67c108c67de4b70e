// The covariance kernels (fusion/covariance_kernels.h) in each build this CPU runs, against
// straightforward loops over the live states: the products, the rank update of the lower
// triangle and its mirror, and that nothing outside the live states is read or written.
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/covariance_kernels.h"

namespace twinspin {
namespace {

using kernels::Isa;
using state::kNF;

// The layouts ErrorFilter::live() gives (rig states on / off, aided or not), and ranges
// whose lengths are no multiple of four at both ends.
std::vector<LiveStates> layouts() {
  return {{{0, 0}, {state::kDV, 0}, 1},
          {{0, 0}, {kNF, 0}, 1},
          {{0, state::kPsi}, {state::kGA, state::kDV}, 2},
          {{0, state::kPsi}, {state::kGA, kNF}, 2},
          {{3, 22}, {13, 50}, 2}};
}

bool is_live(const LiveStates& live, int i) {
  for (int a = 0; a < live.n; ++a)
    if (i >= live.begin[a] && i < live.end[a]) return true;
  return false;
}

// "avx2+fma, live [0, 49), 3 rows": what a failure names.
std::string describe(Isa isa, const LiveStates& live, int count, const char* what) {
  std::ostringstream s;
  s << kernels::name(isa) << ", live";
  for (int a = 0; a < live.n; ++a) s << " [" << live.begin[a] << ", " << live.end[a] << ")";
  if (count > 0) s << ", " << count << " " << what;
  return s.str();
}

// A symmetric P with random live entries and NaN everywhere else: a kernel that reads
// outside the live states puts NaN in its result.
FilterMat random_covariance(std::mt19937_64& rng, const LiveStates& live) {
  std::normal_distribution<double> n(0.0, 1.0);
  FilterMat P;
  P.setConstant(std::numeric_limits<double>::quiet_NaN());
  for (int j = 0; j < kNF; ++j) {
    for (int r = j; r < kNF; ++r) {
      if (!is_live(live, r) || !is_live(live, j)) continue;
      P(r, j) = n(rng);
      P(j, r) = P(r, j);
    }
  }
  return P;
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

std::vector<Isa> builds() {
  std::vector<Isa> v{Isa::kBaseline};
  if (kernels::supported(Isa::kAvx2Fma)) v.push_back(Isa::kAvx2Fma);
  return v;
}

TEST(CovarianceKernels, TheBaselineIsAlwaysSupportedAndTheSelectedBuildIsSupported) {
  EXPECT_TRUE(kernels::supported(Isa::kBaseline));
  EXPECT_TRUE(kernels::supported(kernels::selected()));
  if (!kernels::supported(Isa::kAvx2Fma)) GTEST_SKIP() << "this CPU has no AVX2 + FMA: only the baseline runs here";
  EXPECT_EQ(kernels::selected(), Isa::kAvx2Fma);
}

TEST(CovarianceKernels, RowsProductIsPTimesTheRowsOverTheLiveStates) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (const Isa isa : builds()) {
    for (const LiveStates& live : layouts()) {
      const FilterMat P = random_covariance(rng, live);
      DynRowsMat A;
      for (int i = 0; i < A.size(); ++i) A.data()[i] = n(rng);
      for (int rows = 1; rows <= kMaxDynRows; ++rows) {
        SCOPED_TRACE(describe(isa, live, rows, "rows"));
        // GIVEN a result matrix holding a marker in every column
        DynColsMat Nt = DynColsMat::Constant(-7.0);
        // WHEN the first `rows` rows of A are multiplied
        kernels::rows_product(P, A, rows, live, Nt, isa);
        for (int i = 0; i < kMaxDynRows; ++i) {
          for (int r = 0; r < kNF; ++r) {
            if (i >= rows) {
              // THEN the columns after them are untouched
              EXPECT_EQ(Nt(r, i), -7.0) << "column " << i;
            } else if (!is_live(live, r)) {
              // the rows outside the live states are zero
              EXPECT_EQ(Nt(r, i), 0.0) << "row " << r;
            } else {
              // and the others are the sums over the live columns
              double want = 0.0, scale = 0.0;
              for (int c = 0; c < kNF; ++c) {
                if (!is_live(live, c)) continue;
                want += P(r, c) * A(i, c);
                scale += std::abs(P(r, c) * A(i, c));
              }
              EXPECT_NEAR(Nt(r, i), want, 1e-14 * scale) << "row " << r << ", column " << i;
            }
          }
        }
      }
    }
  }
}

TEST(CovarianceKernels, LiveProductIsPTimesTheVectorOverTheLiveStates) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> n(0.0, 1.0);
  for (const Isa isa : builds()) {
    for (const LiveStates& live : layouts()) {
      const FilterMat P = random_covariance(rng, live);
      FilterVec v;
      for (int i = 0; i < kNF; ++i) v(i) = n(rng);
      FilterVec out = FilterVec::Constant(-7.0);
      kernels::live_product(P, v, live, out, isa);
      SCOPED_TRACE(describe(isa, live, 0, ""));
      for (int r = 0; r < kNF; ++r) {
        if (!is_live(live, r)) {
          EXPECT_EQ(out(r), 0.0) << "row " << r;
          continue;
        }
        double want = 0.0, scale = 0.0;
        for (int c = 0; c < kNF; ++c) {
          if (!is_live(live, c)) continue;
          want += P(r, c) * v(c);
          scale += std::abs(P(r, c) * v(c));
        }
        EXPECT_NEAR(out(r), want, 1e-14 * scale) << "row " << r;
      }
    }
  }
}

TEST(CovarianceKernels, TheRankUpdateThenTheMirrorGiveTheSymmetricSumAndTouchOnlyTheLiveStates) {
  std::mt19937_64 rng(13);
  std::normal_distribution<double> n(0.0, 1.0);
  for (const Isa isa : builds()) {
    for (const LiveStates& live : layouts()) {
      for (std::size_t terms = 1; terms <= kernels::kMaxRankUpdate; ++terms) {
        SCOPED_TRACE(describe(isa, live, static_cast<int>(terms), "terms"));
        const FilterMat P0 = random_covariance(rng, live);
        std::vector<FilterVec> c(terms);
        std::vector<double> alpha(terms);
        for (std::size_t k = 0; k < terms; ++k) {
          for (int i = 0; i < kNF; ++i) c[k](i) = n(rng);
          alpha[k] = n(rng);
        }
        // WHEN the terms are added to the lower triangle
        FilterMat P = P0;
        kernels::lower_rank_update(P, c, alpha, live, isa);
        // THEN the live lower triangle is P0 + sum alpha c c^T
        FilterMat lower = P;
        for (int j = 0; j < kNF; ++j) {
          for (int r = j; r < kNF; ++r) {
            if (!is_live(live, r) || !is_live(live, j)) continue;
            double want = P0(r, j), scale = std::abs(P0(r, j));
            for (std::size_t k = 0; k < terms; ++k) {
              want += alpha[k] * c[k](r) * c[k](j);
              scale += std::abs(alpha[k] * c[k](r) * c[k](j));
            }
            EXPECT_NEAR(P(r, j), want, 4e-14 * scale) << "(" << r << ", " << j << ")";
          }
        }
        // AND after the mirror the live states are exactly symmetric, the lower triangle as
        // it was, and every entry outside the live states the NaN it was
        kernels::mirror_lower(P, live, isa);
        for (int j = 0; j < kNF; ++j) {
          for (int r = 0; r < kNF; ++r) {
            if (!is_live(live, r) || !is_live(live, j)) {
              EXPECT_TRUE(same_bits(P(r, j), P0(r, j))) << "(" << r << ", " << j << ")";
            } else if (r >= j) {
              EXPECT_TRUE(same_bits(P(r, j), lower(r, j))) << "(" << r << ", " << j << ")";
              EXPECT_TRUE(same_bits(P(j, r), P(r, j))) << "(" << j << ", " << r << ")";
            }
          }
        }
      }
    }
  }
}

TEST(CovarianceKernels, TheBuildsAgreeToRounding) {
  if (!kernels::supported(Isa::kAvx2Fma)) GTEST_SKIP() << "this CPU has no AVX2 + FMA: only the baseline runs here";
  std::mt19937_64 rng(14);
  std::normal_distribution<double> n(0.0, 1.0);
  const LiveStates live = layouts().front();
  const FilterMat P = random_covariance(rng, live);
  DynRowsMat A;
  for (int i = 0; i < A.size(); ++i) A.data()[i] = n(rng);
  DynColsMat a, b;
  kernels::rows_product(P, A, kMaxDynRows, live, a, Isa::kBaseline);
  kernels::rows_product(P, A, kMaxDynRows, live, b, Isa::kAvx2Fma);
  // The sums of 46 products of unit normals are O(10); the builds differ in the order of
  // the additions and in fused multiply-adds only.
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((a - b).cwiseAbs().maxCoeff(), 0.0) << "the AVX2 build should round differently somewhere";
}

}  // namespace
}  // namespace twinspin
