// solid_solver: stand-alone NOSB-PD solid run of a case file (see docs/solid.md), or the solid
// participant of a coupled run with --coupler (docs/fsi.md).
#include "fsi/adapters/coupled_main.hpp"
#include "fsi/adapters/solid_adapter.hpp"
#include "fsi/solid/solid_run.hpp"

int main(int argc, char** argv) {
    fsi::core::RunOptions options;
    try {
        options = fsi::core::parse_command_line(
            argc, argv, "solid_solver",
            "NOSB-PD (peridynamic correspondence) solid solver: runs the [solid] part of a case");
    } catch (const fsi::core::Error&) {
        return fsi::solid::solid_solver_main(argc, argv); // reports the command-line error
    }
    if (options.coupler_endpoint.empty() && !options.restart.empty()) {
        fsi::core::log_error("solid", "solid_solver: --restart continues coupled runs only "
                                      "(--coupler); a standalone run writes no checkpoints");
        return 2;
    }
    if (options.coupler_endpoint.empty()) {
        return fsi::solid::solid_solver_main(argc, argv);
    }
    return fsi::adapters::coupled_main("solid",
                                       [&] { return fsi::adapters::run_coupled_solid(options); });
}
