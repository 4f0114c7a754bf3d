// The command line of every program that runs a case (command_line.hpp, config.hpp).

#include "fsi/core/command_line.hpp"
#include "fsi/core/config.hpp"
#include "fsi/core/endpoint.hpp"

#include <CLI/CLI.hpp>

#include <cstdlib>
#include <iostream>

namespace fsi::core {

CommandLine parse_program_command_line(int argc, const char* const* argv, std::string_view program,
                                       std::string_view description, ProgramKind kind) {
    const bool coupler = kind == ProgramKind::coupler;
    CommandLine line;
    RunOptions& options = line.run;
    std::string case_file;
    std::string output_dir;

    CLI::App app{std::string(description), std::string(program)};
    CLI::Validator existing_file = CLI::ExistingFile;
    existing_file.description(""); // the help shows "--case FILE", not "FILE:FILE"
    if (coupler) {
        app.add_option("--bind", line.bind_endpoint,
                       "endpoint to listen on, e.g. tcp://*:5555 or ipc:///tmp/run/coupler.ipc")
            ->required()
            ->type_name("ENDPOINT");
    }
    app.add_option("--case", case_file, "case file (TOML)")
        ->required()
        ->check(existing_file)
        ->type_name("FILE");
    app.add_option("--output", output_dir,
                   "output directory (default: output/<case file stem>); refused if it exists "
                   "and is not empty, unless --force")
        ->type_name("DIR");
    app.add_option("--set", options.overrides,
                   coupler ? "override a case-file value, e.g. --set coupling.window=1e-3 (value "
                             "in TOML syntax; repeatable)"
                           : "override a case-file value, e.g. --set fluid.density=998 (value in "
                             "TOML syntax; repeatable)")
        ->type_name("KEY=VALUE")
        ->allow_extra_args(false);
    app.add_flag("--force", options.force, "write into an existing, non-empty output directory");
    app.add_flag("--quiet", options.quiet, "no progress lines");
    if (!coupler) {
        app.add_option("--coupler", options.coupler_endpoint,
                       "endpoint of the coupler, e.g. tcp://127.0.0.1:5555 (default: standalone "
                       "run)")
            ->type_name("ENDPOINT");
    }
    std::string keys;
    app.add_option("--keys", keys,
                   coupler ? "tcp:// only: CURVE keys (coupler.secret, fluid.public, solid.public; "
                             "made by ./fsi keys DIR): encrypt, and accept only the fluid's and "
                             "the solid's keys"
                           : "with a tcp:// --coupler: CURVE keys (<role>.secret, <role>.public, "
                             "coupler.public; made by ./fsi keys DIR): encrypt, and accept only "
                             "that coupler")
        ->type_name("DIR");
    std::string record;
    if (coupler) {
        app.add_option("--record", record,
                       "write every message to and from the solid to FILE, for the conformance "
                       "kit's replay of the fluid's side against a solid alone (fsi_conform "
                       "--replay FILE)")
            ->type_name("FILE");
    }
    std::string restart;
    app.add_option("--restart", restart,
                   coupler ? "continue the run whose coupler output is in DIR from its last "
                             "complete checkpoint (the outputs continue there; --output is DIR "
                             "or omitted)"
                           : "continue the run whose output is in DIR from its last complete "
                             "checkpoint (the outputs continue there)")
        ->type_name("DIR");

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        std::cout << app.help();
        std::exit(EXIT_SUCCESS);
    } catch (const CLI::ParseError& e) {
        throw ConfigError(std::string(program) + ": " + e.what() + " (see " + std::string(program) +
                          " --help)");
    }

    // Before anything is bound or connected: a too long ipc:// path is said as such, not as
    // ZeroMQ's "File name too long" or a participant that waits for a coupler it never reaches.
    check_ipc_path_length(options.coupler_endpoint, std::string(program) + ": --coupler");
    check_ipc_path_length(line.bind_endpoint, std::string(program) + ": --bind");
    options.case_file = case_file;
    options.keys_dir = keys;
    options.restart = restart;
    line.record_file = record;
    if (!restart.empty() && !output_dir.empty() &&
        std::filesystem::weakly_canonical(output_dir) !=
            std::filesystem::weakly_canonical(restart)) {
        throw ConfigError(std::string(program) + ": --restart " + restart +
                          " continues the outputs in that directory; --output " + output_dir +
                          " must be the same or omitted");
    }
    if (output_dir.empty()) {
        output_dir = restart;
    }
    options.output_dir = output_dir.empty()
                             ? std::filesystem::path("output") / options.case_file.stem()
                             : std::filesystem::path(output_dir);
    return line;
}

void require_coupled_for_restart(const RunOptions& options, std::string_view program) {
    if (options.coupler_endpoint.empty() && !options.restart.empty()) {
        throw ConfigError(std::string(program) + ": --restart continues coupled runs only "
                                                 "(--coupler); a standalone run writes no "
                                                 "checkpoints");
    }
}

RunOptions parse_command_line(int argc, const char* const* argv, std::string_view program,
                              std::string_view description) {
    return parse_program_command_line(argc, argv, program, description, ProgramKind::participant)
        .run;
}

} // namespace fsi::core
