#include "fsi/fluid/ulph_scheme.hpp"

#include "fsi/fluid/fluid_particles.hpp"
#include "fsi/fluid/ghost_set.hpp"
#include "fsi/fluid/neighbour_cache.hpp"
#include "fsi/fluid/physics.hpp"
#include "fsi/fluid/point_fields.hpp"
#include "pair_forces.hpp"
#include "simd_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <omp.h>

namespace fsi::fluid {

double lattice_shape_value(const core::GaussianKernel& kernel, double dx) {
    const double support = kernel.support_radius();
    const int n = static_cast<int>(std::ceil(support / dx)) + 1;
    const double volume = std::pow(dx, core::kDim);
    double trace = 0.0;
    if constexpr (core::kDim == 2) {
        for (int i = -n; i <= n; ++i) {
            for (int j = -n; j <= n; ++j) {
                const double r2 = dx * dx * (i * i + j * j);
                trace += kernel.value_squared(r2) * r2 * volume;
            }
        }
    } else {
        for (int i = -n; i <= n; ++i) {
            for (int j = -n; j <= n; ++j) {
                for (int k = -n; k <= n; ++k) {
                    const double r2 = dx * dx * (i * i + j * j + k * k);
                    trace += kernel.value_squared(r2) * r2 * volume;
                }
            }
        }
    }
    return trace / core::kDim;
}

void PointFields::size(Index nf, const GhostSet& ghosts, double fluid_volume, double m0) {
    const Index ng = ghosts.count();
    const Index n = nf + ng;
    visc_v.assign(n, Vec::Zero());
    cont_v.assign(n, Vec::Zero());
    volume.assign(n, fluid_volume);
    mass.assign(n, 0.0);
    p_over_rho2.assign(n, 0.0);
    artificial_stress.assign(n, 0.0);
    minv.assign(n, Mat::Identity() / m0);
    sigma_minv.assign(n, Mat::Zero());
    for (Index s = 0; s < ng; ++s) {
        volume[nf + s] = ghosts.volume[s];
    }
}

void PointFields::remove_fluid(std::span<const std::uint8_t> flagged) {
    erase_flagged(visc_v, flagged);
    erase_flagged(cont_v, flagged);
    erase_flagged(volume, flagged);
    erase_flagged(mass, flagged);
    erase_flagged(p_over_rho2, flagged);
    erase_flagged(minv, flagged);
    erase_flagged(sigma_minv, flagged);
    erase_flagged(artificial_stress, flagged);
}

UlphScheme::UlphScheme(const FluidParameters& parameters, const core::GaussianKernel& kernel,
                       double m0)
    : params_(parameters), kernel_(kernel), m0_(m0) {
    h_ = params_.smoothing_length();
    laplacian_viscosity_ =
        params_.viscous_operator == ViscousOperator::laplacian && params_.viscosity > 0.0;
    sph_pressure_ = params_.pressure_gradient == PressureGradient::sph;
    artificial_stress_on_ = params_.artificial_stress > 0.0;
    w_dx_ = kernel_.value(params_.dx);
    artificial_viscosity_scale_ =
        params_.artificial_viscosity * h_ * params_.sound_speed * params_.rest_density;
    p_in_stress_ = sph_pressure_ ? 0.0 : 1.0;
}

Index UlphScheme::evaluate(FluidParticles& particles, GhostSet& ghosts,
                           const NeighbourCache& points, PointFields& fields, bool parallel,
                           const FillOutputs& fill) {
    const Index nf = particles.count();
    if (fill.fill != nullptr || fill.gradient != nullptr) {
        // V0 = m / rho0 for fluid, the ghost's volume for ghosts (the expressions of kernel_fill).
        const Index ng = ghosts.count();
        const double inv_rho0 = 1.0 / params_.rest_density;
        rest_volume_.resize(static_cast<std::size_t>(nf + ng));
        for (Index k = 0; k < nf; ++k) {
            rest_volume_[k] = particles.m[k] * inv_rho0;
        }
        for (Index s = 0; s < ng; ++s) {
            rest_volume_[nf + s] = ghosts.volume[s];
        }
    }
    fluid_fields(particles, fields, parallel);
    ghost_shape_tensors(ghosts, points, fields, nf, parallel);
    ghost_fields(particles, ghosts, points, fields, parallel);

    // One pass over the neighbours of each fluid particle: shape tensor (2-15), and the sums
    // D = sum_J w V_J (v_J - v_I) x_IJ^T of the velocity gradient (2-25) and of the divergence
    // in the continuity equation (2-16), so that grad v = D M^-1 (M^-1 is symmetric) and
    // div v = sum_ab (M^-1)_ab D_ab, once M^-1 is known.
    const bool need_velocity_gradient = !laplacian_viscosity_ && params_.viscosity > 0.0;
    Index fallbacks = 0;
    if (params_.periodic_x) {
        fallbacks = need_velocity_gradient
                        ? shape_pass_with<true, true>(particles, points, fields, fill, parallel)
                        : shape_pass_with<true, false>(particles, points, fields, fill, parallel);
    } else {
        fallbacks = need_velocity_gradient
                        ? shape_pass_with<false, true>(particles, points, fields, fill, parallel)
                        : shape_pass_with<false, false>(particles, points, fields, fill, parallel);
    }
    if (need_velocity_gradient) {
        wall_shear_stress(particles, ghosts, points, fields, parallel);
    }

    // Momentum (2-28) as a sum of antisymmetric pair forces.
    if (points.has_pairs() && !params_.one_sided_external && !sph_pressure_ &&
        !artificial_stress_on_) {
        const bool av = artificial_viscosity_scale_ > 0.0;
        if (av && laplacian_viscosity_) {
            plain_force_passes<true, true>(particles, ghosts, points, fields, parallel);
        } else if (av) {
            plain_force_passes<true, false>(particles, ghosts, points, fields, parallel);
        } else if (laplacian_viscosity_) {
            plain_force_passes<false, true>(particles, ghosts, points, fields, parallel);
        } else {
            plain_force_passes<false, false>(particles, ghosts, points, fields, parallel);
        }
    } else {
        general_force_passes(particles, ghosts, points, fields, parallel);
    }
    return fallbacks;
}

void UlphScheme::fluid_fields(const FluidParticles& particles, PointFields& fields,
                              bool parallel) const {
    const Index nf = particles.count();
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index i = 0; i < nf; ++i) {
        const double rho = particles.rho[i];
        const double p = particles.p[i];
        fields.volume[i] = particles.m[i] / rho;
        fields.mass[i] = particles.m[i];
        fields.visc_v[i] = particles.v[i];
        fields.cont_v[i] = particles.v[i];
        fields.p_over_rho2[i] = p / (rho * rho);
        if (artificial_stress_on_) {
            const double r = artificial_stress(p, params_.artificial_stress);
            fields.artificial_stress[i] = sph_pressure_ ? r / (rho * rho) : r;
        }
    }
}

// Ghost shape tensors from ghosts of their own group only (rigid walls: once).
void UlphScheme::ghost_shape_tensors(const GhostSet& ghosts, const NeighbourCache& points,
                                     PointFields& fields, Index nf, bool parallel) {
    const bool walls_done = wall_shape_ready;
    const Index ng = ghosts.count();
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index s = 0; s < ng; ++s) {
        if (walls_done && ghosts.group[s] == kWallGroup) {
            continue;
        }
        const Index i = nf + s;
        if (params_.ghost_shape == GhostShape::lattice) {
            fields.minv[i] = Mat::Identity() / m0_;
            continue;
        }
        Mat shape = Mat::Zero();
        int count = 0;
        for (Index q = points.list.offsets[i]; q < points.list.offsets[i + 1]; ++q) {
            const Index k = points.list.indices[q];
            const Index o = points.origin[k];
            if (o < nf || ghosts.group[o - nf] != ghosts.group[s]) {
                continue;
            }
            const Vec xij = points.x[k] - points.x[i];
            shape += (points.weight[q] * ghosts.volume[o - nf]) * (xij * xij.transpose());
            count += points.within_support(i, q) ? 1 : 0;
        }
        fields.minv[i] =
            invert_shape_tensor(shape, count, params_.min_neighbours, params_.rcond_min, m0_)
                .inverse;
    }
    wall_shape_ready = true;
}

// Ghost pressure (2-42), density (inverse EOS), mass (2-45), velocities (2-40/2-41).
void UlphScheme::ghost_fields(const FluidParticles& particles, GhostSet& ghosts,
                              const NeighbourCache& points, PointFields& fields,
                              bool parallel) const {
    const double rho0 = params_.rest_density;
    const double c0 = params_.sound_speed;
    const double gamma = params_.gamma;
    const Vec g = params_.gravity;
    const double p_in_stress = p_in_stress_;
    const Index nf = particles.count();
    const Index ng = ghosts.count();
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index s = 0; s < ng; ++s) {
        const Index i = nf + s;
        double sum_w = 0.0;
        double sum_pw = 0.0;
        Vec sum_rho_xw = Vec::Zero();
        Vec sum_vw = Vec::Zero();
        // One-sided sums (2-42) over the fluid on the + side of the ghost's axis.
        const bool split = params_.one_sided_external && ghosts.kind[s] == GhostKind::external;
        double plus_w = 0.0;
        double plus_pw = 0.0;
        Vec plus_rho_xw = Vec::Zero();
        double minus_w = 0.0;
        double minus_pw = 0.0;
        Vec minus_rho_xw = Vec::Zero();
        for (Index q = points.list.offsets[i]; q < points.list.offsets[i + 1]; ++q) {
            const Index k = points.list.indices[q];
            const Index o = points.origin[k];
            if (o >= nf) {
                continue;
            }
            const Vec xsf = points.x[k] - points.x[i];
            const double w = points.weight[q];
            sum_w += w;
            sum_pw += particles.p[o] * w;
            sum_rho_xw += (particles.rho[o] * w) * xsf;
            sum_vw += w * particles.v[o];
            if (split && xsf.dot(ghosts.axis[s]) > 0.0) {
                plus_w += w;
                plus_pw += particles.p[o] * w;
                plus_rho_xw += (particles.rho[o] * w) * xsf;
            } else if (split) {
                minus_w += w;
                minus_pw += particles.p[o] * w;
                minus_rho_xw += (particles.rho[o] * w) * xsf;
            }
        }
        const auto ghost_pressure = [&](double w_sum, double pw_sum, const Vec& rho_xw_sum) {
            const double value = wall_pressure(pw_sum, rho_xw_sum, w_sum, g, ghosts.a[s]);
            return params_.clamp_negative_wall_pressure ? std::max(value, 0.0) : value;
        };
        const double p = ghost_pressure(sum_w, sum_pw, sum_rho_xw);
        if (split) {
            ghosts.p_plus[s] = ghost_pressure(plus_w, plus_pw, plus_rho_xw);
            ghosts.p_minus[s] = ghost_pressure(minus_w, minus_pw, minus_rho_xw);
            ghosts.sigma_plus[s] = (-p_in_stress * ghosts.p_plus[s]) * fields.minv[i];
            ghosts.sigma_minus[s] = (-p_in_stress * ghosts.p_minus[s]) * fields.minv[i];
            const double rho_plus = tait_density(ghosts.p_plus[s], rho0, c0, gamma);
            const double rho_minus = tait_density(ghosts.p_minus[s], rho0, c0, gamma);
            ghosts.p_over_rho2_plus[s] = ghosts.p_plus[s] / (rho_plus * rho_plus);
            ghosts.p_over_rho2_minus[s] = ghosts.p_minus[s] / (rho_minus * rho_minus);
        }
        ghosts.p[s] = p;
        ghosts.rho[s] = tait_density(p, rho0, c0, gamma);
        ghosts.m[s] = ghosts.rho[s] * ghosts.volume[s];
        fields.p_over_rho2[i] = p / (ghosts.rho[s] * ghosts.rho[s]);
        if (artificial_stress_on_) {
            const double r = artificial_stress(p, params_.artificial_stress);
            fields.artificial_stress[i] = sph_pressure_ ? r / (ghosts.rho[s] * ghosts.rho[s]) : r;
        }
        const Vec v_tilde = sum_w > 0.0 ? Vec(sum_vw / sum_w) : ghosts.v[s];
        ghosts.visc[s] = ghosts.no_slip[s] ? no_slip_velocity(ghosts.v[s], v_tilde) : v_tilde;
        fields.visc_v[i] = ghosts.visc[s];
        fields.cont_v[i] = ghosts.v[s];
        fields.volume[i] = ghosts.volume[s];
        fields.mass[i] = ghosts.m[s];
        fields.sigma_minv[i] = (-p_in_stress * p) * fields.minv[i];
    }
}

template <bool kImages, bool kVelocityGradient>
Index UlphScheme::shape_pass_with(FluidParticles& particles, const NeighbourCache& points,
                                  PointFields& fields, const FillOutputs& fill,
                                  bool parallel) const {
    if (fill.gradient != nullptr) {
        return fill.fill != nullptr
                   ? shape_pass<kImages, kVelocityGradient, true, true>(particles, points, fields,
                                                                        fill, parallel)
                   : shape_pass<kImages, kVelocityGradient, false, true>(particles, points, fields,
                                                                         fill, parallel);
    }
    return fill.fill != nullptr
               ? shape_pass<kImages, kVelocityGradient, true, false>(particles, points, fields,
                                                                     fill, parallel)
               : shape_pass<kImages, kVelocityGradient, false, false>(particles, points, fields,
                                                                      fill, parallel);
}

// The fused shape-tensor / velocity-gradient / divergence pass over the fluid rows; returns
// the number of shape-tensor fallbacks. kImages: periodic images present (point k stands for
// particle origin[k]; otherwise origin[k] == k and the lookup is skipped). kFill, kFillGradient:
// the kernel fill and its gradient (FillOutputs) in the same sweep.
template <bool kImages, bool kVelocityGradient, bool kFill, bool kFillGradient>
Index UlphScheme::shape_pass(FluidParticles& particles, const NeighbourCache& points,
                             PointFields& fields, const FillOutputs& fill, bool parallel) const {
    const double mu = params_.viscosity;
    const double p_in_stress = p_in_stress_;
    const Index* offsets = points.list.offsets.data();
    const Index* indices = points.list.indices.data();
    const double* weights = points.weight.data();
    const Index* origin = points.origin.data();
    const Vec* x = points.x.data();
    const Vec* cont_v = fields.cont_v.data();
    const Vec* visc_v = fields.visc_v.data();
    const double* vol = fields.volume.data();
    const Index nf = particles.count();
    // The fill outputs: the expressions of kernel_fill and concentration_gradient.
    const double* rest_volume = rest_volume_.data();
    const double* mass = particles.m.data();
    const double w0 = kernel_.value(0.0);
    const double inv_rho0 = 1.0 / params_.rest_density;
    const double truncation = kernel_.truncation();
    const double fill_factor = 2.0 / (kernel_.smoothing_length() * kernel_.smoothing_length());
    const double support2 = points.support * points.support;
    Index fallbacks = 0;
#pragma omp parallel for if (parallel) schedule(runtime) reduction(+ : fallbacks)
    for (Index i = 0; i < nf; ++i) {
        Mat shape = Mat::Zero();
        Mat visc_sum = Mat::Zero();
        Mat cont_sum = Mat::Zero();
        double fill_sum = 0.0;
        if constexpr (kFill) {
            fill_sum = w0 * mass[i] * inv_rho0;
        }
        Vec fill_gradient = Vec::Zero();
        const Vec xi = x[i];
        const Vec vi = particles.v[i];
        const Index begin = offsets[i];
        const Index end = offsets[i + 1];
        for (Index q = begin; q < end; ++q) {
            const Index k = indices[q];
            const Index o = kImages ? origin[k] : k;
            const Vec xij = x[k] - xi;
            const double wv = weights[q] * vol[o];
            shape += wv * (xij * xij.transpose());
            cont_sum += (wv * (cont_v[o] - vi)) * xij.transpose();
            if constexpr (kVelocityGradient) {
                visc_sum += (wv * (visc_v[o] - vi)) * xij.transpose();
            }
            if constexpr (kFill) {
                fill_sum += weights[q] * rest_volume[o];
            }
            if constexpr (kFillGradient) {
                const double inside = detail::one_if_less(xij.squaredNorm(), support2);
                fill_gradient += (rest_volume[o] * ((weights[q] + truncation) * inside)) * xij;
            }
        }
        if constexpr (kFill) {
            fill.fill[i] = fill_sum;
        }
        if constexpr (kFillGradient) {
            fill.gradient[i] = fill_factor * fill_gradient;
        }
        const ShapeInverse inv =
            invert_shape_tensor(shape, static_cast<int>(points.support_count[i]),
                                params_.min_neighbours, params_.rcond_min, m0_);
        fields.minv[i] = inv.inverse;
        fallbacks += inv.fallback ? 1 : 0;
        const double div_v = (inv.inverse.array() * cont_sum.array()).sum();
        particles.drhodt[i] = -particles.rho[i] * div_v;
        if constexpr (kVelocityGradient) {
            const Mat eps_dot = strain_rate(visc_sum * inv.inverse);
            particles.tau[i] = 2.0 * mu * eps_dot;
            fields.sigma_minv[i] =
                newtonian_stress(p_in_stress * particles.p[i], mu, eps_dot) * inv.inverse;
        } else {
            fields.sigma_minv[i] = (-p_in_stress * particles.p[i]) * inv.inverse;
        }
    }
    return fallbacks;
}

// No-slip ghosts carry the wall shear stress: Shepard average of the fluid viscous stress
// (without it the stress would jump to zero at the wall and the divergence in (2-28) would see
// no wall friction). Free-slip ghosts keep sigma_s = -p_s I.
void UlphScheme::wall_shear_stress(const FluidParticles& particles, GhostSet& ghosts,
                                   const NeighbourCache& points, PointFields& fields,
                                   bool parallel) const {
    const double p_in_stress = p_in_stress_;
    const Index nf = particles.count();
    const Index ng = ghosts.count();
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index s = 0; s < ng; ++s) {
        if (!ghosts.no_slip[s]) {
            continue;
        }
        const Index i = nf + s;
        double sum_w = 0.0;
        Mat sum_tau = Mat::Zero();
        for (Index q = points.list.offsets[i]; q < points.list.offsets[i + 1]; ++q) {
            const Index k = points.list.indices[q];
            const Index o = points.origin[k];
            if (o >= nf) {
                continue;
            }
            const double w = points.weight[q];
            sum_w += w;
            sum_tau += w * particles.tau[o];
        }
        if (sum_w > 0.0) {
            const Mat shear = sum_tau / sum_w;
            fields.sigma_minv[i] =
                (shear - (p_in_stress * ghosts.p[s]) * Mat::Identity()) * fields.minv[i];
            ghosts.sigma_plus[s] =
                (shear - (p_in_stress * ghosts.p_plus[s]) * Mat::Identity()) * fields.minv[i];
            ghosts.sigma_minus[s] =
                (shear - (p_in_stress * ghosts.p_minus[s]) * Mat::Identity()) * fields.minv[i];
        }
    }
}

// The momentum pass and the ghost reactions with the plain pair force, without the origin
// indirection (origin[k] == k without periodic images) and without run-time switches inside
// the pair loop. Each listed pair (i, k), k > i, of a fluid row is computed once, f_ik, and
// kept with the pair; the entry (k, i) of the other end takes -f_ik, which is f_ki bit for bit
// (the pair force is exactly antisymmetric: commutative sums and products, exact negations;
// the sign is applied as a product with -1, an exact negation). Every row sums its entries in
// list order, so the sums are those of a gather from both ends, the same bits as the general
// loops, for any number of threads (no atomics, no reordered sums).
//
// The pair forces of a row: simd::row_pair_forces_scalar (the loop of detail::plain_pair_force)
// or its AVX2 / AVX-512 versions, four pairs per instruction with the same bits, chosen at run
// time once per sweep.
//
// One sweep per thread over its contiguous block of fluid rows: row i computes its pairs, and
// then all entries of row i are known if no candidate lies below the block (the pairs (k, i),
// k < i, were computed by the earlier rows of the block), so row i sums them at once, while
// they are still in the cache. Rows with a candidate below the block sum after a barrier, and
// so do the ghost rows.
template <bool kArtificialViscosity, bool kLaplacian>
void UlphScheme::plain_force_passes(FluidParticles& particles, GhostSet& ghosts,
                                    const NeighbourCache& points, const PointFields& fields,
                                    bool parallel) {
    const detail::PlainPairData d{points.x.data(),
                                  fields.sigma_minv.data(),
                                  fields.minv.data(),
                                  fields.cont_v.data(),
                                  fields.visc_v.data(),
                                  fields.volume.data(),
                                  artificial_viscosity_scale_,
                                  0.01 * h_ * h_,
                                  params_.viscosity};
    using Pairs = NeighbourCache::Pairs;
    const Vec g = params_.gravity;
    const Index* const offsets = points.list.offsets.data();
    const Index* const indices = points.list.indices.data();
    const Index* const of_entry = points.pairs.of_entry.data();
    const Index* const row_offset = points.pairs.row_offsets.data();
    const Index* const neighbour = points.pairs.neighbour.data();
    const double* const pair_weight = points.pairs.weight.data();
    const Index* const lowest = points.pairs.lowest_candidate.data();
    const Index nf = particles.count();
    const Index ng = ghosts.count();
    pair_force_.resize(points.pairs.neighbour.size());
    Vec* const pair_force = pair_force_.data();
    Vec* const dvdt = particles.dvdt.data();
    const double* const m = particles.m.data();
    Vec* const reaction = ghosts.reaction.data();
    constexpr Index kMask = Pairs::kUpperEnd - 1;
    const core::SimdLevel level = core::simd_level();
    // The force of entry q: f_ik of its pair, times -1 at the upper end (the sign from a table,
    // not a branch: the two ends alternate at random along a list).
    static constexpr double kSign[2] = {1.0, -1.0};
    static_assert(Pairs::kUpperEnd == Index{1} << 30);
    const auto entry_force = [&](Index q) {
        const Index p = of_entry[q];
        return Vec(kSign[p >> 30] * pair_force[p & kMask]);
    };
    const auto sum_row = [&](Index i) {
        Vec force = Vec::Zero();
        for (Index q = offsets[i]; q < offsets[i + 1]; ++q) {
            force += entry_force(q);
        }
        dvdt[i] = force / m[i] + g;
    };
#pragma omp parallel if (parallel)
    {
        // A private copy: the stores of the pair forces cannot alias it, so its pointers stay
        // in registers across the loop.
        const detail::PlainPairData own = d;
        const Index threads = omp_get_num_threads();
        const Index thread = omp_get_thread_num();
        // Blocks of about equal pairs (a row at the free surface has half the pairs).
        const auto [first, last] = balanced_rows(row_offset, nf, thread, threads);
        // The level chosen once per sweep: the SSE2 sweep is the loop of before, inlined.
        const auto sweep = [&](auto&& row_forces) {
            for (Index i = first; i < last; ++i) {
                row_forces(i, row_offset[i], row_offset[i + 1] - row_offset[i]);
                if (lowest[i] >= first) {
                    sum_row(i);
                }
            }
        };
        using simd::SimdLevel;
        if (simd::kWideKernels && level == SimdLevel::avx512) {
            sweep([&](Index i, Index first_pair, Index n) {
                simd::row_pair_forces_avx512<kArtificialViscosity, kLaplacian>(
                    own, i, first_pair, n, neighbour, pair_weight, pair_force);
            });
        } else if (simd::kWideKernels && level == SimdLevel::avx2) {
            sweep([&](Index i, Index first_pair, Index n) {
                simd::row_pair_forces_avx2<kArtificialViscosity, kLaplacian>(
                    own, i, first_pair, n, neighbour, pair_weight, pair_force);
            });
        } else {
            sweep([&](Index i, Index first_pair, Index n) {
                simd::row_pair_forces_scalar<kArtificialViscosity, kLaplacian>(
                    own, i, first_pair, n, neighbour, pair_weight, pair_force);
            });
        }
#pragma omp barrier
        for (Index i = first; i < last; ++i) {
            if (lowest[i] < first) {
                sum_row(i);
            }
        }
#pragma omp for schedule(runtime)
        for (Index s = 0; s < ng; ++s) {
            const Index i = nf + s;
            Vec force = Vec::Zero();
            for (Index q = offsets[i]; q < offsets[i + 1]; ++q) {
                if (indices[q] < nf) {
                    force += entry_force(q);
                }
            }
            reaction[s] = force;
        }
    }
}

// The momentum pass and the ghost reactions (the sum over a ghost's fluid neighbours of
// f_sI = -f_Is) with every variant of the pair force.
void UlphScheme::general_force_passes(FluidParticles& particles, GhostSet& ghosts,
                                      const NeighbourCache& points, const PointFields& fields,
                                      bool parallel) const {
    const detail::GeneralPairForce pair_force{params_,
                                              kernel_,
                                              fields,
                                              ghosts,
                                              particles.count(),
                                              h_,
                                              w_dx_,
                                              artificial_viscosity_scale_,
                                              laplacian_viscosity_,
                                              sph_pressure_,
                                              artificial_stress_on_};
    const Vec g = params_.gravity;
    const Index nf = particles.count();
    const Index ng = ghosts.count();
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index i = 0; i < nf; ++i) {
        Vec force = Vec::Zero();
        for (Index q = points.list.offsets[i]; q < points.list.offsets[i + 1]; ++q) {
            const Index k = points.list.indices[q];
            force += pair_force(i, points.origin[k], points.x[k] - points.x[i], points.weight[q]);
        }
        particles.dvdt[i] = force / particles.m[i] + g;
    }
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index s = 0; s < ng; ++s) {
        const Index i = nf + s;
        Vec force = Vec::Zero();
        for (Index q = points.list.offsets[i]; q < points.list.offsets[i + 1]; ++q) {
            const Index k = points.list.indices[q];
            const Index o = points.origin[k];
            if (o < nf) {
                force += pair_force(i, o, points.x[k] - points.x[i], points.weight[q]);
            }
        }
        ghosts.reaction[s] = force;
    }
}

} // namespace fsi::fluid
