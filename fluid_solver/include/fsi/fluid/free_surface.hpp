#pragma once
// Free-surface detection for the tension treatment Tension::free_surface (docs/fluid.md
// "Tension"): the kernel fill of a fluid particle,
//   lambda_I = w(0) m_I / rho0 + sum_J w_IJ V0_J     (J over fluid and ghosts in the support,
//                                                      V0_J = m_J / rho0 for fluid, the ghost's
//                                                      volume for ghosts)
// is the kernel's integral over the water around I at rest density: ~1 inside (0.9998 on a
// square lattice, h = 1.2 dx, support 3h), 0.73 on the top row of a flat surface, 0.97 on the
// row below it, 0.54 at a corner, 0.47 on a single row of particles (a thin jet). A particle
// whose fill is below the threshold has a truncated or stretched neighbourhood: it is at the
// free surface, where the pressure is zero.

#include "fsi/fluid/neighbour_cache.hpp"

#include <vector>

namespace fsi::fluid {

struct FluidParticles;
struct GhostSet;

// lambda_I of every fluid particle from the lists and weights of the last neighbour update,
// into fill (sized to the fluid count). w0 = w(0) of the kernel.
void kernel_fill(const NeighbourCache& points, const FluidParticles& particles,
                 const GhostSet& ghosts, double w0, double rest_density, std::vector<double>& fill,
                 bool parallel);

} // namespace fsi::fluid
