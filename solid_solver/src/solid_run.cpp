#include "fsi/solid/solid_run.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/output.hpp"
#include "fsi/core/time_loop.hpp"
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

    // The solid model as the time loop sees it: the case's step, the released particles
    // logged, a damped static solve done once its residual is below the tolerance.
    class Stepper final : public core::Steppable {
      public:
        Stepper(SolidModel& model, const SolidCase& solid_case, core::SnapshotWriter& snapshots,
                core::ProbeWriter& probe_writer, SolidSnapshot& buffers, double t_end)
            : model_(model), case_(solid_case), snapshots_(snapshots), probe_writer_(probe_writer),
              buffers_(buffers), eps_(1e-9 * t_end), settled_(model.last_ramp_time()) {}
        double stable_time_step() override { return case_.time_step; }
        void advance(double /*t*/, double dt) override {
            model_.step(dt);
            if (model_.released_count() != released_) {
                std::ostringstream s;
                s << "t = " << model_.time() << " s: " << model_.released_count() - released_
                  << " particle(s) lost their last usable bonds and were released (total "
                  << model_.released_count() << ")";
                core::log_info("solid", s.str());
                released_ = model_.released_count();
            }
        }
        bool done_early(double /*t*/) override {
            if (case_.residual_tolerance > 0.0 && model_.time() >= settled_ - eps_ &&
                model_.relative_residual() < case_.residual_tolerance) {
                converged = true;
                std::ostringstream s;
                s << "converged: relative residual " << model_.relative_residual() << " < "
                  << case_.residual_tolerance << " after " << model_.step_count()
                  << " steps (t = " << model_.time() << ")";
                core::log_info("solid", s.str());
            }
            return converged;
        }
        void write_output(double /*t*/) override { buffers_.write(snapshots_, model_); }
        void write_probes(double /*t*/) override {
            sample_probes(case_.probes, model_, values_);
            probe_writer_.write(model_.time(), values_);
        }
        bool converged = false;

      private:
        SolidModel& model_;
        const SolidCase& case_;
        core::SnapshotWriter& snapshots_;
        core::ProbeWriter& probe_writer_;
        SolidSnapshot& buffers_;
        double eps_;
        double settled_;
        std::int64_t released_ = 0;
        std::vector<double> values_;
    };

    const auto start = std::chrono::steady_clock::now();
    Stepper stepper(model, solid_case, snapshots, probe_writer, buffers, t_end);
    core::TimeLoop loop("solid", 0.0, t_end, output_interval, probe_interval, options.quiet);
    loop.start(stepper);
    loop.run_to(stepper, t_end, core::StepRule::clip_last);
    loop.finish(stepper);
    if (solid_case.residual_tolerance > 0.0 && !stepper.converged) {
        std::ostringstream s;
        s << "not converged: relative residual " << model.relative_residual()
          << " is above [solid.damping] tolerance = " << solid_case.residual_tolerance
          << " at t_end = " << t_end;
        core::log_warning("solid", s.str());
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
