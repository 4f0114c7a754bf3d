// The limit of the up-front ipc:// path check is ZeroMQ's own: a path of the limit binds, one
// byte more does not (so the check refuses exactly what would fail later, and nothing else).

#include "fsi/core/endpoint.hpp"
#include "fsi/core/error.hpp"
#include "fsi/coupling/participant.hpp"

#include <gtest/gtest.h>
#include <zmq.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

TEST(CouplingIpcPathLimit, ZeroMqBindsAPathOfTheLimitAndRefusesOneByteMore) {
    char pattern[] = "/tmp/fsi-limit-XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    const std::filesystem::path directory = pattern;
    const std::size_t limit = fsi::core::ipc_path_limit();
    const auto path_of = [&](std::size_t length) {
        std::string path = directory.string() + "/";
        return path + std::string(length - path.size(), 's');
    };
    zmq::context_t context;
    {
        zmq::socket_t socket(context, zmq::socket_type::router);
        socket.set(zmq::sockopt::linger, 0);
        EXPECT_NO_THROW(socket.bind("ipc://" + path_of(limit)));
        EXPECT_NO_THROW(fsi::core::check_ipc_path_length("ipc://" + path_of(limit), "test"));
    }
    {
        zmq::socket_t socket(context, zmq::socket_type::router);
        socket.set(zmq::sockopt::linger, 0);
        EXPECT_THROW(socket.bind("ipc://" + path_of(limit + 1)), zmq::error_t);
        EXPECT_THROW(fsi::core::check_ipc_path_length("ipc://" + path_of(limit + 1), "test"),
                     fsi::core::ConfigError);
    }
    std::filesystem::remove_all(directory);
}

TEST(CouplingIpcPathLimit, ParticipantRefusesALongPathBeforeConnecting) {
    fsi::coupling::ParticipantOptions options;
    options.endpoint = "ipc:///tmp/" + std::string(120, 'p') + ".ipc";
    options.solver_name = "outside_solid";
    options.role = fsi::coupling::Role::solid;
    try {
        fsi::coupling::Participant participant(options);
        FAIL() << "a 129-byte ipc:// path was accepted";
    } catch (const fsi::core::ConfigError& e) {
        const std::string what = e.what();
        EXPECT_EQ(
            what.rfind("solid 'outside_solid': coupler endpoint '" + options.endpoint + "'", 0), 0u)
            << what;
        EXPECT_NE(what.find("129 bytes long"), std::string::npos) << what;
    }
}

} // namespace
