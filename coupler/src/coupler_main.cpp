#include "fsi/coupler/coupler_main.hpp"

#include "fsi/core/endpoint.hpp"
#include "fsi/core/output.hpp"
#include "fsi/coupler/coupler.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace fsi::coupler {
namespace {

volatile std::sig_atomic_t g_stop_requested = 0;

extern "C" void request_stop(int) {
    g_stop_requested = 1;
}

struct CouplerCommandLine {
    std::string bind_endpoint;
    std::filesystem::path case_file;
    std::filesystem::path output_dir;
    std::vector<std::string> overrides;
    bool force = false;
    bool quiet = false;
    std::filesystem::path restart;     // --restart DIR: continue from its last complete checkpoint
    std::filesystem::path keys_dir;    // --keys DIR: CURVE on tcp://
    std::filesystem::path record_file; // --record FILE
};

CouplerCommandLine parse(int argc, const char* const* argv) {
    CouplerCommandLine line;
    std::string case_file;
    std::string output_dir;
    CLI::App app{"Coupler of a partitioned fluid-structure run: owns the clock, routes the "
                 "interface data between fluid_solver and solid_solver (docs/coupling.md)",
                 "coupler"};
    app.add_option("--bind", line.bind_endpoint,
                   "endpoint to listen on, e.g. tcp://*:5555 or ipc:///tmp/run/coupler.ipc")
        ->required()
        ->type_name("ENDPOINT");
    app.add_option("--case", case_file, "case file (TOML)")
        ->required()
        ->check(CLI::ExistingFile)
        ->type_name("FILE");
    app.add_option("--output", output_dir,
                   "output directory (default: output/<case file stem>); refused if it exists "
                   "and is not empty, unless --force")
        ->type_name("DIR");
    app.add_option("--set", line.overrides,
                   "override a case-file value, e.g. --set coupling.window=1e-3 (repeatable)")
        ->type_name("KEY=VALUE")
        ->allow_extra_args(false);
    app.add_flag("--force", line.force, "write into an existing, non-empty output directory");
    app.add_flag("--quiet", line.quiet, "no progress lines");
    std::string keys;
    app.add_option("--keys", keys,
                   "tcp:// only: CURVE keys (coupler.secret, fluid.public, solid.public; made by "
                   "./fsi keys DIR): encrypt, and accept only the fluid's and the solid's keys")
        ->type_name("DIR");
    std::string record;
    app.add_option("--record", record,
                   "write every message to and from the solid to FILE, for the conformance kit's "
                   "replay of the fluid's side against a solid alone (fsi_conform --replay FILE)")
        ->type_name("FILE");
    std::string restart;
    app.add_option("--restart", restart,
                   "continue the run whose coupler output is in DIR from its last complete "
                   "checkpoint (the outputs continue there; --output is DIR or omitted)")
        ->type_name("DIR");
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        std::cout << app.help();
        std::exit(EXIT_SUCCESS);
    } catch (const CLI::ParseError& error) {
        throw core::ConfigError(std::string("coupler: ") + error.what() + " (see coupler --help)");
    }
    core::check_ipc_path_length(line.bind_endpoint, "coupler: --bind"); // before binding
    line.case_file = case_file;
    line.keys_dir = keys;
    line.record_file = record;
    line.restart = restart;
    if (!restart.empty() && !output_dir.empty() &&
        std::filesystem::weakly_canonical(output_dir) !=
            std::filesystem::weakly_canonical(restart)) {
        throw core::ConfigError("coupler: --restart " + restart +
                                " continues the outputs in that directory; --output " + output_dir +
                                " must be the same or omitted");
    }
    if (output_dir.empty()) {
        output_dir = restart;
    }
    line.output_dir = output_dir.empty() ? std::filesystem::path("output") / line.case_file.stem()
                                         : std::filesystem::path(output_dir);
    return line;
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

int run_coupler_program(int argc, const char* const* argv) {
    try {
        const CouplerCommandLine line = parse(argc, argv);
        const core::CaseConfig config = core::CaseConfig::load(line.case_file, line.overrides);
        CouplerSettings settings = read_coupler_settings(config);
        const std::string settings_scheme(coupling::to_string(settings.scheme));
        config.check_all_keys_used({"fluid", "solid"});
        if (line.restart.empty()) {
            core::prepare_output_directory(line.output_dir, line.force);
            core::write_text_file(line.output_dir / "config.resolved.toml", config.resolved_toml());
        }

        std::signal(SIGINT, request_stop);
        std::signal(SIGTERM, request_stop);
        CouplerOptions options;
        options.bind_endpoint = line.bind_endpoint;
        options.output_dir = line.output_dir;
        options.quiet = line.quiet;
        options.stop_requested = &g_stop_requested;
        options.restart = line.restart;
        options.keys_dir = line.keys_dir;
        options.record_file = line.record_file;
        options.max_message_bytes = static_cast<std::int64_t>(settings.max_message_mb * 1048576.0);
        options.resolved_config = config.resolved_toml();
        Coupler coupler(std::move(settings), std::move(options));
        const CouplerSummary summary = coupler.run();
        std::ostringstream report;
        report << std::setprecision(4) << "finished " << summary.windows << " windows in "
               << summary.wall_seconds << " s wall: fluid " << summary.fluid_substeps
               << " substeps, " << summary.fluid_wall_seconds << " s; solid "
               << summary.solid_substeps << " substeps, " << summary.solid_wall_seconds
               << " s; coupling overhead " << summary.overhead_seconds()
               << " s = " << 100.0 * summary.overhead_fraction() << " % of the wall time"
               << "; interface energy at most " << summary.max_energy_ratio
               << " x the fluid's available energy";
        core::log_info("coupler", report.str());
        write_timing(line.output_dir / "timing.toml", summary, settings_scheme);
        return 0;
    } catch (const core::ConfigError& error) {
        core::log_error("coupler", error.what()); // a bad case, command line or checkpoint
        return 2;
    } catch (const std::exception& error) {
        core::log_error("coupler", error.what());
        return 1;
    }
}

} // namespace fsi::coupler
