// libFuzzer target: the case-file reader (core/src/config.cpp) on arbitrary text.
#include "case_file_input.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    (void)fsi::fuzz::read_case_file_input(
        std::string_view(reinterpret_cast<const char*>(data), size));
    return 0;
}
