#pragma once
// The particle lattices of the tests, in either dimension (FSI_DIM).

#include "fsi/core/types.hpp"

#include <random>
#include <vector>

namespace fsi::testing {

// nx points along x by ny up (by `across` along y in a 3D build; ignored in 2D), cell-centred
// with spacing dx from `origin`, each coordinate moved by up to jitter * dx (uniform, from
// `seed`).
inline std::vector<core::Vec> jittered_lattice(int nx, int ny, int across, double dx, double jitter,
                                               unsigned seed,
                                               core::Vec origin = core::Vec::Zero()) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-jitter * dx, jitter * dx);
    std::vector<core::Vec> x;
    const int layers = core::kDim == 3 ? across : 1;
    for (int k = 0; k < layers; ++k) {
        for (int j = 0; j < ny; ++j) {
            for (int i = 0; i < nx; ++i) {
                core::Vec offset = core::Vec::Zero();
                offset[core::kVertical] = (j + 0.5) * dx + u(rng);
                offset[0] = (i + 0.5) * dx + u(rng);
                if constexpr (core::kDim == 3) {
                    offset[1] = (k + 0.5) * dx + u(rng);
                }
                x.push_back(origin + offset);
            }
        }
    }
    return x;
}

} // namespace fsi::testing
