#pragma once
// Basic vector types of the particle code. The spatial dimension is a compile-time
// parameter (CMake cache variable FSI_DIM, default 2); everything is written in terms of
// kDim so that a 3D build is not foreclosed.

#include <Eigen/Core>
#include <cstdint>

#ifndef FSI_DIM
#define FSI_DIM 2
#endif

namespace fsi::core {

inline constexpr int kDim = FSI_DIM;
static_assert(kDim == 2 || kDim == 3, "FSI_DIM must be 2 or 3");
// The vertical axis (y in 2D, z in 3D): gravity's default, the water depth and the hydrostatic
// pressure of a scene, the open top of a tank and the heights measured by the probes.
inline constexpr int kVertical = kDim - 1;

using Vec = Eigen::Matrix<double, kDim, 1>;
using Mat = Eigen::Matrix<double, kDim, kDim>;
using Index = std::int32_t;       // particle index inside one process
using ParticleId = std::int64_t;  // stable particle id written to output

// Axis-aligned box [lower, upper].
struct Box {
    Vec lower = Vec::Zero();
    Vec upper = Vec::Zero();
    bool contains(const Vec& x) const {
        return (x.array() >= lower.array()).all() && (x.array() <= upper.array()).all();
    }
};

} // namespace fsi::core
