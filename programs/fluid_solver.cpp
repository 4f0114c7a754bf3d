// fluid_solver: stand-alone ULPH fluid run of a case file (docs/fluid.md), or the fluid
// participant of a coupled run with --coupler (docs/fsi.md). Exit codes: docs/programs.md.
#include "fsi/adapters/fluid_adapter.hpp"
#include "fsi/core/command_line.hpp"
#include "fsi/core/output.hpp"
#include "fsi/core/program.hpp"
#include "fsi/fluid/fluid_run.hpp"

int main(int argc, char** argv) {
    return fsi::core::run_program("fluid_solver", "fluid", [&] {
        const fsi::core::RunOptions options = fsi::core::parse_command_line(
            argc, argv, "fluid_solver", "ULPH fluid solver (weakly compressible, particles)");
        if (!options.coupler_endpoint.empty()) {
            return fsi::adapters::run_coupled_fluid(options);
        }
        fsi::core::require_coupled_for_restart(options, "fluid_solver");
        const fsi::fluid::FluidRunSummary summary = fsi::fluid::run_fluid_case(options);
        fsi::core::log_info("fluid", summary.line());
        return 0;
    });
}
