#include "fsi/fluid/free_surface.hpp"

#include "fsi/fluid/fluid_particles.hpp"
#include "fsi/fluid/ghost_set.hpp"

namespace fsi::fluid {

void kernel_fill(const NeighbourCache& points, const FluidParticles& particles,
                 const GhostSet& ghosts, double w0, double rest_density, std::vector<double>& fill,
                 bool parallel) {
    const Index nf = particles.count();
    fill.assign(nf, 0.0);
    const Index* offsets = points.list.offsets.data();
    const Index* indices = points.list.indices.data();
    const double* weights = points.weight.data();
    const Index* origin = points.origin.data();
    const double* mass = particles.m.data();
    const double* ghost_volume = ghosts.volume.data();
    const double inv_rho0 = 1.0 / rest_density;
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index i = 0; i < nf; ++i) {
        double sum = w0 * mass[i] * inv_rho0;
        for (Index q = offsets[i]; q < offsets[i + 1]; ++q) {
            const Index o = origin[indices[q]];
            sum += weights[q] * (o < nf ? mass[o] * inv_rho0 : ghost_volume[o - nf]);
        }
        fill[i] = sum;
    }
}

} // namespace fsi::fluid
