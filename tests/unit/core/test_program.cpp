// core::run_program: the exit code and the one log line of every program (docs/programs.md).

#include "fsi/core/error.hpp"
#include "fsi/core/program.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace {

using fsi::core::run_program;

// Runs the body through run_program; returns the exit code and what went to stderr.
std::pair<int, std::string> run(const std::function<int()>& body,
                                const std::string& program = "fluid_solver",
                                const std::string& component = "fluid") {
    testing::internal::CaptureStderr();
    const int code = run_program(program, component, body);
    return {code, testing::internal::GetCapturedStderr()};
}

TEST(CoreRunProgram, ReturnsTheBodysCodeAndLogsNothing) {
    EXPECT_EQ(run([] { return 0; }), std::make_pair(0, std::string()));
    EXPECT_EQ(run([] { return 1; }), std::make_pair(1, std::string())); // e.g. a failed check
}

TEST(CoreRunProgram, ConfigErrorIsExitTwoWithOneLineNamingTheProgram) {
    const auto [code, text] = run([]() -> int { throw fsi::core::ConfigError("case.t_end: < 0"); });
    EXPECT_EQ(code, 2);
    EXPECT_EQ(text, "[fluid] error: fluid_solver: case.t_end: < 0\n");
}

TEST(CoreRunProgram, OtherErrorsAreExitOne) {
    const auto [simulation, text] =
        run([]() -> int { throw fsi::core::SimulationError("particle 3 left the tank"); });
    EXPECT_EQ(simulation, 1);
    EXPECT_EQ(text, "[fluid] error: fluid_solver: particle 3 left the tank\n");
    const auto [lost, lost_text] = run([]() -> int { throw fsi::core::Error("lost the coupler"); });
    EXPECT_EQ(lost, 1);
    EXPECT_EQ(lost_text, "[fluid] error: fluid_solver: lost the coupler\n");
}

TEST(CoreRunProgram, AnythingElseIsAnInternalErrorExitOne) {
    const auto [code, text] = run([]() -> int { throw std::logic_error("index out of range"); });
    EXPECT_EQ(code, 1);
    EXPECT_EQ(text, "[fluid] error: fluid_solver: internal error: index out of range\n");
    const auto [unknown, unknown_text] = run([]() -> int { throw 42; });
    EXPECT_EQ(unknown, 1);
    EXPECT_EQ(unknown_text, "[fluid] error: fluid_solver: internal error: unknown exception\n");
}

TEST(CoreRunProgram, TheProgramIsNamedOnce) {
    // The message names it already (the command-line parser's messages do).
    const auto [code, text] = run([]() -> int {
        throw fsi::core::ConfigError("fluid_solver: --frobnicate: an unknown option");
    });
    EXPECT_EQ(code, 2);
    EXPECT_EQ(text, "[fluid] error: fluid_solver: --frobnicate: an unknown option\n");
    // The tag is the program (fake_fluid, fsi_keys, fsi_conform).
    const auto [fake, fake_text] =
        run([]() -> int { throw fsi::core::Error("run aborted"); }, "fake_fluid", "fake_fluid");
    EXPECT_EQ(fake, 1);
    EXPECT_EQ(fake_text, "[fake_fluid] error: run aborted\n");
    // A longer word that merely starts with the name is not the name.
    EXPECT_EQ(fsi::core::program_message("coupler", "x", "coupler_main failed"),
              "coupler: coupler_main failed");
}

} // namespace
