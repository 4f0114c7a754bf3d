#include "fsi/coupler/coupler_main.hpp"

#include "fsi/core/endpoint.hpp"
#include "fsi/core/output.hpp"
#include "fsi/coupler/coupler.hpp"

#include <csignal>
#include <iomanip>
#include <sstream>

namespace fsi::coupler {
namespace {

volatile std::sig_atomic_t g_stop_requested = 0;

extern "C" void request_stop(int) {
    g_stop_requested = 1;
}

// The run's timing in the output directory, machine-readable (scripts/accuracy_cost.py).
void write_timing(const std::filesystem::path& file, const CouplerSummary& summary,
                  const std::string& scheme) {
    std::ostringstream toml;
    toml << std::setprecision(9)
         << "# Coupler timing of windows 1..N [s] (handshake excluded). Critical compute =\n"
            "# fluid + solid per window (serial: they alternate) or max(fluid, solid) (parallel);\n"
            "# overhead = wall - critical compute (docs/performance.md).\n"
         << "scheme = \"" << scheme << "\"\n"
         << "windows = " << summary.windows << "\n"
         << "fluid_substeps = " << summary.fluid_substeps << "\n"
         << "solid_substeps = " << summary.solid_substeps << "\n"
         << "wall_seconds = " << summary.wall_seconds << "\n"
         << "fluid_compute_seconds = " << summary.fluid_wall_seconds << "\n"
         << "solid_compute_seconds = " << summary.solid_wall_seconds << "\n"
         << "critical_compute_seconds = " << summary.critical_compute_seconds << "\n"
         << "overhead_seconds = " << summary.overhead_seconds() << "\n"
         << "overhead_fraction = " << summary.overhead_fraction() << "\n"
         << "# max(work on the solid, energy created by the interface) / available energy\n"
         << "max_energy_ratio = " << summary.max_energy_ratio << "\n"
         << "# largest amplification factor of the alternating interface residual (nan: none)\n"
         << "max_residual_amplification = " << summary.max_amplification << "\n";
    core::write_text_file(file, toml.str());
}

} // namespace

int run_coupler_program(const core::CommandLine& line) {
    const core::RunOptions& run = line.run;
    const core::CaseConfig config = core::CaseConfig::load(run.case_file, run.overrides);
    CouplerSettings settings = read_coupler_settings(config);
    const std::string settings_scheme(coupling::to_string(settings.scheme));
    config.check_all_keys_used({"fluid", "solid"});
    if (run.restart.empty()) {
        core::prepare_output_directory(run.output_dir, run.force);
        core::write_text_file(run.output_dir / "config.resolved.toml", config.resolved_toml());
    }

    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
    CouplerOptions options;
    options.bind_endpoint = line.bind_endpoint;
    options.output_dir = run.output_dir;
    options.quiet = run.quiet;
    options.stop_requested = &g_stop_requested;
    options.restart = run.restart;
    options.keys_dir = run.keys_dir;
    options.record_file = line.record_file;
    options.max_message_bytes = static_cast<std::int64_t>(settings.max_message_mb * 1048576.0);
    options.resolved_config = config.resolved_toml();
    Coupler coupler(std::move(settings), std::move(options));
    const CouplerSummary summary = coupler.run();
    std::ostringstream report;
    report << std::setprecision(4) << "finished " << summary.windows << " windows in "
           << summary.wall_seconds << " s wall: fluid " << summary.fluid_substeps << " substeps, "
           << summary.fluid_wall_seconds << " s; solid " << summary.solid_substeps << " substeps, "
           << summary.solid_wall_seconds << " s; coupling overhead " << summary.overhead_seconds()
           << " s = " << 100.0 * summary.overhead_fraction() << " % of the wall time"
           << "; interface energy at most " << summary.max_energy_ratio
           << " x the fluid's available energy";
    core::log_info("coupler", report.str());
    write_timing(run.output_dir / "timing.toml", summary, settings_scheme);
    return 0;
}

} // namespace fsi::coupler
