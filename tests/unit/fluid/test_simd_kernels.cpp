// The run-time selected vector kernels of the fluid (simd_kernels.hpp): every instruction-set
// level the CPU supports gives the bits of the scalar expressions (the kernel weight and the
// pair force detail::plain_pair_force), pair by pair, on a disordered particle block, and a
// whole rate evaluation is the same bits at every level.
#include "fluid_test_scene.hpp"
#include "fsi/core/neighbour_search.hpp"
#include "fsi/core/simd_level.hpp"
#include "fsi/fluid/fluid_model.hpp"
#include "simd_kernels.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

using namespace fsi::fluid;
using fsi::core::Index;
using fsi::core::Mat;
using fsi::core::SimdLevel;
using fsi::core::Vec;

namespace {

// In a -march=native build the scalar code contracts into FMA (simd_kernels.hpp): the levels
// are not expected to agree bit for bit there.
#if defined(__FMA__)
#define FSI_SKIP_IF_NATIVE() GTEST_SKIP() << "-march=native build: the scalar code uses FMA"
#else
#define FSI_SKIP_IF_NATIVE() (void)0
#endif

std::vector<SimdLevel> supported_levels() {
    std::vector<SimdLevel> levels;
    for (const SimdLevel level : {SimdLevel::sse2, SimdLevel::avx2, SimdLevel::avx512}) {
        if (fsi::core::simd_level_supported(level)) {
            levels.push_back(level);
        }
    }
    return levels;
}

// Sets a level for the scope and restores the previous one.
class LevelScope {
  public:
    explicit LevelScope(SimdLevel level) : previous_(fsi::core::simd_level()) {
        fsi::core::set_simd_level(level);
    }
    ~LevelScope() { fsi::core::set_simd_level(previous_); }
    LevelScope(const LevelScope&) = delete;
    LevelScope& operator=(const LevelScope&) = delete;

  private:
    SimdLevel previous_;
};

// The fields of a disordered block: jittered lattice positions, random symmetric-ish matrices,
// velocities and volumes, and per row the pairs (i, k), k > i, within 4 dx, in a shuffled
// order (rows with more pairs than a kernel's chunk of 64 included: radius 10 dx for row kLongRow).
constexpr Index kLongRow = 20 * 5 + 10;

struct Block {
    std::vector<Vec> x;
    std::vector<Mat> sigma_minv;
    std::vector<Mat> minv;
    std::vector<Vec> cont_v;
    std::vector<Vec> visc_v;
    std::vector<double> vol;
    std::vector<Index> row_offset{0};
    std::vector<Index> neighbour;
    std::vector<double> weight;

    detail::PlainPairData data() const {
        return {x.data(),      sigma_minv.data(), minv.data(), cont_v.data(),
                visc_v.data(), vol.data(),        3.7e2,       1.3e-6,
                1.1e-3};
    }
};

Block disordered_block() {
    Block b;
    b.x = fsi::testing::fluid_lattice(20, 20, 0.25, 5);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const auto random_mat = [&] {
        Mat m;
        for (int r = 0; r < m.rows(); ++r) {
            for (int c = 0; c < m.cols(); ++c) {
                m(r, c) = (r == c ? 1.0e4 : 0.0) + 3.0e3 * u(rng);
            }
        }
        return m;
    };
    const auto random_vec = [&] { return fsi::testing::vec_from([&](int) { return u(rng); }); };
    const Index n = static_cast<Index>(b.x.size());
    for (Index i = 0; i < n; ++i) {
        b.sigma_minv.push_back(random_mat());
        b.minv.push_back(random_mat());
        b.cont_v.push_back(random_vec());
        b.visc_v.push_back(random_vec());
        b.vol.push_back(1.0e-4 * (1.0 + 0.2 * u(rng)));
    }
    for (Index i = 0; i < n; ++i) {
        const double radius = (i == kLongRow ? 10.0 : 4.0) * fsi::testing::kFluidDx;
        std::vector<Index> row;
        for (Index k = i + 1; k < n; ++k) {
            if (fsi::core::squared_distance(b.x[k], b.x[i]) < radius * radius) {
                row.push_back(k);
            }
        }
        std::shuffle(row.begin(), row.end(), rng);
        for (const Index k : row) {
            b.neighbour.push_back(k);
            b.weight.push_back(1.0e3 * (1.0 + u(rng)));
        }
        b.row_offset.push_back(static_cast<Index>(b.neighbour.size()));
    }
    return b;
}

template <bool kArtificialViscosity, bool kLaplacian>
void expect_pair_forces_of_every_level(const Block& b) {
    const detail::PlainPairData d = b.data();
    const Index rows = static_cast<Index>(b.row_offset.size()) - 1;
    const Index pairs = b.row_offset[rows];
    // The kernels compute the pairs of a row, a contiguous range.
    ASSERT_GT(b.row_offset[kLongRow + 1] - b.row_offset[kLongRow],
              64); // a row longer than a kernel chunk
    const Vec unset = Vec::Constant(-7.0);
    std::vector<Vec> expected(static_cast<std::size_t>(pairs), unset);
    for (Index i = 0; i < rows; ++i) {
        for (Index u = b.row_offset[i]; u < b.row_offset[i + 1]; ++u) {
            const Index k = b.neighbour[u];
            expected[u] = detail::plain_pair_force<kArtificialViscosity, kLaplacian>(
                d, i, k, b.x[k] - b.x[i], b.weight[u]);
        }
    }
    for (const SimdLevel level : supported_levels()) {
        const auto row_forces = [&](Index i, std::vector<Vec>& force) {
            const Index row = b.row_offset[i];
            const Index n = b.row_offset[i + 1] - b.row_offset[i];
            if (simd::kWideKernels && level == SimdLevel::avx512) {
                simd::row_pair_forces_avx512<kArtificialViscosity, kLaplacian>(
                    d, i, row, n, b.neighbour.data(), b.weight.data(), force.data());
            } else if (simd::kWideKernels && level == SimdLevel::avx2) {
                simd::row_pair_forces_avx2<kArtificialViscosity, kLaplacian>(
                    d, i, row, n, b.neighbour.data(), b.weight.data(), force.data());
            } else {
                simd::row_pair_forces_scalar<kArtificialViscosity, kLaplacian>(
                    d, i, row, n, b.neighbour.data(), b.weight.data(), force.data());
            }
        };
        // One row alone writes its own pairs only.
        std::vector<Vec> alone(static_cast<std::size_t>(pairs), unset);
        row_forces(kLongRow, alone);
        for (Index u = 0; u < pairs; ++u) {
            const bool own = u >= b.row_offset[kLongRow] && u < b.row_offset[kLongRow + 1];
            ASSERT_EQ(alone[u] == unset, !own) << "pair " << u;
        }
        std::vector<Vec> force(static_cast<std::size_t>(pairs), unset);
        for (Index i = 0; i < rows; ++i) {
            row_forces(i, force);
        }
        double scale = 0.0;
        for (Index u = 0; u < pairs; ++u) {
            ASSERT_EQ(force[u], expected[u])
                << "pair " << u << ", level " << fsi::core::simd_level_name(level);
            scale += force[u] == unset ? 0.0 : force[u].norm();
        }
        EXPECT_GT(scale, 0.0);
    }
}

} // namespace

TEST(FluidSimdKernels, PairForcesOfEveryLevelAreTheBitsOfTheScalarForce) {
    FSI_SKIP_IF_NATIVE();
    const Block b = disordered_block();
    expect_pair_forces_of_every_level<false, false>(b);
    expect_pair_forces_of_every_level<false, true>(b);
    expect_pair_forces_of_every_level<true, false>(b);
    expect_pair_forces_of_every_level<true, true>(b);
}

TEST(FluidSimdKernels, WeightsOfEveryLevelAreTheBitsOfTheScalarOnes) {
    FSI_SKIP_IF_NATIVE();
    const Block b = disordered_block();
    const fsi::core::GaussianKernel kernel(1.2 * fsi::testing::kFluidDx);
    const double support2 = kernel.support_radius() * kernel.support_radius();
    // The squared distances of every pair, within the support and beyond it, in blocks as in
    // the pair weighing (up to 512, remainders of every length).
    std::vector<double> r2;
    Index beyond = 0;
    for (std::size_t u = 0; u < b.neighbour.size(); ++u) {
        const Index i = static_cast<Index>(
            std::upper_bound(b.row_offset.begin(), b.row_offset.end(), static_cast<Index>(u)) -
            b.row_offset.begin() - 1);
        r2.push_back(fsi::core::squared_distance(b.x[b.neighbour[u]], b.x[i]));
        beyond += r2.back() < support2 ? 0 : 1;
    }
    ASSERT_GT(r2.size(), 2000u);
    ASSERT_GT(beyond, 0);
    for (const SimdLevel level : supported_levels()) {
        for (std::size_t t0 = 0; t0 < r2.size(); t0 += 512) {
            const Index m = static_cast<Index>(std::min<std::size_t>(512 - t0 % 7, r2.size() - t0));
            std::vector<double> w(static_cast<std::size_t>(m) + 1, -1.0);
            std::vector<std::uint8_t> inside(static_cast<std::size_t>(m) + 1, 7);
            simd::masked_kernel_weights(level, kernel, support2, r2.data() + t0, w.data(),
                                        inside.data(), m);
            ASSERT_EQ(w[m], -1.0); // nothing written past the block
            ASSERT_EQ(inside[m], 7);
            // In place (the pair weighing's use) gives the same.
            std::vector<double> in_place(r2.begin() + t0, r2.begin() + t0 + m);
            std::vector<std::uint8_t> inside_in_place(static_cast<std::size_t>(m));
            simd::masked_kernel_weights(level, kernel, support2, in_place.data(), in_place.data(),
                                        inside_in_place.data(), m);
            for (Index t = 0; t < m; ++t) {
                const double d2 = r2[t0 + t];
                const double expected = d2 < support2 ? kernel.value_squared_in_support(d2) : 0.0;
                ASSERT_EQ(w[t], expected)
                    << "weight " << t0 + t << ", level " << fsi::core::simd_level_name(level);
                ASSERT_EQ(inside[t], d2 < support2 ? 1 : 0);
                ASSERT_EQ(in_place[t], expected);
                ASSERT_EQ(inside_in_place[t], inside[t]);
            }
        }
    }
}

// A whole rate evaluation (filter, shape pass, pairs-once momentum pass with the artificial
// viscosity and the stress-divergence viscous operator, ghost reactions) at every level.
TEST(FluidSimdKernels, RatesAreTheSameBitsAtEveryLevel) {
    FSI_SKIP_IF_NATIVE();
    const FluidInit init = fsi::testing::disordered_fluid(16, 12, 31);
    const std::vector<Vec> ghosts =
        fsi::testing::fluid_lattice(16, 4, 0.1, 6, fsi::testing::vertical(-4 * 0.01));
    const std::vector<double> volumes(ghosts.size(), 1.0e-4);
    const std::vector<Vec> velocity(ghosts.size(), fsi::testing::vec(0.2, 0.5, -0.1));
    const std::vector<Vec> acceleration(ghosts.size(), Vec::Zero());
    for (const auto viscous : {ViscousOperator::laplacian, ViscousOperator::stress_divergence}) {
        FluidParameters p = fsi::testing::fluid_test_parameters();
        p.viscous_operator = viscous;
        std::vector<Vec> reference_dvdt;
        std::vector<double> reference_drhodt;
        std::vector<Vec> reference_reaction;
        for (const SimdLevel level : supported_levels()) {
            const LevelScope scope(level);
            FluidModel solver(p, init, WallInit{}, WallMotion{});
            solver.add_external_ghosts(ghosts, volumes, true);
            solver.set_external_state(0.0, ghosts, velocity, acceleration);
            solver.evaluate_rates();
            const std::vector<Vec> dvdt(solver.accelerations().begin(),
                                        solver.accelerations().end());
            const std::vector<double> drhodt(solver.density_rates().begin(),
                                             solver.density_rates().end());
            const std::vector<Vec> reaction(solver.external_reactions().begin(),
                                            solver.external_reactions().end());
            if (level == SimdLevel::sse2) {
                reference_dvdt = dvdt;
                reference_drhodt = drhodt;
                reference_reaction = reaction;
                double scale = 0.0;
                for (const Vec& r : reaction) {
                    scale += r.norm();
                }
                EXPECT_GT(scale, 0.0);
                continue;
            }
            EXPECT_EQ(dvdt, reference_dvdt) << fsi::core::simd_level_name(level);
            EXPECT_EQ(drhodt, reference_drhodt) << fsi::core::simd_level_name(level);
            EXPECT_EQ(reaction, reference_reaction) << fsi::core::simd_level_name(level);
        }
    }
}
