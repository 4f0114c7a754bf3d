// The fluid's neighbour lists (Verlet candidates filtered at every evaluation, written straight
// into the CSR rows with their weights) equal a fresh brute-force search at every step, and the
// weights equal the kernel's std::exp value to round-off.
#include "fsi/fluid/fluid_model.hpp"
#include "test_vectors.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

using namespace fsi::fluid;
using fsi::core::Box;
using fsi::core::Index;
using fsi::core::kDim;
using fsi::core::Vec;
using fsi::testing::vec_from;

namespace {

constexpr double kDx = 0.01;

// n^d jittered lattice with random velocities (up to 3 m/s): pairs cross the support radius
// within a few steps, so the filter keeps a changing subset of the candidates.
FluidInit random_patch(int n) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    FluidInit init;
    fsi::testing::for_each_cell(n, [&](const auto& cell) {
        init.position.push_back(
            vec_from([&](int a) { return (cell[a] + 0.5 + 0.2 * u(rng)) * kDx; }));
        init.velocity.push_back(vec_from([&](int) { return 3.0 * u(rng); }));
        init.density.push_back(1000.0 * (1.0 + 0.01 * u(rng)));
    });
    return init;
}

} // namespace

TEST(FluidNeighbourFilter, ListsEqualAFreshSearchAndWeightsTheKernel) {
    FluidParameters p;
    p.dx = kDx;
    p.sound_speed = 20.0;
    p.domain = Box{Vec::Constant(-1.0), Vec::Constant(2.0)};
    // 576 particles in 2D, 1000 in 3D (the brute-force reference is quadratic).
    FluidModel solver(p, random_patch(kDim == 2 ? 24 : 10), WallInit{}, WallMotion{});
    const auto& kernel = solver.kernel();
    const double support2 = kernel.support_radius() * kernel.support_radius();
    // exp_vectorisable against std::exp and r2 / h^2 as a product: a few ulps of the peak.
    constexpr double kRoundOff = 1e-15;
    std::int64_t kept_changes = 0;
    std::vector<Index> previous;
    for (int step = 0; step < 30; ++step) {
        solver.step(2e-5);
        solver.evaluate_rates(); // the lists of the current positions (a step ends after its last
                                 // evaluation)
        const auto x = solver.positions();
        const Index n = solver.fluid_count();
        const auto& list = solver.neighbour_list();
        const auto w = solver.pair_weights();
        ASSERT_EQ(list.offsets.size(), static_cast<std::size_t>(n) + 1); // no ghosts
        ASSERT_EQ(w.size(), list.indices.size());
        for (Index i = 0; i < n; ++i) {
            std::vector<Index> expected;
            for (Index j = 0; j < n; ++j) {
                if (j != i && fsi::core::squared_distance(x[j], x[i]) < support2) {
                    expected.push_back(j);
                }
            }
            std::vector<Index> got(list.of(i).begin(), list.of(i).end());
            for (Index q = list.offsets[i]; q < list.offsets[i + 1]; ++q) {
                const double r2 = fsi::core::squared_distance(x[list.indices[q]], x[i]);
                ASSERT_NEAR(w[q], kernel.value_squared(r2), kRoundOff * kernel.value(0.0));
            }
            std::sort(got.begin(), got.end());
            ASSERT_EQ(got, expected) << "row " << i << " at step " << step;
        }
        kept_changes += previous != list.indices;
        previous = list.indices;
    }
    // The lists were rebuilt from the same candidates while the pairs changed (Verlet reuse):
    // fewer searches than the 90 evaluations (3 per loop), and the lists not constant.
    EXPECT_LT(solver.neighbour_search_count(), 3 * 30 / 2);
    EXPECT_GT(kept_changes, 5);
}
