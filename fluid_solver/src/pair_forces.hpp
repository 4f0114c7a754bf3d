#pragma once
// The pair forces of the ULPH scheme (ulph_scheme.hpp), inlined into its pair loops (a call
// per pair costs ~10 % of the step). Private to the fluid library.
//
// GeneralPairForce: every variant, switched at run time (periodic images, one-sided ghosts,
// SPH pressure, artificial stress). plain_pair_force: the same operations in the same order
// (the same bits) with the optional terms chosen at compile time, for the common case.

#include "fsi/core/kernel.hpp"
#include "fsi/core/types.hpp"
#include "fsi/fluid/fluid_parameters.hpp"
#include "fsi/fluid/ghost_set.hpp"
#include "fsi/fluid/physics.hpp"
#include "fsi/fluid/point_fields.hpp"

#include <algorithm>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace fsi::fluid::detail {

struct GeneralPairForce {
    const FluidParameters& params;
    const core::GaussianKernel& kernel;
    const PointFields& fields;
    const GhostSet& ghosts;
    Index nf;
    double h;
    double w_dx;
    double artificial_viscosity_scale;
    bool laplacian_viscosity;
    bool sph_pressure;
    bool artificial_stress_on;

    // sigma M^-1 of point a as seen by point b (one-sided ghosts: the side of b).
    const Mat& sigma_minv_seen(Index a, Index b, const Vec& xab) const {
        if (!params.one_sided_external || a < nf || b >= nf ||
            ghosts.kind[a - nf] != GhostKind::external) {
            return fields.sigma_minv[a];
        }
        // b (fluid) on the + side of ghost a: (x_b - x_a) . n_a > 0.
        return xab.dot(ghosts.axis[a - nf]) > 0.0 ? ghosts.sigma_plus[a - nf]
                                                  : ghosts.sigma_minus[a - nf];
    }

    double pressure_over_density2_seen(Index a, Index b, const Vec& xab) const {
        if (!params.one_sided_external || a < nf || b >= nf ||
            ghosts.kind[a - nf] != GhostKind::external) {
            return fields.p_over_rho2[a];
        }
        return xab.dot(ghosts.axis[a - nf]) > 0.0 ? ghosts.p_over_rho2_plus[a - nf]
                                                  : ghosts.p_over_rho2_minus[a - nf];
    }

    // Textbook SPH pressure force on a from b (Monaghan 1992), x_ab = x_b - x_a:
    //   f_ab = -m_a m_b (p_a / rho_a^2 + p_b / rho_b^2) grad_a W_ab,
    //   grad_a W_ab = (-dW/dr / r) x_ab                                          [N/m in 2D]
    // Antisymmetric like the ULPH pair force (grad_a W_ab = -grad_b W_ba).
    Vec sph_pressure_force(Index a, Index b, const Vec& xab) const {
        const double r = xab.norm();
        if (!(r > 0.0)) {
            return Vec::Zero();
        }
        const double gradient_factor = -kernel.derivative(r) / r;
        const double p_over_rho2 =
            pressure_over_density2_seen(a, b, xab) + pressure_over_density2_seen(b, a, -xab);
        return (-fields.mass[a] * fields.mass[b] * p_over_rho2 * gradient_factor) * xab;
    }

    // Artificial stress of the pair (Monaghan 2000) in the form of the pressure gradient in
    // use; the ghosts' R is from their two-sided pressure (2-42).
    Vec artificial_stress_force(Index a, Index b, const Vec& xab, double w) const {
        const double phi_n = artificial_stress_weight(w, w_dx, params.artificial_stress_exponent);
        if (!sph_pressure) {
            return ulph_artificial_stress_force(fields.volume[a], fields.volume[b], w, phi_n,
                                                fields.artificial_stress[a], fields.minv[a],
                                                fields.artificial_stress[b], fields.minv[b], xab);
        }
        const double r = xab.norm();
        if (!(r > 0.0)) {
            return Vec::Zero();
        }
        return sph_artificial_stress_force(fields.mass[a], fields.mass[b],
                                           fields.artificial_stress[a], fields.artificial_stress[b],
                                           phi_n, -kernel.derivative(r) / r, xab);
    }

    // Force on point a from b (origin indices), x_ab = x_b - x_a, w = w(|x_ab|).
    [[gnu::always_inline]] inline Vec operator()(Index a, Index b, const Vec& xab, double w) const {
        // xab is exactly -xba (IEEE subtraction), so the side tests of the two orders agree
        // and f_ab = -f_ba holds bit for bit with one-sided ghost pressures too.
        Vec f = params.one_sided_external
                    ? Vec((sigma_minv_seen(a, b, xab) + sigma_minv_seen(b, a, -xab)) * xab)
                    : Vec((fields.sigma_minv[a] + fields.sigma_minv[b]) * xab);
        const Mat minv_sum = fields.minv[a] + fields.minv[b];
        if (artificial_viscosity_scale > 0.0) {
            // pi_IJ of (2-27) without a branch (0 for receding pairs: adds an exact zero);
            // alpha h c0 rho0 pi_IJ is the coefficient of (2-26).
            const double vx = (fields.cont_v[b] - fields.cont_v[a]).dot(xab);
            const double pi = std::min(vx, 0.0) / (xab.squaredNorm() + 0.01 * h * h);
            const double coefficient = artificial_viscosity_scale * pi;
            f += (coefficient * 0.5) * (minv_sum * xab);
        }
        if (laplacian_viscosity) {
            // mu lap(v) as a pair sum: lap v ~ sum_J w (v_J - v_I) tr(M_I^-1 + M_J^-1) / d V_J,
            // exact for a quadratic field on a full isotropic lattice (M = m0 I: 2 / m0).
            f += (params.viscosity * minv_sum.trace() / core::kDim) *
                 (fields.visc_v[b] - fields.visc_v[a]);
        }
        f *= fields.volume[a] * fields.volume[b] * w;
        if (sph_pressure) {
            f += sph_pressure_force(a, b, xab);
        }
        if (artificial_stress_on &&
            (fields.artificial_stress[a] > 0.0 || fields.artificial_stress[b] > 0.0)) {
            f += artificial_stress_force(a, b, xab, w);
        }
        return f;
    }
};

// What the plain pair force reads (no periodic images, so point k is particle k; no one-sided
// ghosts, SPH pressure or artificial stress), as raw pointers the compiler can keep in
// registers across a row.
struct PlainPairData {
    const Vec* x;
    const Mat* sigma_minv;
    const Mat* minv;
    const Vec* cont_v;
    const Vec* visc_v;
    const double* vol;
    double av_scale;  // alpha h c0 rho0
    double av_eps;    // 0.01 h^2
    double viscosity; // mu
};

// std::min(a, b) = (b < a) ? b : a as a min instruction: GCC compiles std::min(vx, 0.0) of the
// artificial viscosity to a conditional jump, mispredicted for about every other pair
// (approaching and receding neighbours alternate). Same value, signed zeros and NaNs included.
[[gnu::always_inline]] inline double min_no_branch(double a, double b) {
#if defined(__SSE2__)
    return _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(b), _mm_set_sd(a)));
#else
    return std::min(a, b);
#endif
}

// 1.0 if a < b, else 0.0, without a branch (a compare mask and-ed with 1.0): GCC compiles the
// conditional to a jump, mispredicted for the entries of a Verlet list near the support edge.
[[gnu::always_inline]] inline double one_if_less(double a, double b) {
#if defined(__SSE2__)
    return _mm_cvtsd_f64(_mm_and_pd(_mm_cmplt_sd(_mm_set_sd(a), _mm_set_sd(b)), _mm_set_sd(1.0)));
#else
    return a < b ? 1.0 : 0.0;
#endif
}

template <bool kArtificialViscosity, bool kLaplacian>
[[gnu::always_inline]] inline Vec plain_pair_force(const PlainPairData& d, Index a, Index b,
                                                   const Vec& xab, double w) {
    Vec f = (d.sigma_minv[a] + d.sigma_minv[b]) * xab;
    const Mat minv_sum = d.minv[a] + d.minv[b];
    if constexpr (kArtificialViscosity) {
        const double vx = (d.cont_v[b] - d.cont_v[a]).dot(xab);
        const double pi = min_no_branch(vx, 0.0) / (xab.squaredNorm() + d.av_eps);
        const double coefficient = d.av_scale * pi;
        f += (coefficient * 0.5) * (minv_sum * xab);
    }
    if constexpr (kLaplacian) {
        f += (d.viscosity * minv_sum.trace() / core::kDim) * (d.visc_v[b] - d.visc_v[a]);
    }
    f *= d.vol[a] * d.vol[b] * w;
    return f;
}

} // namespace fsi::fluid::detail
