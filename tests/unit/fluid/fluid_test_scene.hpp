#pragma once
// The small fluid scenes of the fluid unit tests: the parameters of a 1 cm lattice, jittered
// lattices and a disordered block, in either dimension (FSI_DIM).

#include "fsi/fluid/fluid_model.hpp"
#include "test_lattice.hpp"
#include "test_vectors.hpp"

#include <random>
#include <vector>

namespace fsi::testing {

inline constexpr double kFluidDx = 0.01;

// Water-like test fluid on a 1 cm lattice: c0 = 20 m/s, mu = 0.01 Pa s, alpha = 0.1, gravity,
// no density filter, a domain of [-1, 2]^d.
inline fluid::FluidParameters fluid_test_parameters() {
    fluid::FluidParameters p;
    p.dx = kFluidDx;
    p.rest_density = 1000.0;
    p.sound_speed = 20.0;
    p.viscosity = 1e-2;
    p.artificial_viscosity = 0.1;
    p.gravity = vertical(-9.81);
    p.density_filter_interval = 0;
    p.domain = core::Box{core::Vec::Constant(-1.0), core::Vec::Constant(2.0)};
    return p;
}

// nx x ny cell-centred lattice of spacing kFluidDx from `origin`, nx along x and ny up (in 3D
// nx across too), each point moved by up to jitter * dx.
inline std::vector<core::Vec> fluid_lattice(int nx, int ny, double jitter, unsigned seed,
                                            core::Vec origin = core::Vec::Zero()) {
    return jittered_lattice(nx, ny, nx, kFluidDx, jitter, seed, origin);
}

// A lattice jittered by 0.25 dx with random velocities (each component within +-speed) and
// densities within 1 % of rho0 = 1000: a non-trivial state.
inline fluid::FluidInit disordered_fluid(int nx, int ny, unsigned seed, double speed = 1.0) {
    fluid::FluidInit init;
    init.position = fluid_lattice(nx, ny, 0.25, seed);
    std::mt19937 rng(seed + 1);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t k = 0; k < init.position.size(); ++k) {
        init.velocity.push_back(vec_from([&](int) { return speed * u(rng); }));
        init.density.push_back(1000.0 * (1.0 + 0.01 * u(rng)));
    }
    return init;
}

} // namespace fsi::testing
