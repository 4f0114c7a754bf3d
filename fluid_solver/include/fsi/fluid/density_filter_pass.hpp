#pragma once
// The density filter as a step of the fluid model (FluidParameters::density_filter_interval,
// the law FluidParameters::density_filter; the accumulators are in density_filter.hpp): every
// fluid density is replaced by its filtered value from the neighbours of the current lists,
// with the ghosts' masses and volumes of the last evaluation.

#include "fsi/core/kernel.hpp"
#include "fsi/fluid/fluid_parameters.hpp"

namespace fsi::fluid {

struct FluidParticles;
struct PointFields;
class NeighbourCache;

// Writes the filtered densities into particles.rho (particles.rho_start is its scratch); the
// caller applies the equation of state.
void filter_densities(FluidParticles& particles, PointFields& fields, const NeighbourCache& points,
                      const FluidParameters& parameters, const core::GaussianKernel& kernel,
                      bool parallel);

} // namespace fsi::fluid
