#pragma once
// A complete standalone fluid run: case file -> scene -> time loop -> output directory
// (fluid.h5/.xmf snapshots, probes.csv, config.resolved.toml). Used by fluid_solver's main
// and by the tests, so both run the same code.

#include "fsi/core/config.hpp"

#include <cstdint>
#include <string>

namespace fsi::fluid {

class FluidModel;

struct FluidRunSummary {
    std::int64_t steps = 0;
    double time = 0.0;
    std::int64_t fluid_particles = 0;   // at the end
    std::int64_t removed_particles = 0; // removed through the open top
    double removed_mass = 0.0;
    std::int64_t ghost_particles = 0;
    double wall_seconds = 0.0;
    std::int64_t total_fallbacks = 0;
    std::int64_t guard_events = 0;
    std::string line() const; // one-line summary
};

// One log line per fluid particle the last step removed through the open top (describe_removal);
// the standalone run and the coupling adapter call it after every step.
void log_removed_particles(const FluidModel& solver);

// Throws core::ConfigError for a bad case, core::SimulationError (after writing the last good
// snapshot) when the run becomes unstable.
FluidRunSummary run_fluid_case(const core::RunOptions& options);

} // namespace fsi::fluid
