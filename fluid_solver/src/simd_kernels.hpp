#pragma once
// The vector kernels of the fluid's pair loops, chosen at run time (core::simd_level(),
// FSI_SIMD). Private to the fluid library.
//
// Each kernel handles the pairs or weights of one row (or of a block of them) and is called
// from the OpenMP loops: the target attributes of the wide versions (simd_kernels.cpp) apply
// to these functions, not to the outlined bodies of the parallel loops. The callers read the
// level once per pass (masked_kernel_weights below; the momentum pass chooses its row kernel
// once per sweep); at the SSE2 level they inline the scalar body, the code of the loops before
// these kernels. Every lane of a wide version does the operations of the scalar (Eigen)
// expressions in the same order, without contraction into fused multiply-adds
// (simd_kernels.cpp is compiled with -ffp-contract=off): all levels give the same bits.
// Not in a -march=native build (FSI_NATIVE): there the scalar bodies, compiled with the
// callers' flags, contract into FMA and the levels differ in the last bits.
//
// What each level runs (docs/performance.md, "Run-time SIMD kernels"):
//   masked_kernel_weights  AVX2 4 lanes, AVX-512 8 lanes (polynomial exp, auto-vectorised)
//   row_pair_forces        AVX2 and AVX-512 (VL, 32 registers): 4 pairs per instruction, intrinsics
// (AVX-512 versions of the filter's pair test and row writing, with vcompress and gathers of
// the flags, were measured and not kept: no gain, or 20 % slower steps.)

#include "fsi/core/kernel.hpp"
#include "fsi/core/simd_level.hpp"
#include "fsi/core/types.hpp"
#include "pair_forces.hpp"

#include <cstdint>

namespace fsi::fluid::simd {

using core::SimdLevel;

// ---- scalar bodies (the baseline) ----

// The weights of pairs at r2[t] from a Verlet list: w[t] = kernel.value_squared_in_support(r2[t])
// within the support (r2[t] < support2; inside[t] = 1), 0 beyond it (inside[t] = 0). w may be
// r2 (in place).
[[gnu::always_inline]] inline void masked_kernel_weights_scalar(const core::GaussianKernel& kernel,
                                                                double support2, const double* r2,
                                                                double* w, std::uint8_t* inside,
                                                                Index n) {
    for (Index t = 0; t < n; ++t) {
        inside[t] = r2[t] < support2;
    }
#pragma omp simd
    for (Index t = 0; t < n; ++t) {
        const double value = kernel.value_squared_in_support(r2[t]);
        w[t] = r2[t] < support2 ? value : 0.0;
    }
}

// The plain pair forces of row i, its pairs u in [first, first + n): with k = neighbour[u],
// force[u] = detail::plain_pair_force<kArtificialViscosity, kLaplacian>(d, i, k, x_k - x_i,
// weight[u]).
template <bool kArtificialViscosity, bool kLaplacian>
inline void row_pair_forces_scalar(const detail::PlainPairData& d, Index i, Index first, Index n,
                                   const Index* neighbour, const double* weight, Vec* force) {
    const Vec xi = d.x[i];
    for (Index u = first; u < first + n; ++u) {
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

FSI_TARGET_AVX2 void masked_kernel_weights_avx2(const core::GaussianKernel& kernel, double support2,
                                                const double* r2, double* w, std::uint8_t* inside,
                                                Index n);
FSI_TARGET_AVX512 void masked_kernel_weights_avx512(const core::GaussianKernel& kernel,
                                                    double support2, const double* r2, double* w,
                                                    std::uint8_t* inside, Index n);
template <bool kArtificialViscosity, bool kLaplacian>
FSI_TARGET_AVX2 void row_pair_forces_avx2(const detail::PlainPairData& d, Index i, Index first,
                                          Index n, const Index* neighbour, const double* weight,
                                          Vec* force);
template <bool kArtificialViscosity, bool kLaplacian>
FSI_TARGET_AVX512 void row_pair_forces_avx512(const detail::PlainPairData& d, Index i, Index first,
                                              Index n, const Index* neighbour, const double* weight,
                                              Vec* force);

// ---- dispatch ----

inline void masked_kernel_weights(SimdLevel level, const core::GaussianKernel& kernel,
                                  double support2, const double* r2, double* w,
                                  std::uint8_t* inside, Index n) {
    if (kWideKernels && level == SimdLevel::avx512) {
        masked_kernel_weights_avx512(kernel, support2, r2, w, inside, n);
    } else if (kWideKernels && level == SimdLevel::avx2) {
        masked_kernel_weights_avx2(kernel, support2, r2, w, inside, n);
    } else {
        masked_kernel_weights_scalar(kernel, support2, r2, w, inside, n);
    }
}

} // namespace fsi::fluid::simd
