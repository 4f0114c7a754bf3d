#include "fsi/core/simd_level.hpp"

#include "fsi/core/error.hpp"

#include <atomic>
#include <cstdlib>
#include <string>

namespace fsi::core {

namespace {

SimdLevel initial_level() {
    const char* text = std::getenv("FSI_SIMD");
    if (text == nullptr || *text == '\0') {
        return widest_simd_level();
    }
    return parse_simd_level(text, "environment variable FSI_SIMD");
}

std::atomic<int>& level_store() {
    static std::atomic<int> level{static_cast<int>(initial_level())};
    return level;
}

} // namespace

bool simd_level_supported(SimdLevel level) {
    switch (level) {
    case SimdLevel::sse2:
        return true;
    case SimdLevel::avx2:
#if defined(__x86_64__) || defined(__i386__)
        return __builtin_cpu_supports("avx2") != 0;
#else
        return false;
#endif
    case SimdLevel::avx512:
#if defined(__x86_64__) || defined(__i386__)
        return __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("avx512f") != 0 &&
               __builtin_cpu_supports("avx512dq") != 0 && __builtin_cpu_supports("avx512vl") != 0;
#else
        return false;
#endif
    }
    return false;
}

SimdLevel widest_simd_level() {
    for (const SimdLevel level : {SimdLevel::avx512, SimdLevel::avx2}) {
        if (simd_level_supported(level)) {
            return level;
        }
    }
    return SimdLevel::sse2;
}

std::string_view simd_level_name(SimdLevel level) {
    switch (level) {
    case SimdLevel::sse2:
        return "sse2";
    case SimdLevel::avx2:
        return "avx2";
    case SimdLevel::avx512:
        return "avx512";
    }
    return "unknown";
}

SimdLevel parse_simd_level(std::string_view text, std::string_view source) {
    if (text == "auto") {
        return widest_simd_level();
    }
    for (const SimdLevel level : {SimdLevel::sse2, SimdLevel::avx2, SimdLevel::avx512}) {
        if (text == simd_level_name(level)) {
            if (!simd_level_supported(level)) {
                throw ConfigError(std::string(source) + ": \"" + std::string(text) +
                                  "\" is not supported by this CPU (widest: \"" +
                                  std::string(simd_level_name(widest_simd_level())) + "\")");
            }
            return level;
        }
    }
    throw ConfigError(std::string(source) + ": \"" + std::string(text) +
                      "\" is not a SIMD level (expected auto, sse2, avx2 or avx512)");
}

SimdLevel simd_level() {
    return static_cast<SimdLevel>(level_store().load(std::memory_order_relaxed));
}

void set_simd_level(SimdLevel level) {
    if (!simd_level_supported(level)) {
        throw ConfigError("SIMD level \"" + std::string(simd_level_name(level)) +
                          "\" is not supported by this CPU");
    }
    level_store().store(static_cast<int>(level), std::memory_order_relaxed);
}

} // namespace fsi::core
