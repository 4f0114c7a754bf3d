// stability_tensile_box: water in a sealed box under uniform tension, the classic trigger of
// the SPH tensile instability (Swegle et al. 1995). The fluid scene is read from a case file
// like fluid_solver's (tests/stability/tensile_box.toml); its own table [tension] sets the
// initial state that the case-file schema has no key for:
//   initial_density_ratio  rho(0) / rho0 < 1: the fluid starts stretched, p < 0 everywhere
//                          (> 1: compressed, the control case)
//   jitter                 amplitude of a random initial displacement, fraction of dx
//   seed                   of that displacement (std::mt19937: the same run every time)
// Masses are rho(0) dx^d, so the stretched lattice is an equilibrium: any clumping is the
// instability growing from the jitter. Output as fluid_solver: fluid.h5/.xmf snapshots and
// config.resolved.toml. Exit 0 at t_end, 1 when the solver stops the run (the last good
// state is written first), 2 for a bad case file.
#include "fsi/core/config.hpp"
#include "fsi/core/error.hpp"
#include "fsi/core/output.hpp"
#include "fsi/fluid/fluid_case.hpp"
#include "fsi/fluid/fluid_model.hpp"
#include "fsi/fluid/fluid_snapshot.hpp"

#include <cmath>
#include <exception>
#include <random>
#include <sstream>

namespace {

using fsi::core::Vec;

int run(const fsi::core::RunOptions& options) {
    const fsi::core::CaseConfig config =
        fsi::core::CaseConfig::load(options.case_file, options.overrides);
    fsi::fluid::FluidCase scene = fsi::fluid::build_fluid_case(config);
    const fsi::core::ConfigTable tension = config.root().table("tension");
    const double ratio =
        tension.number("initial_density_ratio", fsi::core::in_range(0.6, 1.05, "rho/rho0"));
    const double jitter = tension.number_or("jitter", 0.01, fsi::core::in_range(0.0, 0.2, "dx"));
    const auto seed = static_cast<unsigned>(tension.integer_or("seed", 1, 0, 1 << 30));
    config.check_all_keys_used({"solid", "coupling"});
    fsi::core::prepare_output_directory(options.output_dir, options.force);
    fsi::core::write_text_file(options.output_dir / "config.resolved.toml", config.resolved_toml());

    const double rho0 = scene.parameters.rest_density;
    const double dx = scene.parameters.dx;
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    scene.fluid.density.assign(scene.fluid.position.size(), ratio * rho0);
    for (Vec& x : scene.fluid.position) {
        for (int d = 0; d < fsi::core::kDim; ++d) {
            x(d) += jitter * dx * uniform(random);
        }
    }

    fsi::fluid::FluidModel solver(scene.parameters, scene.fluid, scene.walls, scene.motion);
    fsi::core::SnapshotWriter snapshots(options.output_dir, "fluid");
    fsi::fluid::FluidSnapshot buffers(solver);
    {
        std::ostringstream s;
        s << scene.name << ": " << solver.fluid_count() << " fluid particles, "
          << solver.ghost_count() << " wall ghosts, rho(0) = " << ratio << " rho0, pressure "
          << (scene.parameters.pressure_gradient == fsi::fluid::PressureGradient::sph ? "SPH"
                                                                                      : "ULPH");
        fsi::core::log_info("tension", s.str());
    }
    solver.evaluate_rates();
    buffers.write(snapshots, solver);
    const double eps = 1e-9 * scene.t_end;
    double next_output = scene.output_interval;
    while (solver.time() < scene.t_end - eps) {
        const double dt = std::min(solver.stable_time_step().value(), scene.t_end - solver.time());
        try {
            solver.step(dt);
        } catch (const fsi::core::SimulationError&) {
            buffers.write(snapshots, solver); // the last good state (restored by step)
            throw;
        }
        if (solver.time() >= next_output - eps) {
            buffers.write(snapshots, solver);
            next_output += scene.output_interval;
        }
    }
    std::ostringstream s;
    s << "finished: t = " << solver.time() << " s, " << solver.step_count() << " steps";
    fsi::core::log_info("tension", s.str());
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        return run(fsi::core::parse_command_line(
            argc, argv, "stability_tensile_box",
            "water in a sealed box under uniform tension (tensile-instability test)"));
    } catch (const fsi::core::ConfigError& error) {
        fsi::core::log_error("tension", error.what());
        return 2;
    } catch (const fsi::core::Error& error) {
        fsi::core::log_error("tension", error.what());
        return 1;
    } catch (const std::exception& error) {
        fsi::core::log_error("tension", std::string("internal error: ") + error.what());
        return 1;
    }
}
