#pragma once
// The coupler program (main.cpp is a thin wrapper around this).

namespace fsi::coupler {

// coupler --bind ENDPOINT --case FILE [--output DIR] [--set k=v]... [--force] [--quiet]
// Returns the exit code: 0 on a completed run, 1 on any failure (message on stderr).
int run_coupler_program(int argc, const char* const* argv);

} // namespace fsi::coupler
