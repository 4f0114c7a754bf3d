#pragma once
// The vector kernels of the fluid's pair loops, chosen at run time (core::simd_level(),
// FSI_SIMD). Private to the fluid library.
//
// Each kernel handles the pairs or weights of one row (or of a queue of them) and is called
// from the OpenMP loops: the target attributes of the wide versions (simd_kernels.cpp) apply
// to these functions, not to the outlined bodies of the parallel loops. The dispatchers below
// are inline and take the level read once per pass: at the SSE2 level (and for kernels
// without a wide version at a level) the caller inlines the scalar body, the code of the
// loops before these kernels. Every lane of a wide version does the operations of the scalar
// (Eigen) expressions in the same order, without contraction into fused multiply-adds
// (simd_kernels.cpp is compiled with -ffp-contract=off): all levels give the same bits.
//
// What each level runs (docs/performance.md, "Run-time SIMD kernels"):
//   kernel_weights   AVX2 4 lanes, AVX-512 8 lanes (the polynomial exp, auto-vectorised)
//   row_pair_forces  AVX2 and AVX-512 (VL, 32 registers): 4 pairs per instruction, intrinsics
//   test_pairs       AVX-512: 8 candidate pairs, vcompress
//   count_listed,
//   write_row        AVX-512: 8 candidates, flag gathers, vcompress

#include "fsi/core/kernel.hpp"
#include "fsi/core/neighbour_search.hpp"
#include "fsi/core/simd_level.hpp"
#include "fsi/core/types.hpp"
#include "pair_forces.hpp"

#include <cstdint>

namespace fsi::fluid::simd {

using core::SimdLevel;

// ---- scalar bodies (the baseline) ----

// w[t] = kernel.value_squared_in_support(r2[t]) for t < n.
[[gnu::always_inline]] inline void kernel_weights_scalar(const core::GaussianKernel& kernel,
                                                         const double* r2, double* w, Index n) {
#pragma omp simd
    for (Index t = 0; t < n; ++t) {
        w[t] = kernel.value_squared_in_support(r2[t]);
    }
}

// The pair test of the filter for the candidate pairs u in [u0, u1), u1 - u0 <= kTestChunk, of
// the row at xi: r2 = core::squared_distance(x[neighbour[u]], xi), keep = (r2 < support2) &
// kinds, listed[u] = keep, and the kept u appended to row_listed and queue_pair, their r2 to
// queue_r2 (each array from its element 0, with room for u1 - u0 entries; the entries past the
// kept ones are unspecified). Returns the number kept. Branch-free: the cursor advances by the
// test.
inline constexpr Index kTestChunk = 64;
inline Index test_pairs_scalar(const Vec* x, const Index* neighbour, Index u0, Index u1,
                               const Vec& xi, double support2, bool kinds, std::uint8_t* listed,
                               Index* row_listed, Index* queue_pair, double* queue_r2) {
    Index kept = 0;
    for (Index u = u0; u < u1; ++u) {
        const double r2 = core::squared_distance(x[neighbour[u]], xi);
        const bool keep = (r2 < support2) & kinds;
        listed[u] = keep;
        row_listed[kept] = u;
        queue_pair[kept] = u;
        queue_r2[kept] = r2;
        kept += keep;
    }
    return kept;
}

// The rows of the filter's lists, for the candidates c in [c0, c1) of a row, each with its pair
// p = pair_of[c] (kUpperEnd bit included; mask = kUpperEnd - 1) and the pair's flag
// listed[p & mask]. listed must have 3 readable bytes past its last flag (the AVX-512 versions
// read the flags as 4-byte words).
// count_listed: the number of listed candidates.
inline Index count_listed_scalar(const Index* pair_of, Index c0, Index c1,
                                 const std::uint8_t* listed, Index mask) {
    Index count = 0;
    for (Index c = c0; c < c1; ++c) {
        count += listed[pair_of[c] & mask];
    }
    return count;
}

// write_row: the listed candidates in order: indices[t] = candidate[c], w[t] =
// pair_weight[p & mask], of_entry[t] = p; returns their number. Chunks of the candidates
// compacted in a stack buffer (branch-free), then written.
inline Index write_row_scalar(const Index* candidate, const Index* pair_of, Index c0, Index c1,
                              const std::uint8_t* listed, Index mask, const double* pair_weight,
                              Index* indices, double* w, Index* of_entry) {
    constexpr Index kChunk = 64;
    Index q = 0;
    for (Index b0 = c0; b0 < c1; b0 += kChunk) {
        const Index b1 = b0 + kChunk < c1 ? b0 + kChunk : c1;
        Index kept[kChunk];
        Index m = 0;
        for (Index c = b0; c < b1; ++c) {
            kept[m] = c;
            m += listed[pair_of[c] & mask];
        }
        for (Index t = 0; t < m; ++t) {
            const Index p = pair_of[kept[t]];
            indices[q + t] = candidate[kept[t]];
            w[q + t] = pair_weight[p & mask];
            of_entry[q + t] = p;
        }
        q += m;
    }
    return q;
}

// The plain pair forces of row i: for t < n, with u = pairs[t] and k = neighbour[u],
// force[u] = detail::plain_pair_force<kArtificialViscosity, kLaplacian>(d, i, k, x_k - x_i,
// weight[u]).
template <bool kArtificialViscosity, bool kLaplacian>
inline void row_pair_forces_scalar(const detail::PlainPairData& d, Index i, const Index* pairs,
                                   Index n, const Index* neighbour, const double* weight,
                                   Vec* force) {
    const Vec xi = d.x[i];
    for (Index t = 0; t < n; ++t) {
        const Index u = pairs[t];
        const Index k = neighbour[u];
        force[u] = detail::plain_pair_force<kArtificialViscosity, kLaplacian>(d, i, k, d.x[k] - xi,
                                                                              weight[u]);
    }
}

// ---- wide versions (simd_kernels.cpp; call only at a level the CPU supports) ----
// Declared with the target attributes of their definitions: in C++ GCC takes declarations
// with different target attributes for different versions of a function.
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__)) && FSI_DIM == 2
#define FSI_WIDE_KERNELS 1
#define FSI_TARGET_AVX2 __attribute__((target("avx2,fma")))
#define FSI_TARGET_AVX512                                                                          \
    __attribute__((target("avx512f,avx512dq,avx512vl,avx2,fma,prefer-vector-width=512")))
#else
// Elsewhere every level runs the scalar bodies (the declarations below are never called).
#define FSI_WIDE_KERNELS 0
#define FSI_TARGET_AVX2
#define FSI_TARGET_AVX512
#endif
inline constexpr bool kWideKernels = FSI_WIDE_KERNELS != 0;

FSI_TARGET_AVX2 void kernel_weights_avx2(const core::GaussianKernel& kernel, const double* r2,
                                         double* w, Index n);
FSI_TARGET_AVX512 void kernel_weights_avx512(const core::GaussianKernel& kernel, const double* r2,
                                             double* w, Index n);
FSI_TARGET_AVX512 Index test_pairs_avx512(const Vec* x, const Index* neighbour, Index u0, Index u1,
                                          const Vec& xi, double support2, bool kinds,
                                          std::uint8_t* listed, Index* row_listed,
                                          Index* queue_pair, double* queue_r2);
FSI_TARGET_AVX512 Index count_listed_avx512(const Index* pair_of, Index c0, Index c1,
                                            const std::uint8_t* listed, Index mask);
FSI_TARGET_AVX512 Index write_row_avx512(const Index* candidate, const Index* pair_of, Index c0,
                                         Index c1, const std::uint8_t* listed, Index mask,
                                         const double* pair_weight, Index* indices, double* w,
                                         Index* of_entry);
template <bool kArtificialViscosity, bool kLaplacian>
FSI_TARGET_AVX2 void row_pair_forces_avx2(const detail::PlainPairData& d, Index i,
                                          const Index* pairs, Index n, const Index* neighbour,
                                          const double* weight, Vec* force);
template <bool kArtificialViscosity, bool kLaplacian>
FSI_TARGET_AVX512 void row_pair_forces_avx512(const detail::PlainPairData& d, Index i,
                                              const Index* pairs, Index n, const Index* neighbour,
                                              const double* weight, Vec* force);

// ---- dispatch ----

inline void kernel_weights(SimdLevel level, const core::GaussianKernel& kernel, const double* r2,
                           double* w, Index n) {
    if (kWideKernels && level == SimdLevel::avx512) {
        kernel_weights_avx512(kernel, r2, w, n);
    } else if (kWideKernels && level == SimdLevel::avx2) {
        kernel_weights_avx2(kernel, r2, w, n);
    } else {
        kernel_weights_scalar(kernel, r2, w, n);
    }
}

inline Index test_pairs(SimdLevel level, const Vec* x, const Index* neighbour, Index u0, Index u1,
                        const Vec& xi, double support2, bool kinds, std::uint8_t* listed,
                        Index* row_listed, Index* queue_pair, double* queue_r2) {
    if (kWideKernels && level == SimdLevel::avx512) {
        return test_pairs_avx512(x, neighbour, u0, u1, xi, support2, kinds, listed, row_listed,
                                 queue_pair, queue_r2);
    }
    return test_pairs_scalar(x, neighbour, u0, u1, xi, support2, kinds, listed, row_listed,
                             queue_pair, queue_r2);
}

inline Index count_listed(SimdLevel level, const Index* pair_of, Index c0, Index c1,
                          const std::uint8_t* listed, Index mask) {
    if (kWideKernels && level == SimdLevel::avx512) {
        return count_listed_avx512(pair_of, c0, c1, listed, mask);
    }
    return count_listed_scalar(pair_of, c0, c1, listed, mask);
}

inline Index write_row(SimdLevel level, const Index* candidate, const Index* pair_of, Index c0,
                       Index c1, const std::uint8_t* listed, Index mask, const double* pair_weight,
                       Index* indices, double* w, Index* of_entry) {
    if (kWideKernels && level == SimdLevel::avx512) {
        return write_row_avx512(candidate, pair_of, c0, c1, listed, mask, pair_weight, indices, w,
                                of_entry);
    }
    return write_row_scalar(candidate, pair_of, c0, c1, listed, mask, pair_weight, indices, w,
                            of_entry);
}

template <bool kArtificialViscosity, bool kLaplacian>
inline void row_pair_forces(SimdLevel level, const detail::PlainPairData& d, Index i,
                            const Index* pairs, Index n, const Index* neighbour,
                            const double* weight, Vec* force) {
    if (kWideKernels && level == SimdLevel::avx512) {
        row_pair_forces_avx512<kArtificialViscosity, kLaplacian>(d, i, pairs, n, neighbour, weight,
                                                                 force);
    } else if (kWideKernels && level == SimdLevel::avx2) {
        row_pair_forces_avx2<kArtificialViscosity, kLaplacian>(d, i, pairs, n, neighbour, weight,
                                                               force);
    } else {
        row_pair_forces_scalar<kArtificialViscosity, kLaplacian>(d, i, pairs, n, neighbour, weight,
                                                                 force);
    }
}

} // namespace fsi::fluid::simd
