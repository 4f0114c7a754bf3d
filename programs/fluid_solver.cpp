// fluid_solver: standalone ULPH fluid run of a case file (thin main over fsi_fluid).
#include "fsi/adapters/fluid_adapter.hpp"
#include "fsi/core/config.hpp"
#include "fsi/core/error.hpp"
#include "fsi/core/output.hpp"
#include "fsi/fluid/run.hpp"

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
    try {
        const fsi::core::RunOptions options = fsi::core::parse_command_line(
            argc, argv, "fluid_solver", "ULPH fluid solver (weakly compressible, particles)");
        if (!options.coupler_endpoint.empty()) {
            return fsi::adapters::run_coupled_fluid(options); // coupled run (docs/fsi.md)
        }
        if (!options.restart.empty()) {
            throw fsi::core::ConfigError("fluid_solver: --restart continues coupled runs only "
                                         "(--coupler); a standalone run writes no checkpoints");
        }
        const fsi::fluid::RunSummary summary = fsi::fluid::run_fluid_case(options);
        fsi::core::log_info("fluid", summary.line());
        return 0;
    } catch (const fsi::core::ConfigError& error) {
        fsi::core::log_error("fluid", error.what());
        return 2;
    } catch (const fsi::core::Error& error) {
        fsi::core::log_error("fluid", error.what());
        return 1;
    } catch (const std::exception& error) {
        fsi::core::log_error("fluid", std::string("internal error: ") + error.what());
        return 1;
    }
}
