#pragma once
// Wall guard (FluidParameters::guard_walls): a fluid particle found beyond a face of the
// guard box (the tank's inner faces, moving with the tank) after a step is mirrored back and
// its normal velocity set to the wall's. A last line of defence against penetration in
// violent impacts; every event is counted and reported.

#include "fsi/fluid/fluid_parameters.hpp"

#include <cstdint>

namespace fsi::fluid {

struct FluidParticles;

struct WallGuard {
    void apply(FluidParticles& particles, const FluidParameters& parameters,
               const WallMotion& motion, double t);

    std::int64_t events = 0; // particles put back since the start
    double depth = 0.0;      // deepest position beyond a face found since the start [m]
};

} // namespace fsi::fluid
