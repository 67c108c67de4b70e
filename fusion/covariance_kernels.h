// The filter's covariance loops that dominate a step's cost (docs/filter.md, "Cost"), each
// built twice: for the baseline x86-64 (SSE2) and for AVX2 + FMA, chosen once at run time
// from the CPU. The Release build targets the baseline so that it runs on any x86-64; on
// this project's machines the AVX2 build of the prediction's products is what keeps the
// bank of 16 above 200x real time (docs/bank.md). The two differ only in rounding (a fused
// multiply-add rounds once). Every kernel works over the live states (ErrorFilter::live()):
// the inactive ones have zero rows and columns in P, so skipping them is exact and a step
// costs what the live states alone do.
#pragma once

#include <cstddef>
#include <span>

#include <Eigen/Core>

#include "fusion/state_layout.h"

namespace twinspin {

/// The most rows of Phi that differ from I in one step (ErrorFilter's A_rows).
inline constexpr int kMaxDynRows = 7;
using DynRowsMat = Eigen::Matrix<double, kMaxDynRows, state::kNF>;
using DynColsMat = Eigen::Matrix<double, state::kNF, kMaxDynRows>;

namespace kernels {

enum class Isa { kBaseline, kAvx2Fma };

/// Whether this CPU runs the build `isa` (the baseline always).
[[nodiscard]] bool supported(Isa isa);
/// The build the kernels use unless told: the fastest this CPU runs.
[[nodiscard]] Isa selected();
[[nodiscard]] const char* name(Isa isa);

/// Nt.col(i) = P A.row(i)^T for i < n (1..kMaxDynRows), over the live states: the rows of
/// Nt outside them are zero, P's entries outside them are not read. Columns n.. of Nt are
/// left as they are. P is read once per group of up to five rows of A.
void rows_product(const FilterMat& P, const DynRowsMat& A, int n, const LiveStates& live, DynColsMat& Nt,
                  Isa isa = selected());

/// out = P v over the live states (zero elsewhere; P's other entries are not read).
void live_product(const FilterMat& P, const FilterVec& v, const LiveStates& live, FilterVec& out, Isa isa = selected());

/// The most terms of one lower_rank_update.
inline constexpr std::size_t kMaxRankUpdate = 3;

/// P += sum_k alpha[k] c[k] c[k]^T (1..kMaxRankUpdate terms) on the lower triangle of the
/// live states: P(r, j) with r >= j, both live. Some of the live upper triangle is changed
/// too (the update's packs of four rows); mirror_lower() then makes P symmetric. P's
/// entries outside the live states are not read or written.
void lower_rank_update(FilterMat& P, std::span<const FilterVec> c, std::span<const double> alpha,
                       const LiveStates& live, Isa isa = selected());

/// P(j, r) = P(r, j) for the live r > j: the upper triangle of the live states copied from
/// the lower one.
void mirror_lower(FilterMat& P, const LiveStates& live, Isa isa = selected());

}  // namespace kernels
}  // namespace twinspin
