// Participant: a missing coupler or a bad endpoint is reported by name, never a hang.
#include "fsi/coupling/participant.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

using namespace fsi::coupling;

TEST(CouplingParticipant, SilentCouplerIsReportedWithItsEndpoint) {
    // Nobody binds this endpoint: the Hello is queued, no Welcome ever comes.
    const std::string endpoint =
        "ipc://" + (std::filesystem::temp_directory_path() /
                    ("fsi-test-no-coupler-" + std::to_string(::getpid()) + ".ipc"))
                       .string();
    ParticipantOptions options;
    options.endpoint = endpoint;
    options.role = Role::fluid;
    options.solver_name = "test_fluid";
    options.connect_timeout = 0.3; // short: the test only needs the deadline to exist
    Participant participant(options);
    try {
        participant.connect({}, false);
        FAIL() << "connect() returned without a coupler";
    } catch (const CouplingError& error) {
        const std::string what = error.what();
        EXPECT_NE(what.find("coupler"), std::string::npos) << what;
        EXPECT_NE(what.find(endpoint), std::string::npos) << what;
        EXPECT_NE(what.find("fluid 'test_fluid'"), std::string::npos) << what;
    }
}

TEST(CouplingParticipant, MalformedEndpointIsAClearError) {
    ParticipantOptions options;
    options.endpoint = "localhost:5555"; // missing the transport
    options.solver_name = "test_solid";
    options.role = Role::solid;
    try {
        Participant participant(options);
        FAIL() << "a malformed endpoint was accepted";
    } catch (const CouplingError& error) {
        EXPECT_NE(std::string(error.what()).find("localhost:5555"), std::string::npos);
    }
}
