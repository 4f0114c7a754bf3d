#include "fsi/fluid/run.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/output.hpp"
#include "fsi/fluid/probes.hpp"
#include "fsi/fluid/scene.hpp"
#include "fsi/fluid/snapshot.hpp"
#include "fsi/fluid/solver.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

namespace fsi::fluid {

namespace {} // namespace

std::string RunSummary::line() const {
    std::ostringstream s;
    s.precision(4);
    const double particle_steps = static_cast<double>(fluid_particles) * static_cast<double>(steps);
    s << "fluid run finished: t = " << time << " s, " << steps << " steps, " << fluid_particles
      << " fluid + " << ghost_particles << " ghost particles, " << wall_seconds << " s wall, "
      << (wall_seconds > 0 ? particle_steps / wall_seconds : 0.0) << " particle-steps/s, "
      << total_fallbacks << " shape-tensor fallbacks (particle-evaluations), " << guard_events
      << " wall-guard events";
    return s.str();
}

RunSummary run_fluid_case(const core::RunOptions& options) {
    const core::CaseConfig config = core::CaseConfig::load(options.case_file, options.overrides);
    const FluidScene scene = build_scene(config);
    config.check_all_keys_used({"solid", "coupling"});
    core::prepare_output_directory(options.output_dir, options.force);
    core::write_text_file(options.output_dir / "config.resolved.toml", config.resolved_toml());

    FluidSolver solver(scene.parameters, scene.fluid, scene.walls, scene.motion);
    FluidProbes probes(scene.probes, scene.tank_inner, scene.motion, scene.closed_top);
    core::SnapshotWriter snapshots(options.output_dir, "fluid");
    core::ProbeWriter probe_writer(options.output_dir / "probes.csv", probes.columns());
    FluidSnapshot buffers(solver);
    std::vector<double> values;
    values.reserve(probes.columns().size());

    {
        std::ostringstream s;
        s << "case " << scene.name << ": " << solver.fluid_count() << " fluid particles, "
          << solver.ghost_count() << " wall ghosts, dx = " << scene.parameters.dx
          << " m, mu = " << scene.parameters.viscosity
          << " Pa s, c0 = " << scene.parameters.sound_speed << " m/s";
        core::log_info("fluid", s.str());
    }

    const auto start = std::chrono::steady_clock::now();
    solver.evaluate_rates();
    double dt =
        scene.fixed_time_step > 0.0 ? scene.fixed_time_step : solver.stable_time_step().value();
    buffers.write(snapshots, solver);
    probes.evaluate(solver, dt, values);
    probe_writer.write(solver.time(), values);
    double next_output = scene.output_interval;
    double next_probe = scene.probe_interval;
    core::Progress progress("fluid", scene.t_end, options.quiet);
    const double eps = 1e-9 * scene.t_end;
    while (solver.time() < scene.t_end - eps) {
        dt =
            scene.fixed_time_step > 0.0 ? scene.fixed_time_step : solver.stable_time_step().value();
        dt = std::min(dt, scene.t_end - solver.time());
        try {
            solver.step(dt);
        } catch (const core::SimulationError&) {
            buffers.write(snapshots, solver); // the last good state (restored by step)
            throw;
        }
        if (solver.time() >= next_probe - eps) {
            probes.evaluate(solver, dt, values);
            probe_writer.write(solver.time(), values);
            next_probe += scene.probe_interval *
                          std::floor((solver.time() - next_probe) / scene.probe_interval + 1.0);
        }
        if (solver.time() >= next_output - eps) {
            buffers.write(snapshots, solver);
            next_output += scene.output_interval *
                           std::floor((solver.time() - next_output) / scene.output_interval + 1.0);
        }
        progress.update(solver.time(), solver.step_count());
    }
    progress.finish(solver.time(), solver.step_count());

    RunSummary summary;
    summary.steps = solver.step_count();
    summary.time = solver.time();
    summary.fluid_particles = solver.fluid_count();
    summary.ghost_particles = solver.ghost_count();
    summary.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    summary.total_fallbacks = solver.total_fallbacks();
    summary.guard_events = solver.guard_events();
    return summary;
}

} // namespace fsi::fluid
