#include "fsi/fem/fem_case.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/output.hpp"
#include "fsi/fem/elastic_model.hpp"
#include "fsi/fem/fem_adapter.hpp"
#include "fsi/fem/fem_output.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

namespace fsi::fem {

FemCase load_fem_case(const core::RunOptions& options, bool coupled) {
    core::CaseConfig config = core::CaseConfig::load(options.case_file, options.overrides);
    const core::ConfigTable root = config.root();
    core::CaseHeader header = core::read_case_header(root);
    const core::ConfigTable solid = root.table("solid");
    FemSettings settings = read_fem_settings(solid);
    config.check_all_keys_used({"fluid", "coupling"});
    if (!coupled && settings.analysis == Analysis::dynamic && settings.time_step == 0.0) {
        solid.table("fem").fail("time_step", "a stand-alone dynamic run needs a time step > 0 "
                                             "(0 means one step per coupling window)");
    }
    return FemCase{std::move(config), std::move(header), std::move(settings)};
}

std::string FemRunSummary::line() const {
    std::ostringstream s;
    s.precision(4);
    s << "fem solid run finished: t = " << time << " s, " << steps << " steps, "
      << newton_iterations << " Newton iterations, " << cells << " cells, " << dofs << " dofs, "
      << wall_seconds << " s wall";
    return s.str();
}

namespace {

std::string describe_model(const FemCase& fem_case, const ElasticModel& model) {
    const FemSettings& s = fem_case.settings;
    std::ostringstream line;
    line << "case " << fem_case.header.name << ": " << model.mesh().n_active_cells() << " Q"
         << s.degree << " cells, " << model.dof_count() << " dofs, element size " << s.element_size
         << " m, "
         << (s.material.model == MaterialModel::saint_venant_kirchhoff ? "St.VK" : "linear elastic")
         << ", plane " << (s.plane == PlaneModel::plane_stress ? "stress" : "strain");
    if (s.analysis == Analysis::statics) {
        line << ", static in " << s.load_steps << " load step(s)";
    } else {
        line << ", "
             << (s.integrator == TimeIntegrator::newmark ? "Newmark (average acceleration)"
                                                         : "generalized-alpha")
             << ", dt <= " << s.time_step << " s";
    }
    return line.str();
}

} // namespace

FemRunSummary run_fem_case(const FemCase& fem_case, const core::RunOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    const FemSettings& settings = fem_case.settings;
    const core::CaseHeader& header = fem_case.header;
    ElasticModel model(settings);
    const ProbeSet probes(model, settings.probes);
    core::prepare_output_directory(options.output_dir, options.force);
    core::write_text_file(options.output_dir / "config.resolved.toml",
                          fem_case.config.resolved_toml());
    core::log_info("solid", describe_model(fem_case, model));

    SnapshotSeries snapshots(options.output_dir, "solid");
    core::ProbeWriter probe_writer(options.output_dir / "probes.csv", probes.columns());
    std::vector<double> values;
    auto write_probes = [&] {
        probes.sample(model, values);
        probe_writer.write(model.time(), values);
    };
    FemRunSummary summary;
    core::Progress progress("solid", header.t_end, options.quiet);

    if (settings.analysis == Analysis::statics) {
        snapshots.write(model);
        write_probes();
        for (int s = 1; s <= settings.load_steps; ++s) {
            const double factor = static_cast<double>(s) / settings.load_steps;
            model.solve_static(factor, factor * header.t_end);
            summary.newton_iterations += model.last_iterations();
            write_probes();
            progress.update(model.time(), model.step_count());
        }
        snapshots.write(model);
    } else {
        model.initialize_dynamics();
        snapshots.write(model);
        write_probes();
        // Equal steps no longer than time_step that end exactly on t_end.
        const auto steps = static_cast<std::int64_t>(
            std::max(1.0, std::ceil(header.t_end / settings.time_step - 1e-9)));
        const double dt = header.t_end / static_cast<double>(steps);
        const double eps = 1e-9 * dt;
        double next_output = header.output_interval, next_probe = header.probe_interval;
        std::size_t last_snapshot = 0;
        for (std::int64_t n = 1; n <= steps; ++n) {
            try {
                model.step(dt);
            } catch (const core::SimulationError&) {
                snapshots.write(model); // the last converged state
                throw;
            }
            summary.newton_iterations += model.last_iterations();
            if (model.time() >= next_probe - eps || n == steps) {
                write_probes();
                next_probe += header.probe_interval *
                              std::floor((model.time() - next_probe) / header.probe_interval + 1.0);
            }
            if (model.time() >= next_output - eps) {
                snapshots.write(model);
                last_snapshot = static_cast<std::size_t>(n);
                next_output +=
                    header.output_interval *
                    std::floor((model.time() - next_output) / header.output_interval + 1.0);
            }
            progress.update(model.time(), model.step_count());
        }
        if (last_snapshot != static_cast<std::size_t>(steps)) {
            snapshots.write(model);
        }
    }
    progress.finish(model.time(), model.step_count());
    summary.time = model.time();
    summary.steps = model.step_count();
    summary.cells = model.mesh().n_active_cells();
    summary.dofs = model.dof_count();
    summary.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
}

void run_fem_solid(const core::RunOptions& options) {
    if (!options.coupler_endpoint.empty()) {
        run_coupled_fem(options);
        return;
    }
    const FemCase fem_case = load_fem_case(options, false);
    const FemRunSummary summary = run_fem_case(fem_case, options);
    core::log_info("solid", summary.line());
}

} // namespace fsi::fem
