#include "fsi/solid/solid_run.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/output.hpp"
#include "fsi/solid/solid_case.hpp"
#include "fsi/solid/solid_snapshot.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace fsi::solid {

std::string SolidRunSummary::line() const {
    std::ostringstream s;
    s.precision(4);
    const double particle_steps = static_cast<double>(particles) * static_cast<double>(steps);
    s << "solid run finished: t = " << time << " s, " << steps << " steps, " << particles
      << " particles, " << wall_seconds << " s wall, "
      << (wall_seconds > 0 ? particle_steps / wall_seconds : 0.0) << " particle-steps/s";
    return s.str();
}

SolidRunSummary run_solid_case(const core::RunOptions& options) {
    const core::CaseConfig config = core::CaseConfig::load(options.case_file, options.overrides);
    const core::ConfigTable root = config.root();
    const core::CaseHeader header = core::read_case_header(root);
    const std::string& name = header.name;
    const double t_end = header.t_end;
    const double output_interval = header.output_interval;
    const double probe_interval = header.probe_interval;
    SolidCase solid_case = build_solid_case(root.table("solid"));
    config.check_all_keys_used({"fluid", "coupling"});
    core::prepare_output_directory(options.output_dir, options.force);
    core::write_text_file(options.output_dir / "config.resolved.toml", config.resolved_toml());

    SolidModel& model = *solid_case.model;
    {
        std::ostringstream s;
        s << "case " << name << ": " << model.size() << " particles, " << model.bonds().bond_count()
          << " bonds, dx = " << model.dx() << " m, horizon = " << model.parameters().horizon
          << " m, dt = " << solid_case.time_step
          << " s (dt_crit = " << solid_case.critical_time_step << " s)";
        if (solid_case.notch_bonds > 0) {
            s << ", " << solid_case.notch_bonds << " bonds cut by notches";
        }
        core::log_info("solid", s.str());
    }
    core::SnapshotWriter snapshots(options.output_dir, "solid");
    core::ProbeWriter probe_writer(options.output_dir / "probes.csv",
                                   probe_columns(solid_case.probes));
    SolidSnapshot buffers(model);
    std::vector<double> values;

    const auto start = std::chrono::steady_clock::now();
    buffers.write(snapshots, model);
    std::int64_t last_snapshot_step = model.step_count();
    sample_probes(solid_case.probes, model, values);
    probe_writer.write(model.time(), values);
    double next_output = output_interval;
    double next_probe = probe_interval;
    core::Progress progress("solid", t_end, options.quiet);
    const double eps = 1e-9 * t_end;
    std::int64_t released = 0;
    const double settled = model.last_ramp_time();
    bool converged = false;
    while (model.time() < t_end - eps && !converged) {
        const double dt = std::min(solid_case.time_step, t_end - model.time());
        try {
            model.step(dt);
        } catch (const core::SimulationError&) {
            buffers.write(snapshots, model);
            throw;
        }
        if (model.released_count() != released) {
            std::ostringstream s;
            s << "t = " << model.time() << " s: " << model.released_count() - released
              << " particle(s) lost their last usable bonds and were released (total "
              << model.released_count() << ")";
            core::log_info("solid", s.str());
            released = model.released_count();
        }
        if (solid_case.residual_tolerance > 0.0 && model.time() >= settled - eps &&
            model.relative_residual() < solid_case.residual_tolerance) {
            converged = true;
            std::ostringstream s;
            s << "converged: relative residual " << model.relative_residual() << " < "
              << solid_case.residual_tolerance << " after " << model.step_count()
              << " steps (t = " << model.time() << ")";
            core::log_info("solid", s.str());
        }
        if (model.time() >= next_probe - eps || converged) {
            sample_probes(solid_case.probes, model, values);
            probe_writer.write(model.time(), values);
            next_probe +=
                probe_interval * std::floor((model.time() - next_probe) / probe_interval + 1.0);
        }
        if (model.time() >= next_output - eps || converged) {
            buffers.write(snapshots, model);
            last_snapshot_step = model.step_count();
            next_output +=
                output_interval * std::floor((model.time() - next_output) / output_interval + 1.0);
        }
        progress.update(model.time(), model.step_count());
    }
    progress.finish(model.time(), model.step_count());
    if (solid_case.residual_tolerance > 0.0 && !converged) {
        std::ostringstream s;
        s << "not converged: relative residual " << model.relative_residual()
          << " is above [solid.damping] tolerance = " << solid_case.residual_tolerance
          << " at t_end = " << t_end;
        core::log_warning("solid", s.str());
    }
    if (last_snapshot_step != model.step_count()) {
        buffers.write(snapshots, model); // the final state is always in the file
    }

    SolidRunSummary summary;
    summary.steps = model.step_count();
    summary.time = model.time();
    summary.particles = model.size();
    summary.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
}

} // namespace fsi::solid
