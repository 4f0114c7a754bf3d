// coupler: the clock of a coupled run (docs/coupling.md). Exit codes: docs/programs.md.
//   coupler --bind tcp://*:5555 --case cases/X.toml [--output DIR] [--set k=v]... [--force]
#include "fsi/core/command_line.hpp"
#include "fsi/core/program.hpp"
#include "fsi/coupler/coupler_main.hpp"

int main(int argc, char** argv) {
    return fsi::core::run_program("coupler", "coupler", [&] {
        const fsi::core::CommandLine line = fsi::core::parse_program_command_line(
            argc, argv, "coupler",
            "Coupler of a partitioned fluid-structure run: owns the clock, routes the interface "
            "data between fluid_solver and solid_solver (docs/coupling.md)",
            fsi::core::ProgramKind::coupler);
        return fsi::coupler::run_coupler_program(line);
    });
}
