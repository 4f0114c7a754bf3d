#pragma once
// The one command-line parser of the programs that run a case (docs/programs.md):
//
//   participant (fluid_solver, solid_solver, fem_solid, fake_fluid, fake_solid):
//     PROGRAM --case FILE [--output DIR] [--set key=value]... [--force] [--quiet]
//             [--coupler ENDPOINT] [--keys DIR] [--restart DIR]
//   coupler:
//     coupler --bind ENDPOINT --case FILE [--output DIR] [--set key=value]... [--force]
//             [--quiet] [--keys DIR] [--record FILE] [--restart DIR]
//
// --help prints the usage and exits 0; every other problem throws core::ConfigError naming
// the program (exit 2 through core::run_program).

#include "fsi/core/config.hpp"

#include <filesystem>
#include <string>
#include <string_view>

namespace fsi::core {

enum class ProgramKind { participant, coupler };

struct CommandLine {
    RunOptions run;                    // --case, --output, --set, --force, --quiet, --coupler,
                                       // --keys, --restart
    std::string bind_endpoint;         // coupler: --bind
    std::filesystem::path record_file; // coupler: --record FILE (empty: none)
};

CommandLine parse_program_command_line(int argc, const char* const* argv, std::string_view program,
                                       std::string_view description, ProgramKind kind);

// A stand-alone run writes no checkpoints: --restart without --coupler throws ConfigError.
void require_coupled_for_restart(const RunOptions& options, std::string_view program);

} // namespace fsi::core
