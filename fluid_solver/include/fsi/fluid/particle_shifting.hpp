#pragma once
// Particle shifting (FluidParameters::shifting; docs/fluid.md "Particle shifting"), not in
// the paper. The ULPH operators are first-order consistent: a uniform pressure exerts no force
// whatever the particle spacing, so nothing but the compression rate of the continuity
// equation keeps a particle off a wall or off another particle. A particle pressed onto a wall
// face keeps the density the flow gave it, slides along the face and, without the wall guard,
// goes on through the ghost layers. Fickian shifting (Lind et al. 2012) moves a particle down
// the gradient of the particle concentration, with the coefficient of Skillen et al. (2013):
//   delta x_I = -A h |v_I| dt grad C_I,   C_I = w(0) V0_I + sum_J w_IJ V0_J   (the kernel fill)
// (J over fluid and ghosts, V0 = m / rho0 for fluid, the ghost's volume for ghosts), so that a
// particle drifts away from a crowded neighbourhood -- a wall face, a clump -- by a fraction of
// its own displacement per step. For the Gaussian kernel w = alpha (exp(-r^2/h^2) - c):
//   grad C_I = (2 / h^2) sum_J V0_J (w_IJ + alpha c) (x_J - x_I),
// from the weights of the last evaluation, without another exp.
//
// Only a crowded particle is shifted: one whose own fill is at least shifting_fill (1.02 by
// default; 0.9998 inside a regular lattice): a sparse one is filled in by the others. That
// leaves the free surface alone (fill below ~0.97 on its two outer rows), where the
// concentration falls outwards and a shift of every particle would carry the water into the
// air (a mean |dH| of the tall column 0.030 -> 0.049 with every particle shifted). Velocity and
// density are carried with the particle unchanged: mass and momentum are conserved exactly.

#include "fsi/core/kernel.hpp"
#include "fsi/fluid/neighbour_cache.hpp"

#include <vector>

namespace fsi::fluid {

struct FluidParticles;
struct GhostSet;

// grad C_I of every fluid particle from the lists, weights and point positions of the last
// evaluation (the gradient of the kernel fill at particle I's position).
void concentration_gradient(const NeighbourCache& points, const FluidParticles& particles,
                            const GhostSet& ghosts, const core::GaussianKernel& kernel,
                            double rest_density, std::vector<Vec>& gradient, bool parallel);

// The shift of one particle: -A h |v| dt grad C if its fill is at least min_fill, else zero.
inline Vec particle_shift(const Vec& gradient, const Vec& v, double fill, double min_fill,
                          double coefficient, double h, double dt) {
    if (fill < min_fill) {
        return Vec::Zero();
    }
    return (-coefficient * h * v.norm() * dt) * gradient;
}

// Moves the fluid particles by their shifts; returns the largest shift [m].
double shift_particles(FluidParticles& particles, const std::vector<Vec>& gradient,
                       const std::vector<double>& fill, double min_fill, double coefficient,
                       double h, double dt, bool parallel);

} // namespace fsi::fluid
