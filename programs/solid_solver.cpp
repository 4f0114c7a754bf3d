// solid_solver: stand-alone NOSB-PD solid run of a case file (docs/solid.md), or the solid
// participant of a coupled run with --coupler (docs/fsi.md). Exit codes: docs/programs.md.
#include "fsi/adapters/solid_adapter.hpp"
#include "fsi/core/command_line.hpp"
#include "fsi/core/output.hpp"
#include "fsi/core/program.hpp"
#include "fsi/solid/solid_run.hpp"

int main(int argc, char** argv) {
    return fsi::core::run_program("solid_solver", "solid", [&] {
        const fsi::core::RunOptions options = fsi::core::parse_command_line(
            argc, argv, "solid_solver",
            "NOSB-PD (peridynamic correspondence) solid solver: runs the [solid] part of a case");
        if (!options.coupler_endpoint.empty()) {
            return fsi::adapters::run_coupled_solid(options);
        }
        fsi::core::require_coupled_for_restart(options, "solid_solver");
        const fsi::solid::SolidRunSummary summary = fsi::solid::run_solid_case(options);
        fsi::core::log_info("solid", summary.line());
        return 0;
    });
}
