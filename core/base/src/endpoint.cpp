#include "fsi/core/endpoint.hpp"

#include "fsi/core/error.hpp"

#include <sys/un.h>

#include <string>

namespace fsi::core {

std::size_t ipc_path_limit() {
    return sizeof(sockaddr_un::sun_path) - 1;
}

void check_ipc_path_length(std::string_view endpoint, std::string_view what) {
    constexpr std::string_view scheme = "ipc://";
    if (!endpoint.starts_with(scheme)) {
        return;
    }
    const std::size_t length = endpoint.size() - scheme.size();
    if (length <= ipc_path_limit()) {
        return;
    }
    throw ConfigError(std::string(what) + " '" + std::string(endpoint) + "': its socket path is " +
                      std::to_string(length) + " bytes long, more than the " +
                      std::to_string(ipc_path_limit()) +
                      " bytes a Unix socket path may have; use a shorter path (e.g. "
                      "ipc:///tmp/NAME/coupler.ipc) or a tcp:// endpoint");
}

} // namespace fsi::core
