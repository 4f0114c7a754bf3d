#include "fsi/fluid/fluid_run.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/output.hpp"
#include "fsi/core/time_loop.hpp"
#include "fsi/fluid/fluid_case.hpp"
#include "fsi/fluid/fluid_model.hpp"
#include "fsi/fluid/fluid_probes.hpp"
#include "fsi/fluid/fluid_snapshot.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

namespace fsi::fluid {

std::string FluidRunSummary::line() const {
    std::ostringstream s;
    s.precision(4);
    const double particle_steps = static_cast<double>(fluid_particles) * static_cast<double>(steps);
    s << "fluid run finished: t = " << time << " s, " << steps << " steps, " << fluid_particles
      << " fluid + " << ghost_particles << " ghost particles, " << wall_seconds << " s wall, "
      << (wall_seconds > 0 ? particle_steps / wall_seconds : 0.0) << " particle-steps/s, "
      << total_fallbacks << " shape-tensor fallbacks (particle-evaluations), " << guard_events
      << " wall-guard events, " << removed_particles
      << " fluid particles removed through the open top (mass " << removed_mass
      << (core::kDim == 2 ? " kg/m)" : " kg)");
    return s.str();
}

void log_removed_particles(const FluidModel& solver) {
    const auto removed = solver.last_removed();
    // The counts after each of them, in the order they were found (storage order).
    std::int64_t count = solver.removed_count() - static_cast<std::int64_t>(removed.size());
    double mass = solver.removed_mass();
    for (const RemovedParticle& particle : removed) {
        mass -= particle.mass;
    }
    for (const RemovedParticle& particle : removed) {
        ++count;
        mass += particle.mass;
        core::log_info("fluid",
                       describe_removal(particle, solver.time(), solver.step_count(), count, mass));
    }
}

FluidRunSummary run_fluid_case(const core::RunOptions& options) {
    const core::CaseConfig config = core::CaseConfig::load(options.case_file, options.overrides);
    const FluidCase scene = build_fluid_case(config);
    config.check_all_keys_used({"solid", "coupling"});
    core::prepare_output_directory(options.output_dir, options.force);
    core::write_text_file(options.output_dir / "config.resolved.toml", config.resolved_toml());

    FluidModel solver(scene.parameters, scene.fluid, scene.walls, scene.motion);
    FluidProbes probes(scene.probes, scene.tank_inner, scene.motion, scene.closed_top);
    core::SnapshotWriter snapshots(options.output_dir, "fluid");
    core::ProbeWriter probe_writer(options.output_dir / "probes.csv", probes.columns());
    FluidSnapshot buffers(solver);

    {
        std::ostringstream s;
        s << "case " << scene.name << ": " << solver.fluid_count() << " fluid particles, "
          << solver.ghost_count() << " wall ghosts, dx = " << scene.parameters.dx
          << " m, mu = " << scene.parameters.viscosity
          << " Pa s, c0 = " << scene.parameters.sound_speed << " m/s";
        core::log_info("fluid", s.str());
    }

    // The fluid model as the time loop sees it: the case's fixed step or the stable one, and
    // the probes evaluated with the last step size.
    class Stepper final : public core::Steppable {
      public:
        Stepper(FluidModel& solver, FluidProbes& probes, core::SnapshotWriter& snapshots,
                core::ProbeWriter& probe_writer, FluidSnapshot& buffers, double fixed_step)
            : solver_(solver), probes_(probes), snapshots_(snapshots), probe_writer_(probe_writer),
              buffers_(buffers), fixed_step_(fixed_step) {
            values_.reserve(probes.columns().size());
            solver_.evaluate_rates();
            last_dt_ = stable_time_step();
        }
        double stable_time_step() override {
            return fixed_step_ > 0.0 ? fixed_step_ : solver_.stable_time_step().value();
        }
        void advance(double /*t*/, double dt) override {
            solver_.step(dt);
            log_removed_particles(solver_);
            last_dt_ = dt;
        }
        void write_output(double /*t*/) override { buffers_.write(snapshots_, solver_); }
        void write_probes(double /*t*/) override {
            probes_.evaluate(solver_, last_dt_, values_);
            probe_writer_.write(solver_.time(), values_);
        }

      private:
        FluidModel& solver_;
        FluidProbes& probes_;
        core::SnapshotWriter& snapshots_;
        core::ProbeWriter& probe_writer_;
        FluidSnapshot& buffers_;
        double fixed_step_;
        double last_dt_ = 0.0;
        std::vector<double> values_;
    };

    const auto start = std::chrono::steady_clock::now();
    Stepper stepper(solver, probes, snapshots, probe_writer, buffers, scene.fixed_time_step);
    core::TimeLoop loop("fluid", 0.0, scene.t_end, scene.output_interval, scene.probe_interval,
                        options.quiet);
    loop.start(stepper);
    loop.run_to(stepper, scene.t_end, core::StepRule::clip_last);
    loop.finish(stepper);

    FluidRunSummary summary;
    summary.steps = solver.step_count();
    summary.time = solver.time();
    summary.fluid_particles = solver.fluid_count();
    summary.ghost_particles = solver.ghost_count();
    summary.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    summary.total_fallbacks = solver.total_fallbacks();
    summary.guard_events = solver.guard_events();
    summary.removed_particles = solver.removed_count();
    summary.removed_mass = solver.removed_mass();
    return summary;
}

} // namespace fsi::fluid
