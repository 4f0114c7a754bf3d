#include "fsi/fluid/particle_shifting.hpp"

#include "fsi/fluid/fluid_particles.hpp"
#include "fsi/fluid/ghost_set.hpp"

#include <algorithm>

namespace fsi::fluid {

void concentration_gradient(const NeighbourCache& points, const FluidParticles& particles,
                            const GhostSet& ghosts, const core::GaussianKernel& kernel,
                            double rest_density, std::vector<Vec>& gradient, bool parallel) {
    const Index nf = particles.count();
    gradient.assign(nf, Vec::Zero());
    const Index* offsets = points.list.offsets.data();
    const Index* indices = points.list.indices.data();
    const double* weights = points.weight.data();
    const Index* origin = points.origin.data();
    const Vec* x = points.x.data();
    const double* mass = particles.m.data();
    const double* ghost_volume = ghosts.volume.data();
    const double inv_rho0 = 1.0 / rest_density;
    const double h = kernel.smoothing_length();
    const double offset = kernel.truncation(); // w + offset = alpha exp(-r^2/h^2)
    const double factor = 2.0 / (h * h);
    const double support2 = points.support * points.support;
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index i = 0; i < nf; ++i) {
        Vec sum = Vec::Zero();
        for (Index q = offsets[i]; q < offsets[i + 1]; ++q) {
            const Index k = indices[q];
            const Index o = origin[k];
            const double volume = o < nf ? mass[o] * inv_rho0 : ghost_volume[o - nf];
            const Vec xik = x[k] - x[i];
            // alpha exp(-r^2/h^2) within the support only (an entry beyond it has weight 0).
            const double inside = xik.squaredNorm() < support2 ? 1.0 : 0.0;
            sum += (volume * ((weights[q] + offset) * inside)) * xik;
        }
        gradient[i] = factor * sum;
    }
}

double shift_particles(FluidParticles& particles, const std::vector<Vec>& gradient,
                       const std::vector<double>& fill, double min_fill, double coefficient,
                       double h, double dt, bool parallel) {
    const Index nf = particles.count();
    double largest = 0.0;
#pragma omp parallel for if (parallel) schedule(runtime) reduction(max : largest)
    for (Index i = 0; i < nf; ++i) {
        const Vec shift =
            particle_shift(gradient[i], particles.v[i], fill[i], min_fill, coefficient, h, dt);
        particles.x[i] += shift;
        largest = std::max(largest, shift.norm());
    }
    return largest;
}

} // namespace fsi::fluid
