// The run-time SIMD level: names, parsing with clear errors, and the setter.
#include "fsi/core/error.hpp"
#include "fsi/core/simd_level.hpp"

#include <gtest/gtest.h>

#include <string>

using fsi::core::SimdLevel;

TEST(CoreSimdLevel, NamesParseBackAndUnknownNamesAreConfigErrors) {
    for (const SimdLevel level : {SimdLevel::sse2, SimdLevel::avx2, SimdLevel::avx512}) {
        if (!fsi::core::simd_level_supported(level)) {
            EXPECT_THROW(fsi::core::parse_simd_level(fsi::core::simd_level_name(level), "test"),
                         fsi::core::ConfigError);
            continue;
        }
        EXPECT_EQ(fsi::core::parse_simd_level(fsi::core::simd_level_name(level), "test"), level);
    }
    EXPECT_TRUE(fsi::core::simd_level_supported(SimdLevel::sse2));
    EXPECT_EQ(fsi::core::parse_simd_level("auto", "test"), fsi::core::widest_simd_level());
    try {
        fsi::core::parse_simd_level("avx3", "environment variable FSI_SIMD");
        FAIL() << "no error";
    } catch (const fsi::core::ConfigError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("FSI_SIMD"), std::string::npos) << message;
        EXPECT_NE(message.find("avx3"), std::string::npos) << message;
    }
}

TEST(CoreSimdLevel, SetterReplacesTheLevel) {
    const SimdLevel previous = fsi::core::simd_level();
    fsi::core::set_simd_level(SimdLevel::sse2);
    EXPECT_EQ(fsi::core::simd_level(), SimdLevel::sse2);
    fsi::core::set_simd_level(fsi::core::widest_simd_level());
    EXPECT_EQ(fsi::core::simd_level(), fsi::core::widest_simd_level());
    fsi::core::set_simd_level(previous);
}
