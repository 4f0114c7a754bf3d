#pragma once
// A run of the finite-element solid from a case file: read and validate the case, build the
// model, run the static solve or the time loop, write the outputs (docs/fem_solid.md).

#include "fsi/core/config.hpp"
#include "fsi/fem/fem_settings.hpp"

#include <cstdint>
#include <string>

namespace fsi::fem {

// A case file as this program reads it: [case] and [solid]; [fluid] and [coupling] belong to
// the other programs and are skipped. Every key is validated and an unread key (a typo) is an
// error (core::ConfigError naming file:line and key).
struct FemCase {
    core::CaseConfig config;
    core::CaseHeader header;
    FemSettings settings;
};
// coupled: the time step may be 0 (one step per coupling window).
FemCase load_fem_case(const core::RunOptions& options, bool coupled);

struct FemRunSummary {
    double time = 0.0;
    std::int64_t steps = 0;
    std::int64_t newton_iterations = 0;
    std::size_t cells = 0;
    std::size_t dofs = 0;
    double wall_seconds = 0.0;
    std::string line() const;
};

// The stand-alone run: outputs into options.output_dir (config.resolved.toml, probes.csv,
// solid_NNNNNN.vtu + solid.pvd).
FemRunSummary run_fem_case(const FemCase& fem_case, const core::RunOptions& options);

// The program's run (programs/fem_solid.cpp): stand-alone, or the solid participant of a
// coupled run with --coupler. Throws core::ConfigError for a bad case file, core::Error for a
// failed run (exit codes: docs/programs.md).
void run_fem_solid(const core::RunOptions& options);

} // namespace fsi::fem
