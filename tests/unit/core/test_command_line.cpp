// Command line of the three programs: options, defaults, and errors as ConfigError.

#include "fsi/core/command_line.hpp"
#include "fsi/core/config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace {

using fsi::core::ConfigError;
using fsi::core::RunOptions;

const std::string kCaseFile = std::string(FSI_SOURCE_DIR) + "/tests/data/cases/minimal.toml";

RunOptions parse(std::vector<std::string> arguments) {
    arguments.insert(arguments.begin(), "fluid_solver");
    std::vector<const char*> argv;
    for (const auto& argument : arguments) {
        argv.push_back(argument.c_str());
    }
    return fsi::core::parse_command_line(static_cast<int>(argv.size()), argv.data(), "fluid_solver",
                                         "ULPH fluid solver");
}

std::string error_of(std::vector<std::string> arguments) {
    try {
        parse(std::move(arguments));
    } catch (const ConfigError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected a ConfigError";
    return {};
}

TEST(CoreCommandLine, ReadsEveryOption) {
    const RunOptions options =
        parse({"--case", kCaseFile, "--output", "runs/a", "--set", "fluid.density=998", "--force",
               "--quiet", "--coupler", "tcp://127.0.0.1:5555"});
    EXPECT_EQ(options.case_file, std::filesystem::path(kCaseFile));
    EXPECT_EQ(options.output_dir, std::filesystem::path("runs/a"));
    EXPECT_EQ(options.overrides, (std::vector<std::string>{"fluid.density=998"}));
    EXPECT_TRUE(options.force);
    EXPECT_TRUE(options.quiet);
    EXPECT_EQ(options.coupler_endpoint, "tcp://127.0.0.1:5555");
}

TEST(CoreCommandLine, DefaultsAreStandaloneRunIntoOutputCaseStem) {
    const RunOptions options = parse({"--case", kCaseFile});
    EXPECT_EQ(options.output_dir, std::filesystem::path("output/minimal"));
    EXPECT_TRUE(options.overrides.empty());
    EXPECT_FALSE(options.force);
    EXPECT_FALSE(options.quiet);
    EXPECT_TRUE(options.coupler_endpoint.empty());
}

TEST(CoreCommandLine, RepeatedSetIsCollectedInOrder) {
    const RunOptions options =
        parse({"--case", kCaseFile, "--set", "a=1", "--set=b=[1, 2]", "--set", "case.name=my run"});
    EXPECT_EQ(options.overrides, (std::vector<std::string>{"a=1", "b=[1, 2]", "case.name=my run"}));
}

TEST(CoreCommandLine, MissingCaseIsAnError) {
    const std::string message = error_of({"--force"});
    EXPECT_NE(message.find("--case"), std::string::npos) << message;
    EXPECT_NE(message.find("fluid_solver --help"), std::string::npos) << message;
}

TEST(CoreCommandLine, NonexistentCaseFileIsNamed) {
    const std::string message = error_of({"--case", "no/such/case.toml"});
    EXPECT_NE(message.find("no/such/case.toml"), std::string::npos) << message;
}

TEST(CoreCommandLine, UnknownOptionAndStrayArgumentAreErrors) {
    const std::string unknown = error_of({"--case", kCaseFile, "--frobnicate"});
    EXPECT_NE(unknown.find("--frobnicate"), std::string::npos) << unknown;
    // --set takes exactly one key=value; a second word is not silently taken as an override.
    const std::string stray = error_of({"--case", kCaseFile, "--set", "a=1", "b=2"});
    EXPECT_NE(stray.find("b=2"), std::string::npos) << stray;
}

TEST(CoreCommandLine, SetWithoutValueIsAnError) {
    const std::string message = error_of({"--case", kCaseFile, "--set"});
    EXPECT_NE(message.find("--set"), std::string::npos) << message;
}

TEST(CoreCommandLine, HelpPrintsUsageAndExitsWithZero) {
    // The death-test child sends stdout to stderr, where EXPECT_EXIT matches the usage text.
    EXPECT_EXIT(
        {
            std::cout.rdbuf(std::cerr.rdbuf());
            parse({"--help"});
        },
        testing::ExitedWithCode(0), "ULPH fluid solver(.|\n)*--case(.|\n)*--set(.|\n)*--coupler");
}

} // namespace

namespace {

using fsi::core::CommandLine;
using fsi::core::ProgramKind;

CommandLine parse_as(ProgramKind kind, std::vector<std::string> arguments) {
    const std::string program = kind == ProgramKind::coupler ? "coupler" : "solid_solver";
    arguments.insert(arguments.begin(), program);
    std::vector<const char*> argv;
    for (const auto& argument : arguments) {
        argv.push_back(argument.c_str());
    }
    return fsi::core::parse_program_command_line(static_cast<int>(argv.size()), argv.data(),
                                                 program, "test program", kind);
}

std::string error_as(ProgramKind kind, std::vector<std::string> arguments) {
    try {
        parse_as(kind, std::move(arguments));
    } catch (const ConfigError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected a ConfigError";
    return {};
}

TEST(CoreCommandLine, CouplerReadsItsOwnOptions) {
    const CommandLine line =
        parse_as(ProgramKind::coupler, {"--bind", "tcp://*:5555", "--case", kCaseFile, "--output",
                                        "runs/c", "--set", "coupling.window=1e-3", "--force",
                                        "--quiet", "--keys", "keys", "--record", "runs/solid.rec"});
    EXPECT_EQ(line.bind_endpoint, "tcp://*:5555");
    EXPECT_EQ(line.record_file, std::filesystem::path("runs/solid.rec"));
    EXPECT_EQ(line.run.case_file, std::filesystem::path(kCaseFile));
    EXPECT_EQ(line.run.output_dir, std::filesystem::path("runs/c"));
    EXPECT_EQ(line.run.overrides, (std::vector<std::string>{"coupling.window=1e-3"}));
    EXPECT_TRUE(line.run.force);
    EXPECT_TRUE(line.run.quiet);
    EXPECT_EQ(line.run.keys_dir, std::filesystem::path("keys"));
    EXPECT_TRUE(line.run.coupler_endpoint.empty());
}

TEST(CoreCommandLine, CouplerNeedsBindAndHasNoCouplerOption) {
    const std::string no_bind = error_as(ProgramKind::coupler, {"--case", kCaseFile});
    EXPECT_NE(no_bind.find("--bind"), std::string::npos) << no_bind;
    EXPECT_EQ(no_bind.rfind("coupler: ", 0), 0u) << no_bind;
    const std::string coupler_option = error_as(
        ProgramKind::coupler, {"--bind", "ipc:///tmp/x", "--case", kCaseFile, "--coupler", "y"});
    EXPECT_NE(coupler_option.find("--coupler"), std::string::npos) << coupler_option;
}

TEST(CoreCommandLine, ParticipantHasNoBindNorRecord) {
    const std::string bind =
        error_as(ProgramKind::participant, {"--case", kCaseFile, "--bind", "tcp://*:5555"});
    EXPECT_NE(bind.find("--bind"), std::string::npos) << bind;
    EXPECT_EQ(bind.rfind("solid_solver: ", 0), 0u) << bind;
    const std::string record =
        error_as(ProgramKind::participant, {"--case", kCaseFile, "--record", "x.rec"});
    EXPECT_NE(record.find("--record"), std::string::npos) << record;
}

TEST(CoreCommandLine, CouplerRestartContinuesItsOutput) {
    const CommandLine line = parse_as(ProgramKind::coupler, {"--bind", "ipc:///tmp/x", "--case",
                                                             kCaseFile, "--restart", "runs/c"});
    EXPECT_EQ(line.run.output_dir, std::filesystem::path("runs/c"));
    const std::string other =
        error_as(ProgramKind::coupler, {"--bind", "ipc:///tmp/x", "--case", kCaseFile, "--restart",
                                        "runs/c", "--output", "runs/d"});
    EXPECT_NE(other.find("must be the same or omitted"), std::string::npos) << other;
}

TEST(CoreCommandLine, RestartWithoutCouplerIsRefusedForAStandaloneRun) {
    RunOptions options;
    options.restart = "runs/a";
    try {
        fsi::core::require_coupled_for_restart(options, "solid_solver");
        ADD_FAILURE() << "expected a ConfigError";
    } catch (const ConfigError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("solid_solver: --restart", 0), 0u) << e.what();
    }
    options.coupler_endpoint = "ipc:///tmp/x";
    EXPECT_NO_THROW(fsi::core::require_coupled_for_restart(options, "solid_solver"));
}

} // namespace
