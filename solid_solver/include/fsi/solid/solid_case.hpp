#pragma once
// Case-file front end of the solid solver: builds a SolidModel from the [solid] table of a
// case file (geometry, material, stabilisation, damping, failure, boundary conditions, loads,
// initial velocity, probes). The keys are documented in docs/solid.md; every value is
// range-checked by the core reader. The stand-alone run is in solid_run.hpp, the probes in
// solid_probes.hpp, the snapshots in solid_snapshot.hpp.

#include "fsi/core/config.hpp"
#include "fsi/solid/solid_model.hpp"
#include "fsi/solid/solid_probes.hpp"

#include <memory>
#include <vector>

namespace fsi::solid {

struct SolidCase {
    std::unique_ptr<SolidModel> model;
    double time_step = 0.0;          // [s] used by the run
    double critical_time_step = 0.0; // [s] stability estimate
    std::vector<SolidProbe> probes;
    std::size_t notch_bonds = 0; // bonds broken by pre-notches
    // [solid.damping] tolerance: a stand-alone run stops once the relative residual is below
    // it after the last ramp (0 = run to t_end).
    double residual_tolerance = 0.0;
};

// Read the [solid] table (and everything below it) and build the model. Throws
// core::ConfigError naming file, key and value for every bad input (including a fixed time
// step above the stability limit).
SolidCase build_solid_case(const core::ConfigTable& solid);
// Puts a body's lattice points in Z-order (core::morton_order over cells of dx, bounding box
// of the points): what build_solid_case does with a case's body before its bonds are built.
void z_order_body(std::vector<Vec>& points, double dx);

} // namespace fsi::solid
