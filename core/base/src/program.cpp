// The exit codes of every program (program.hpp, docs/programs.md).

#include "fsi/core/program.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/log.hpp"

#include <exception>

namespace fsi::core {

std::string program_message(std::string_view program, std::string_view component,
                            std::string_view message) {
    const bool starts_with_name =
        message.size() > program.size() && message.substr(0, program.size()) == program &&
        (message[program.size()] == ':' || message[program.size()] == ' ');
    if (component == program || starts_with_name) {
        return std::string(message);
    }
    std::string line(program);
    line += ": ";
    line += message;
    return line;
}

int run_program(std::string_view program, std::string_view component,
                const std::function<int()>& body) noexcept {
    try {
        try {
            return body();
        } catch (const ConfigError& error) {
            log_error(component, program_message(program, component, error.what()));
            return kExitConfigError;
        } catch (const Error& error) {
            log_error(component, program_message(program, component, error.what()));
            return kExitFailure;
        } catch (const std::exception& error) {
            log_error(component, program_message(program, component,
                                                 std::string("internal error: ") + error.what()));
            return kExitFailure;
        } catch (...) {
            log_error(component,
                      program_message(program, component, "internal error: unknown exception"));
            return kExitFailure;
        }
    } catch (...) {
        return kExitFailure; // the log line itself failed (e.g. out of memory)
    }
}

} // namespace fsi::core
