#pragma once
// Exit-code convention of the solver programs for a coupled run: 0 success, 2 bad case file or
// command line (core::ConfigError), 1 any other failure (lost coupler, aborted run, unstable
// solver). The message goes to the log, prefixed by the component.

#include "fsi/core/config.hpp"
#include "fsi/core/error.hpp"
#include "fsi/core/output.hpp"

#include <exception>
#include <string>

namespace fsi::adapters {

template <class Run> int coupled_main(const std::string& component, Run&& run) {
    try {
        return run();
    } catch (const core::ConfigError& error) {
        core::log_error(component, error.what());
        return 2;
    } catch (const core::Error& error) {
        core::log_error(component, error.what());
        return 1;
    } catch (const std::exception& error) {
        core::log_error(component, std::string("internal error: ") + error.what());
        return 1;
    }
}

} // namespace fsi::adapters
