#pragma once
// One input of the message fuzzer (fuzz_messages.cpp) and of its regression test
// (tests/unit/coupling/test_fuzz_message_regressions.cpp): the bytes are decoded as a message
// from a peer the way the programs decode one. A refused input throws CouplingError (a clear
// error naming the sender). A decoded one must encode again, and the encoding must be a fixed
// point (decode(encode(m)) encodes to the same bytes): what decode() accepts is what a
// program can send. Anything else is a bug: a std::logic_error here, or whatever escapes (the
// fuzzer reports both as a crash).

#include "fsi/coupling/messages.hpp"

#include <stdexcept>
#include <string>
#include <string_view>

namespace fsi::fuzz {

enum class MessageOutcome { decoded, refused };

inline MessageOutcome decode_message_input(std::string_view bytes) {
    coupling::Envelope envelope;
    try {
        envelope = coupling::decode(bytes, "fuzz peer");
    } catch (const coupling::CouplingError& error) {
        if (std::string_view(error.what()).find("fuzz peer") == std::string_view::npos) {
            throw std::logic_error("decode refused without naming the sender: " +
                                   std::string(error.what()));
        }
        return MessageOutcome::refused;
    }
    std::string once;
    try {
        once = coupling::encode(envelope);
    } catch (const coupling::CouplingError& error) {
        throw std::logic_error(std::string("decode accepted a message that cannot be sent: ") +
                               error.what());
    }
    const std::string twice = coupling::encode(coupling::decode(once, "fuzz peer"));
    if (once != twice) {
        throw std::logic_error("the encoding of a decoded message is not a fixed point");
    }
    (void)coupling::body_name(envelope.body);
    return MessageOutcome::decoded;
}

} // namespace fsi::fuzz
