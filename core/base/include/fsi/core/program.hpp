#pragma once
// How every program of the project ends (docs/programs.md, "Exit codes"). Its main is
//
//     int main(int argc, char** argv) {
//         return fsi::core::run_program("fluid_solver", "fluid", [&] { ... return 0; });
//     }
//
// and run_program maps what the body throws to the exit code, with one log line on stderr
// "[<component>] error: <program>: <message>" (the program is not named twice when the
// message or the tag names it already):
//   core::ConfigError  exit 2  a bad command line, case file or checkpoint: the input is wrong
//   core::Error        exit 1  the run failed: unstable, a lost or failed peer, an aborted run
//   anything else      exit 1  "internal error: <what>" (a bug, out of memory, ...)
// Otherwise the body's own return value is the exit code (0: success).

#include <functional>
#include <string>
#include <string_view>

namespace fsi::core {

inline constexpr int kExitSuccess = 0;
inline constexpr int kExitFailure = 1;     // the run failed (core::Error) or an internal error
inline constexpr int kExitConfigError = 2; // bad command line, case file or checkpoint

int run_program(std::string_view program, std::string_view component,
                const std::function<int()>& body) noexcept;

// The message of the log line: "<program>: <message>", or the message as it is when the
// component (the log line's tag) is the program or the message starts with "<program>:" or
// "<program> " already.
std::string program_message(std::string_view program, std::string_view component,
                            std::string_view message);

} // namespace fsi::core
