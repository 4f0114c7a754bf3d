// Periodic spatial sorting of the fluid arrays (FluidParameters::sort_interval): the particles
// keep their ids and their motion, and the result does not depend on the thread count.
#include "fsi/fluid/fluid_model.hpp"
#include "test_vectors.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace fsi::fluid;
using fsi::core::Box;
using fsi::core::Index;
using fsi::core::kDim;
using fsi::core::ParticleId;
using fsi::core::Vec;
using fsi::testing::vec_from;

namespace {

constexpr double kDx = 0.01;

FluidParameters parameters(int sort_interval) {
    FluidParameters p;
    p.dx = kDx;
    p.sound_speed = 20.0;
    p.viscosity = 1e-2;
    p.artificial_viscosity = 0.1;
    p.density_filter_interval = 7;
    p.domain = Box{Vec::Constant(-1.0), Vec::Constant(2.0)};
    p.sort_interval = sort_interval;
    return p;
}

// n^d jittered lattice in row-major order with a swirling velocity about the z axis (particles
// cross cells of the neighbour grid within a few dozen steps) and densities within 1 % of rho0.
FluidInit swirling_patch(int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    FluidInit init;
    const double centre = 0.5 * n * kDx;
    fsi::testing::for_each_cell(n, [&](const auto& cell) {
        const Vec x = vec_from([&](int a) { return (cell[a] + 0.5 + 0.2 * u(rng)) * kDx; });
        init.position.push_back(x);
        Vec swirl = Vec::Zero();
        swirl[0] = -(x(1) - centre);
        swirl[1] = x(0) - centre;
        init.velocity.push_back(swirl * 20.0);
        init.density.push_back(1000.0 * (1.0 + 0.01 * u(rng)));
    });
    return init;
}

void run(FluidModel& solver, int steps) {
    for (int k = 0; k < steps; ++k) {
        solver.step(2e-5);
    }
}

} // namespace

TEST(FluidSpatialSort, ReordersTheArraysAndKeepsEveryParticleAndItsMotion) {
    const FluidInit init = swirling_patch(kDim == 2 ? 30 : 12, 3);
    FluidModel sorted(parameters(5), init, WallInit{}, WallMotion{});
    FluidModel unsorted(parameters(0), init, WallInit{}, WallMotion{});
    run(sorted, 40);
    run(unsorted, 40);
    ASSERT_GT(sorted.sort_count(), 0);
    EXPECT_EQ(unsorted.sort_count(), 0);

    // The ids are a permutation of 0..n-1, and not the identity (the order changed).
    const auto ids = sorted.fluid_ids();
    std::vector<ParticleId> seen(ids.begin(), ids.end());
    std::sort(seen.begin(), seen.end());
    for (std::size_t k = 0; k < seen.size(); ++k) {
        ASSERT_EQ(seen[k], static_cast<ParticleId>(k));
    }
    EXPECT_FALSE(std::is_sorted(ids.begin(), ids.end()));

    // Particle by particle the same state: only the summation order of the pair sums differs.
    constexpr double kPositionTolerance = 1e-13; // [m] round-off of 40 steps, dx = 1e-2 m
    constexpr double kDensityTolerance = 1e-9;   // [kg/m^3] round-off relative to rho0 ~ 1e-12
    double max_dx = 0.0;
    double max_drho = 0.0;
    for (Index i = 0; i < sorted.fluid_count(); ++i) {
        const Index id = static_cast<Index>(ids[i]);
        max_dx = std::max(max_dx, (sorted.positions()[i] - unsorted.positions()[id]).norm());
        max_drho = std::max(max_drho, std::abs(sorted.densities()[i] - unsorted.densities()[id]));
        EXPECT_EQ(sorted.masses()[i], unsorted.masses()[id]);
    }
    EXPECT_LT(max_dx, kPositionTolerance);
    EXPECT_LT(max_drho, kDensityTolerance);
    // In sorted storage, neighbours are close in memory: mean index distance of listed pairs
    // about a row of cells of the grid, against a row of the patch when unsorted.
    auto mean_gap = [](const FluidModel& solver) {
        const auto& list = solver.neighbour_list();
        double sum = 0.0;
        double count = 0.0;
        for (Index i = 0; i < solver.fluid_count(); ++i) {
            for (Index j : list.of(i)) {
                if (j < solver.fluid_count()) {
                    sum += std::abs(static_cast<double>(j - i));
                    count += 1.0;
                }
            }
        }
        return sum / count;
    };
    EXPECT_GT(mean_gap(sorted), 0.0);
    EXPECT_LT(mean_gap(sorted), 1.5 * mean_gap(unsorted));
}

TEST(FluidSpatialSort, OneAndTwoThreadsGiveTheSameBits) {
#ifdef _OPENMP
    // 4900 points (4913 in 3D): above the solver's serial threshold, so the loops do run in
    // parallel.
    const FluidInit init = swirling_patch(kDim == 2 ? 70 : 17, 5);
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    FluidModel one(parameters(4), init, WallInit{}, WallMotion{});
    run(one, 12);
    omp_set_num_threads(2);
    FluidModel two(parameters(4), init, WallInit{}, WallMotion{});
    run(two, 12);
    omp_set_num_threads(threads);
    ASSERT_GT(one.sort_count(), 0);
    for (Index i = 0; i < one.fluid_count(); ++i) {
        ASSERT_EQ(one.fluid_ids()[i], two.fluid_ids()[i]);
        ASSERT_EQ(one.positions()[i], two.positions()[i]) << "particle " << i;
        ASSERT_EQ(one.velocities()[i], two.velocities()[i]) << "particle " << i;
        ASSERT_EQ(one.densities()[i], two.densities()[i]) << "particle " << i;
    }
#else
    GTEST_SKIP() << "built without OpenMP";
#endif
}
