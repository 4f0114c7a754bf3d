// The message fuzzer's kept inputs (tests/fuzz/regressions/messages/), through the fuzzer's
// own harness in the normal build: each one is decoded (and encodes to a fixed point) or
// refused with a CouplingError naming the sender, never a crash or another exception.

#include "../../fuzz/message_input.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using fsi::fuzz::decode_message_input;
using fsi::fuzz::MessageOutcome;
using namespace fsi::coupling;

TEST(CouplingFuzzMessageRegressions, EveryKeptInputIsDecodedOrRefusedCleanly) {
    const fs::path dir = fs::path(FSI_SOURCE_DIR) / "tests/fuzz/regressions/messages";
    for (const auto& entry : fs::directory_iterator(dir)) {
        if (!entry.is_regular_file() || entry.path().filename() == "README.md") {
            continue;
        }
        SCOPED_TRACE(entry.path().filename().string());
        std::ifstream in(entry.path(), std::ios::binary);
        std::ostringstream bytes;
        bytes << in.rdbuf();
        EXPECT_NO_THROW((void)decode_message_input(bytes.str()));
    }
}

TEST(CouplingFuzzMessageRegressions, HarnessDecodesMessagesAndRefusesNoise) {
    AdvanceRequest request{0.1, 1e-3, {}};
    request.data.forces = {fsi::core::Vec::Constant(1.0), fsi::core::Vec::Constant(2.0)};
    request.data.pressures = {1.0, 2.0};
    EXPECT_EQ(decode_message_input(encode({kProtocolVersion, 3, 0, request})),
              MessageOutcome::decoded);
    EXPECT_EQ(decode_message_input(encode({kProtocolVersion, 0, 0, Heartbeat{}})),
              MessageOutcome::decoded);
    EXPECT_EQ(decode_message_input(""), MessageOutcome::refused); // no body
    EXPECT_EQ(decode_message_input("\xff\xff\xff"), MessageOutcome::refused);
    // A message cut short is refused, not read past its end.
    const std::string whole = encode({kProtocolVersion, 3, 0, request});
    EXPECT_EQ(decode_message_input(whole.substr(0, whole.size() - 3)), MessageOutcome::refused);
}

} // namespace
