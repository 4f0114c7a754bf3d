// The ipc:// path check: a path longer than a Unix socket address holds is refused up front,
// with a message that names the endpoint, its length, the limit and what to do.

#include "fsi/core/config.hpp"
#include "fsi/core/endpoint.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

using fsi::core::check_ipc_path_length;
using fsi::core::ConfigError;
using fsi::core::ipc_path_limit;

// "ipc://" followed by a path of exactly `length` bytes.
std::string ipc_endpoint(std::size_t length) {
    std::string path = "/tmp/";
    path += std::string(length - path.size() - 4, 'x');
    path += ".ipc";
    return "ipc://" + path;
}

std::string error_of(const std::string& endpoint) {
    try {
        check_ipc_path_length(endpoint, "coupler: --bind");
    } catch (const ConfigError& e) {
        return e.what();
    }
    return {};
}

TEST(CoreEndpoint, LimitIsTheLinuxSocketPathLessItsTerminator) {
    EXPECT_EQ(ipc_path_limit(), 107u);
}

TEST(CoreEndpoint, PathOfTheLimitIsAccepted) {
    EXPECT_NO_THROW(check_ipc_path_length(ipc_endpoint(ipc_path_limit()), "coupler: --bind"));
    EXPECT_NO_THROW(check_ipc_path_length("ipc:///tmp/run/coupler.ipc", "coupler: --bind"));
}

TEST(CoreEndpoint, PathOneByteLongerIsRefusedWithEndpointLengthLimitAndRemedy) {
    const std::string endpoint = ipc_endpoint(ipc_path_limit() + 1);
    const std::string what = error_of(endpoint);
    ASSERT_FALSE(what.empty()) << "a 108-byte ipc:// path was accepted";
    EXPECT_EQ(what.rfind("coupler: --bind '" + endpoint + "'", 0), 0u) << what;
    EXPECT_NE(what.find("108 bytes"), std::string::npos) << what;
    EXPECT_NE(what.find("107 bytes"), std::string::npos) << what;
    EXPECT_NE(what.find("shorter path"), std::string::npos) << what;
    EXPECT_NE(what.find("tcp://"), std::string::npos) << what;
}

TEST(CoreEndpoint, OtherTransportsAreNotChecked) {
    const std::string host(300, 'h');
    EXPECT_NO_THROW(check_ipc_path_length("tcp://" + host + ":5555", "x"));
    EXPECT_NO_THROW(check_ipc_path_length("", "x"));
    EXPECT_NO_THROW(check_ipc_path_length("inproc://" + host, "x"));
}

TEST(CoreEndpoint, ParticipantCommandLineRefusesALongCouplerPath) {
    const std::string case_file = std::string(FSI_SOURCE_DIR) + "/tests/data/cases/minimal.toml";
    const std::string endpoint = ipc_endpoint(150);
    const std::vector<const char*> argv = {"fluid_solver", "--case", case_file.c_str(), "--coupler",
                                           endpoint.c_str()};
    try {
        fsi::core::parse_command_line(static_cast<int>(argv.size()), argv.data(), "fluid_solver",
                                      "ULPH fluid solver");
        FAIL() << "a 150-byte ipc:// path was accepted";
    } catch (const ConfigError& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind("fluid_solver: --coupler '" + endpoint + "'", 0), 0u) << what;
        EXPECT_NE(what.find("150 bytes"), std::string::npos) << what;
    }
}

} // namespace
