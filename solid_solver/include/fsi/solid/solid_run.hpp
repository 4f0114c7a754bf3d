#pragma once
// A complete stand-alone solid run: case file -> SolidCase -> time loop -> output directory
// (solid.h5/.xmf snapshots, probes.csv, config.resolved.toml). Used by solid_solver's main and
// by the tests, so both run the same code.

#include "fsi/core/config.hpp"
#include "fsi/solid/solid_model.hpp"

#include <cstdint>
#include <string>

namespace fsi::solid {

struct SolidRunSummary {
    std::int64_t steps = 0;
    double time = 0.0;
    Index particles = 0;
    double wall_seconds = 0.0;
    std::string line() const;
};

// Throws core::ConfigError for a bad case, core::SimulationError (after writing the last good
// snapshot) when the run becomes unstable.
SolidRunSummary run_solid_case(const core::RunOptions& options);

} // namespace fsi::solid
