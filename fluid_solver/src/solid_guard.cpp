#include "fsi/fluid/solid_guard.hpp"

#include "fsi/fluid/fluid_particles.hpp"
#include "fsi/fluid/ghost_set.hpp"
#include "fsi/fluid/neighbour_cache.hpp"

#include <cmath>

namespace fsi::fluid {

void SolidGuard::configure(const GhostSet& ghosts, Index fluid_count) {
    // The guard's kernel: h = 1.2 dx_s of the external ghosts' mean spacing.
    const Index ng = ghosts.count();
    double external_volume = 0.0;
    for (Index s = ghosts.wall_count; s < ng; ++s) {
        external_volume += ghosts.volume[s];
    }
    if (ng > ghosts.wall_count) {
        spacing_ = std::pow(external_volume / static_cast<double>(ng - ghosts.wall_count),
                            1.0 / core::kDim);
        kernel_ = core::GaussianKernel(1.2 * spacing_, 3.0);
    }
    resize_fluid(fluid_count);
    impulse_.assign(ng, Vec::Zero());
}

void SolidGuard::resize_fluid(Index fluid_count) {
    correction_.assign(fluid_count, SolidGuardCorrection{});
    hit_.assign(fluid_count, 0);
}

// Fluid particles whose centre ended the step inside the solid (c > 1/2,
// solid_guard_correction) are put back out. Their candidate ghosts are the external ghosts of
// their row in the corrector's neighbour list (support 3 h = 3.6 dx_f, far more than the guard
// kernel's 3.6 dx_s plus the motion of half a step), at the ghosts' current positions. The
// momentum a particle loses, m (v' - v), is given to those ghosts as the impulse -m (v' - v)
// split by their weights V_s W_s / c.
void SolidGuard::apply(FluidParticles& particles, const GhostSet& ghosts,
                       const NeighbourCache& points, bool parallel) {
    const Index nf = particles.count();
    const auto for_each_solid_neighbour = [&](Index i, auto&& f) {
        for_each_external_neighbour(points, ghosts.x, ghosts.kind, nf, i, f);
    };
    Index hits = 0;
#pragma omp parallel for if (parallel) schedule(runtime) reduction(+ : hits)
    for (Index i = 0; i < nf; ++i) {
        hit_[i] = 0;
        const auto fraction_at = [&](const Vec& x) {
            SolidFraction sum;
            for_each_solid_neighbour(i, [&](Index s, const Vec& position) {
                add_solid_particle(sum, kernel_, x, position, ghosts.volume[s], ghosts.v[s]);
            });
            return sum;
        };
        const SolidFraction c = fraction_at(particles.x[i]);
        if (!(c.fraction > 0.5)) {
            continue;
        }
        SolidGuardCorrection correction =
            solid_guard_correction(particles.x[i], particles.v[i], c, spacing_);
        // The first-order mirror can fall short at a corner: at most three more steps out.
        for (int iteration = 0; iteration < 3; ++iteration) {
            const SolidFraction again = fraction_at(correction.position);
            if (!(again.fraction > 0.5)) {
                break;
            }
            const SolidGuardCorrection further =
                solid_guard_correction(correction.position, correction.velocity, again, spacing_);
            correction.position = further.position;
            correction.velocity = further.velocity;
        }
        correction_[i] = correction;
        hit_[i] = 1;
        ++hits;
    }
    if (hits == 0) {
        return;
    }
    // Serial, in particle order (deterministic sums into the ghosts' impulses).
    for (Index i = 0; i < nf; ++i) {
        if (!hit_[i]) {
            continue;
        }
        const Vec loss = particles.m[i] * (correction_[i].velocity - particles.v[i]);
        double weight_sum = 0.0;
        for (int pass = 0; pass < 2; ++pass) {
            for_each_solid_neighbour(i, [&](Index s, const Vec& position) {
                const double w =
                    ghosts.volume[s] * kernel_.value((particles.x[i] - position).norm());
                if (pass == 0) {
                    weight_sum += w;
                } else if (weight_sum > 0.0) {
                    impulse_[s] -= (w / weight_sum) * loss;
                }
            });
        }
        const double moved = (correction_[i].position - particles.x[i]).norm();
        max_depth = std::max(max_depth, 0.5 * moved);
        particles.x[i] = correction_[i].position;
        particles.v[i] = correction_[i].velocity;
        ++events;
    }
}

} // namespace fsi::fluid
