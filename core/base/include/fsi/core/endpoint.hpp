#pragma once
// Checks of a ZeroMQ endpoint made before it is bound or connected (part of fsi_base, so that
// the programs' command lines and the coupling library share them).

#include <cstddef>
#include <string_view>

namespace fsi::core {

// Longest path of an ipc:// endpoint: a Unix socket address holds its path in
// sockaddr_un::sun_path (108 bytes on Linux) with a terminating NUL, so 107 bytes.
std::size_t ipc_path_limit();

// Throws ConfigError if `endpoint` is an ipc:// endpoint whose path is longer than
// ipc_path_limit(), with a message naming the endpoint, the path's length, the limit and what
// to do (a shorter path or tcp://). `what` starts the message, e.g. "coupler: --bind".
// Other endpoints are left to ZeroMQ.
void check_ipc_path_length(std::string_view endpoint, std::string_view what);

} // namespace fsi::core
