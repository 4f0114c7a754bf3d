#include "fsi/fluid/density_filter_pass.hpp"

#include "fsi/fluid/density_filter.hpp"
#include "fsi/fluid/fluid_particles.hpp"
#include "fsi/fluid/neighbour_cache.hpp"
#include "fsi/fluid/point_fields.hpp"

#include <cmath>

namespace fsi::fluid {

void filter_densities(FluidParticles& particles, PointFields& fields, const NeighbourCache& points,
                      const FluidParameters& parameters, const core::GaussianKernel& kernel,
                      bool parallel) {
    const Index nf = particles.count();
    const double h = parameters.smoothing_length();
    const double w0 = kernel.value(0.0);
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index i = 0; i < nf; ++i) {
        fields.volume[i] = particles.m[i] / particles.rho[i];
        fields.mass[i] = particles.m[i];
    }
    // Ghost masses and volumes keep the values of the last evaluation.
    // Below this reciprocal condition number of the scaled MLS moment matrix (a full lattice
    // gives 0.50, a half support under the free surface 0.17, a corner 0.14) the particle is a
    // splash or a filament: Shepard instead.
    constexpr double kMlsRcondMin = 0.02;
    const bool mls = parameters.density_filter == DensityFilter::mls;
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index i = 0; i < nf; ++i) {
        DensityFilterSums sums(h);
        sums.add(fields.mass[i], fields.volume[i], w0, Vec::Zero());
        const Vec xi = points.x[i];
        for (Index q = points.list.offsets[i]; q < points.list.offsets[i + 1]; ++q) {
            const Index k = points.list.indices[q];
            const Index o = points.origin[k];
            sums.add(fields.mass[o], fields.volume[o], points.weight[q], points.x[k] - xi);
        }
        if (parameters.density_filter == DensityFilter::hydrostatic) {
            // Hydrostatic density gradient rho g / c^2, c^2 = dp/drho of (2-6) at rho_I.
            const double ratio = particles.rho[i] / parameters.rest_density;
            const double c2 = parameters.sound_speed * parameters.sound_speed *
                              std::pow(ratio, parameters.gamma - 1.0);
            particles.rho_start[i] =
                sums.shepard_hydrostatic((particles.rho[i] / c2) * parameters.gravity);
        } else {
            particles.rho_start[i] = mls ? sums.mls(kMlsRcondMin) : sums.shepard();
        }
    }
    for (Index i = 0; i < nf; ++i) {
        particles.rho[i] = particles.rho_start[i];
    }
}

} // namespace fsi::fluid
