#include "simd_kernels.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

// Compiled with -ffp-contract=off (fluid_solver/CMakeLists.txt): the AVX2 and AVX-512
// versions have FMA instructions at hand, and a contracted a * b + c would round once instead
// of twice. The weights are the scalar loop auto-vectorised per target (`omp simd`), the other
// kernels intrinsics. No "tune=" or "arch=" in the attributes: GCC does not inline functions
// without them (the kernel's and Eigen's accessors) into functions with another tuning.
// FSI_WIDE_KERNELS and the target macros: simd_kernels.hpp.

namespace fsi::fluid::simd {

#if FSI_WIDE_KERNELS

FSI_TARGET_AVX2 void masked_kernel_weights_avx2(const core::GaussianKernel& kernel, double support2,
                                                const double* r2, double* w, std::uint8_t* inside,
                                                Index n) {
    masked_kernel_weights_scalar(kernel, support2, r2, w, inside, n);
}
FSI_TARGET_AVX512 void masked_kernel_weights_avx512(const core::GaussianKernel& kernel,
                                                    double support2, const double* r2, double* w,
                                                    std::uint8_t* inside, Index n) {
    masked_kernel_weights_scalar(kernel, support2, r2, w, inside, n);
}

namespace {

// AVX2: four pairs per instruction, written with intrinsics. The fields of the four
// neighbours are read as whole rows (a 2x2 matrix is one 32-byte load, a 2-vector half of
// one) and transposed in registers, lane j = pair j; GCC's auto-vectorised form of the same
// loop (a gather per coefficient) was slower than the Eigen loop. The operations are those of
// detail::plain_pair_force in the same order (no FMA: _mm256_mul_pd / _mm256_add_pd).

// Lanes (p0.c, p1.c, p2.c, p3.c) of the 2-vectors at p + 2 k_j, c = 0 and 1.
FSI_TARGET_AVX2 inline void load_vec4(const double* p, const Index* k, __m256d& c0, __m256d& c1) {
    const __m256d a02 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p + 2 * k[0])),
                                             _mm_loadu_pd(p + 2 * k[2]), 1);
    const __m256d a13 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p + 2 * k[1])),
                                             _mm_loadu_pd(p + 2 * k[3]), 1);
    c0 = _mm256_unpacklo_pd(a02, a13);
    c1 = _mm256_unpackhi_pd(a02, a13);
}

// The four coefficients of 2x2 matrices (column-major m00, m10, m01, m11), a matrix per lane.
struct Mat4 {
    __m256d m00;
    __m256d m10;
    __m256d m01;
    __m256d m11;
};

// Every lane: the matrix at p (a row's own).
[[gnu::always_inline]] FSI_TARGET_AVX2 inline Mat4 broadcast_mat(const double* p) {
    return {_mm256_set1_pd(p[0]), _mm256_set1_pd(p[1]), _mm256_set1_pd(p[2]), _mm256_set1_pd(p[3])};
}

// Lane j: a_j + the matrix at p + 4 k_j (the four rows transposed in registers).
[[gnu::always_inline]] FSI_TARGET_AVX2 inline Mat4 add_mat4(const Mat4& a, const double* p,
                                                            const Index* k) {
    const __m256d r0 = _mm256_loadu_pd(p + 4 * k[0]);
    const __m256d r1 = _mm256_loadu_pd(p + 4 * k[1]);
    const __m256d r2 = _mm256_loadu_pd(p + 4 * k[2]);
    const __m256d r3 = _mm256_loadu_pd(p + 4 * k[3]);
    const __m256d t0 = _mm256_unpacklo_pd(r0, r1); // p0.m00 p1.m00 p0.m01 p1.m01
    const __m256d t1 = _mm256_unpackhi_pd(r0, r1); // p0.m10 p1.m10 p0.m11 p1.m11
    const __m256d t2 = _mm256_unpacklo_pd(r2, r3);
    const __m256d t3 = _mm256_unpackhi_pd(r2, r3);
    return {_mm256_add_pd(a.m00, _mm256_permute2f128_pd(t0, t2, 0x20)),
            _mm256_add_pd(a.m10, _mm256_permute2f128_pd(t1, t3, 0x20)),
            _mm256_add_pd(a.m01, _mm256_permute2f128_pd(t0, t2, 0x31)),
            _mm256_add_pd(a.m11, _mm256_permute2f128_pd(t1, t3, 0x31))};
}

template <bool kArtificialViscosity, bool kLaplacian>
[[gnu::always_inline]] FSI_TARGET_AVX2 inline void
row_pair_forces_avx2_body(const detail::PlainPairData& d, Index i, Index first, Index n,
                          const Index* neighbour, const double* weight, Vec* force) {
    const double* const x = reinterpret_cast<const double*>(d.x);
    const double* const sigma = reinterpret_cast<const double*>(d.sigma_minv);
    const double* const minv = reinterpret_cast<const double*>(d.minv);
    const double* const cont = reinterpret_cast<const double*>(d.cont_v);
    const double* const visc = reinterpret_cast<const double*>(d.visc_v);
    double* const out = reinterpret_cast<double*>(force);
    const __m256d xi0 = _mm256_set1_pd(x[2 * i]);
    const __m256d xi1 = _mm256_set1_pd(x[2 * i + 1]);
    const Mat4 sigma_a = broadcast_mat(sigma + 4 * i);
    const Mat4 minv_a = broadcast_mat(minv + 4 * i);
    const __m256d ca0 = _mm256_set1_pd(cont[2 * i]);
    const __m256d ca1 = _mm256_set1_pd(cont[2 * i + 1]);
    const __m256d va0 = _mm256_set1_pd(visc[2 * i]);
    const __m256d va1 = _mm256_set1_pd(visc[2 * i + 1]);
    const __m256d vol_a = _mm256_set1_pd(d.vol[i]);
    const __m256d av_scale = _mm256_set1_pd(d.av_scale);
    const __m256d av_eps = _mm256_set1_pd(d.av_eps);
    const __m256d mu = _mm256_set1_pd(d.viscosity);
    const __m256d half = _mm256_set1_pd(0.5);
    const __m256d zero = _mm256_setzero_pd();
    for (Index t0 = 0; t0 < n; t0 += 4) {
        // The last group repeats its first pair in the lanes past the row (not stored).
        const Index lanes = n - t0 < 4 ? n - t0 : 4;
        Index u[4];
        Index k[4];
        for (Index j = 0; j < 4; ++j) {
            u[j] = first + t0 + (j < lanes ? j : 0);
            k[j] = neighbour[u[j]];
        }
        __m256d x0;
        __m256d x1;
        load_vec4(x, k, x0, x1);
        x0 = _mm256_sub_pd(x0, xi0);
        x1 = _mm256_sub_pd(x1, xi1);
        const Mat4 s = add_mat4(sigma_a, sigma, k);
        __m256d g0 = _mm256_add_pd(_mm256_mul_pd(s.m00, x0), _mm256_mul_pd(s.m01, x1));
        __m256d g1 = _mm256_add_pd(_mm256_mul_pd(s.m10, x0), _mm256_mul_pd(s.m11, x1));
        const Mat4 m = add_mat4(minv_a, minv, k);
        if constexpr (kArtificialViscosity) {
            __m256d c0;
            __m256d c1;
            load_vec4(cont, k, c0, c1);
            const __m256d vx = _mm256_add_pd(_mm256_mul_pd(_mm256_sub_pd(c0, ca0), x0),
                                             _mm256_mul_pd(_mm256_sub_pd(c1, ca1), x1));
            const __m256d r2 = _mm256_add_pd(_mm256_mul_pd(x0, x0), _mm256_mul_pd(x1, x1));
            // min_no_branch(vx, 0.0): minsd(0, vx) = 0 < vx ? 0 : vx, as vminpd(0, vx).
            const __m256d pi = _mm256_div_pd(_mm256_min_pd(zero, vx), _mm256_add_pd(r2, av_eps));
            const __m256d c = _mm256_mul_pd(_mm256_mul_pd(av_scale, pi), half);
            // Eigen evaluates c (M x) as (c M) x.
            g0 = _mm256_add_pd(g0, _mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(c, m.m00), x0),
                                                 _mm256_mul_pd(_mm256_mul_pd(c, m.m01), x1)));
            g1 = _mm256_add_pd(g1, _mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(c, m.m10), x0),
                                                 _mm256_mul_pd(_mm256_mul_pd(c, m.m11), x1)));
        }
        if constexpr (kLaplacian) {
            __m256d v0;
            __m256d v1;
            load_vec4(visc, k, v0, v1);
            // (mu tr(M)) / 2: a division by 2 and a product with 0.5 are the same bits.
            const __m256d l = _mm256_mul_pd(_mm256_mul_pd(mu, _mm256_add_pd(m.m00, m.m11)), half);
            g0 = _mm256_add_pd(g0, _mm256_mul_pd(l, _mm256_sub_pd(v0, va0)));
            g1 = _mm256_add_pd(g1, _mm256_mul_pd(l, _mm256_sub_pd(v1, va1)));
        }
        const __m256d vol_b = _mm256_set_pd(d.vol[k[3]], d.vol[k[2]], d.vol[k[1]], d.vol[k[0]]);
        const __m256d w = _mm256_set_pd(weight[u[3]], weight[u[2]], weight[u[1]], weight[u[0]]);
        const __m256d scale = _mm256_mul_pd(_mm256_mul_pd(vol_a, vol_b), w);
        g0 = _mm256_mul_pd(g0, scale);
        g1 = _mm256_mul_pd(g1, scale);
        const __m256d f02 = _mm256_unpacklo_pd(g0, g1); // pair 0 (low), pair 2 (high)
        const __m256d f13 = _mm256_unpackhi_pd(g0, g1);
        _mm_storeu_pd(out + 2 * u[0], _mm256_castpd256_pd128(f02));
        if (lanes > 1) {
            _mm_storeu_pd(out + 2 * u[1], _mm256_castpd256_pd128(f13));
        }
        if (lanes > 2) {
            _mm_storeu_pd(out + 2 * u[2], _mm256_extractf128_pd(f02, 1));
        }
        if (lanes > 3) {
            _mm_storeu_pd(out + 2 * u[3], _mm256_extractf128_pd(f13, 1));
        }
    }
}

} // namespace

template <bool kArtificialViscosity, bool kLaplacian>
FSI_TARGET_AVX2 void row_pair_forces_avx2(const detail::PlainPairData& d, Index i, Index first,
                                          Index n, const Index* neighbour, const double* weight,
                                          Vec* force) {
    row_pair_forces_avx2_body<kArtificialViscosity, kLaplacian>(d, i, first, n, neighbour, weight,
                                                                force);
}

// The same four-lane kernel with AVX-512VL's 32 vector registers (the AVX2 version spills
// its row constants to the stack).
template <bool kArtificialViscosity, bool kLaplacian>
FSI_TARGET_AVX512 void row_pair_forces_avx512(const detail::PlainPairData& d, Index i, Index first,
                                              Index n, const Index* neighbour, const double* weight,
                                              Vec* force) {
    row_pair_forces_avx2_body<kArtificialViscosity, kLaplacian>(d, i, first, n, neighbour, weight,
                                                                force);
}

#define FSI_INSTANTIATE(A, L)                                                                      \
    template void row_pair_forces_avx2<A, L>(const detail::PlainPairData&, Index, Index, Index,    \
                                             const Index*, const double*, Vec*);                   \
    template void row_pair_forces_avx512<A, L>(const detail::PlainPairData&, Index, Index, Index,  \
                                               const Index*, const double*, Vec*);
FSI_INSTANTIATE(false, false)
FSI_INSTANTIATE(false, true)
FSI_INSTANTIATE(true, false)
FSI_INSTANTIATE(true, true)
#undef FSI_INSTANTIATE

#endif

} // namespace fsi::fluid::simd
