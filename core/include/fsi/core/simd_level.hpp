#pragma once
// The instruction set of the fluid's vector kernels, chosen at run time. The portable build
// targets any x86-64 (SSE2); the fluid's weight and pair-force kernels
// (fluid_solver/src/simd_kernels.hpp) also have AVX2 and AVX-512 (F, DQ, VL) versions, and the
// passes take the version of the level set here. All versions do the same operations in the same
// order on each lane (no fused multiply-add, no reordered sums), so the level changes the speed and
// never a bit of the results.
//
// Default: the widest level the CPU has. The environment variable FSI_SIMD chooses another
// one: "sse2" (the baseline, as in builds without these kernels), "avx2", "avx512" or
// "auto"; a level the CPU lacks, or another value, is a ConfigError.

#include <string_view>

namespace fsi::core {

enum class SimdLevel { sse2 = 0, avx2 = 1, avx512 = 2 };

// The level in use: FSI_SIMD or the widest supported, read at the first call; later
// set_simd_level calls replace it.
SimdLevel simd_level();
// Replaces the level for all later kernel calls (tests); throws ConfigError if the CPU lacks it.
void set_simd_level(SimdLevel level);
// Whether this CPU (and the operating system) supports a level.
bool simd_level_supported(SimdLevel level);
// The widest supported level.
SimdLevel widest_simd_level();
// "sse2", "avx2", "avx512"; parse_simd_level also takes "auto" (the widest) and throws
// ConfigError naming `source` for anything else or an unsupported level.
std::string_view simd_level_name(SimdLevel level);
SimdLevel parse_simd_level(std::string_view text, std::string_view source);

} // namespace fsi::core
