// Command line of the three programs: options, defaults, and errors as ConfigError.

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
