#pragma once
// The coupler program (programs/coupler.cpp parses the command line and calls this).

#include "fsi/core/command_line.hpp"

namespace fsi::coupler {

// A whole coupled run as the coupler: case file, output directory, handshake, windows, timing.
// Returns 0 on a completed run; throws core::ConfigError for a bad case file or checkpoint,
// core::Error (coupling::CouplingError) for a failed run (exit codes: docs/programs.md).
int run_coupler_program(const core::CommandLine& line);

} // namespace fsi::coupler
