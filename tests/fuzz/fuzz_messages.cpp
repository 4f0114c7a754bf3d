// libFuzzer target: the message decoder (coupling/src/messages.cpp) on arbitrary bytes.
#include "message_input.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    (void)fsi::fuzz::decode_message_input(
        std::string_view(reinterpret_cast<const char*>(data), size));
    return 0;
}
