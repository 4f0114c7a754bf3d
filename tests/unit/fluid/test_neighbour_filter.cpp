// The fluid's neighbour lists without periodic images: the Verlet candidates, fixed between
// searches, weighed at every evaluation. The entries within the support equal a fresh
// brute-force search at every step, their weights the kernel's std::exp value to round-off, and
// the entries beyond it weigh exactly 0; each pair is weighed once and read by both ends.
#include "fsi/core/kernel.hpp"
#include "fsi/fluid/fluid_model.hpp"
#include "fsi/fluid/fluid_particles.hpp"
#include "fsi/fluid/ghost_set.hpp"
#include "fsi/fluid/neighbour_cache.hpp"
#include "test_vectors.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

TEST(FluidNeighbourFilter, EntriesWithinTheSupportEqualAFreshSearchAndWeighTheKernel) {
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
    std::vector<Index> previous; // the entries within the support, row after row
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
        std::vector<Index> inside_all;
        for (Index i = 0; i < n; ++i) {
            std::vector<Index> expected;
            for (Index j = 0; j < n; ++j) {
                if (j != i && fsi::core::squared_distance(x[j], x[i]) < support2) {
                    expected.push_back(j);
                }
            }
            std::vector<Index> got;
            for (Index q = list.offsets[i]; q < list.offsets[i + 1]; ++q) {
                const double r2 = fsi::core::squared_distance(x[list.indices[q]], x[i]);
                if (r2 < support2) {
                    got.push_back(list.indices[q]);
                    ASSERT_NEAR(w[q], kernel.value_squared(r2), kRoundOff * kernel.value(0.0));
                } else {
                    ASSERT_EQ(w[q], 0.0) << "row " << i << ": entry beyond the support";
                }
            }
            inside_all.insert(inside_all.end(), got.begin(), got.end());
            std::sort(got.begin(), got.end());
            ASSERT_EQ(got, expected) << "row " << i << " at step " << step;
        }
        kept_changes += previous != inside_all;
        previous = inside_all;
    }
    // The lists were weighed on the same candidates while the pairs changed (Verlet reuse):
    // fewer searches than the 90 evaluations (3 per loop), and the pairs within the support
    // not constant.
    EXPECT_LT(solver.neighbour_search_count(), 3 * 30 / 2);
    EXPECT_GT(kept_changes, 5);
}

namespace {

// Wall ghosts: the points of an (n + 6)^d lattice of spacing dx around the fluid's n^d cells
// that lie outside them (three layers on every side), some of them listing each other.
WallInit wall_frame(int n) {
    WallInit walls;
    fsi::testing::for_each_cell(n + 6, [&](const auto& cell) {
        bool inside = true;
        for (int a = 0; a < kDim; ++a) {
            inside = inside && cell[a] >= 3 && cell[a] < n + 3;
        }
        if (!inside) {
            walls.position.push_back(vec_from([&](int a) { return (cell[a] - 2.5) * kDx; }));
        }
    });
    return walls;
}

// The list row i expected from the candidates: all of them, in candidate order (ghost rows
// without ghost_pairs: their fluid neighbours only).
std::vector<Index> expected_row(const NeighbourCache& cache, Index i, Index nf, bool ghost_pairs) {
    std::vector<Index> row;
    for (const Index k : cache.candidates.of(i)) {
        if (i < nf || ghost_pairs || k < nf) {
            row.push_back(k);
        }
    }
    return row;
}

} // namespace

// Without periodic images each pair is weighed once, from the row of its lower index: the lists
// are the candidates in candidate order, the entries within the support equal a brute-force
// search as sets (support_count of them, within_support true for them alone), the others weigh
// 0, the two entries of a pair carry the same weight bit for bit, and every entry names its
// pair: the pairs (i, k), k > i, of row i, in list order, with the weight of the entry. Serial
// and parallel updates give the same arrays.
TEST(FluidNeighbourFilter, PairsWeighedOnceGiveBothEndsTheirListsAndWeights) {
    using Pairs = NeighbourCache::Pairs;
    const int n = kDim == 2 ? 20 : 8;
    FluidParameters p;
    p.dx = kDx;
    p.domain = Box{Vec::Constant(-1.0), Vec::Constant(2.0)};
    const fsi::core::GaussianKernel kernel(p.smoothing_length(), p.support_over_h);
    const double support = p.support_radius();
    const double support2 = support * support;
    const FluidInit init = random_patch(n);
    for (const bool ghost_pairs : {false, true}) {
        FluidParticles particles = make_particles(init, 1000.0, std::pow(kDx, kDim));
        GhostSet ghosts;
        ghosts.set_walls(wall_frame(n), std::pow(kDx, kDim));
        ghosts.add_external({}, {}, false, 1000.0);
        const Index nf = particles.count();
        const Index ng = ghosts.count();
        ASSERT_GT(ng, 0);
        NeighbourCache serial(support, p.neighbour_skin * support);
        NeighbourCache parallel(support, p.neighbour_skin * support);
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        for (int update = 0; update < 12; ++update) {
            for (Vec& x : particles.x) {
                x += vec_from([&](int) { return 0.03 * kDx * u(rng); });
            }
            serial.update(particles, ghosts, p, kernel, ghost_pairs, false);
            parallel.update(particles, ghosts, p, kernel, ghost_pairs, true);
            ASSERT_EQ(serial.list.offsets, parallel.list.offsets);
            ASSERT_EQ(serial.list.indices, parallel.list.indices);
            ASSERT_EQ(serial.weight, parallel.weight);
            ASSERT_EQ(serial.pairs.of_entry, parallel.pairs.of_entry);
            ASSERT_EQ(serial.pairs.row_offsets, parallel.pairs.row_offsets);
            ASSERT_EQ(serial.support_count, parallel.support_count);
            const auto& list = serial.list;
            const auto& w = serial.weight;
            const Pairs& pairs = serial.pairs;
            ASSERT_EQ(list.offsets.size(), static_cast<std::size_t>(nf + ng) + 1);
            ASSERT_EQ(pairs.of_entry.size(), list.indices.size());
            std::size_t listed_pairs = 0;
            for (Index i = 0; i < nf + ng; ++i) {
                const std::vector<Index> got(list.of(i).begin(), list.of(i).end());
                ASSERT_EQ(got, expected_row(serial, i, nf, ghost_pairs))
                    << "row " << i << ", update " << update;
                std::vector<Index> brute;
                for (Index k = 0; k < nf + ng; ++k) {
                    if (k != i && (i < nf || ghost_pairs || k < nf) &&
                        fsi::core::squared_distance(serial.x[k], serial.x[i]) < support2) {
                        brute.push_back(k);
                    }
                }
                std::vector<Index> sorted;
                for (Index q = list.offsets[i]; q < list.offsets[i + 1]; ++q) {
                    const Index k = list.indices[q];
                    const bool inside =
                        fsi::core::squared_distance(serial.x[k], serial.x[i]) < support2;
                    ASSERT_EQ(serial.within_support(i, q), inside);
                    if (inside) {
                        sorted.push_back(k);
                    }
                }
                ASSERT_EQ(static_cast<std::size_t>(serial.support_count[i]), sorted.size());
                std::sort(sorted.begin(), sorted.end());
                ASSERT_EQ(sorted, brute) << "row " << i << ", update " << update;
                std::vector<Index> upper; // the pairs of the entries (i, k), k > i, in order
                for (Index q = list.offsets[i]; q < list.offsets[i + 1]; ++q) {
                    const Index k = list.indices[q];
                    const double r2 = fsi::core::squared_distance(serial.x[k], serial.x[i]);
                    if (r2 < support2) {
                        ASSERT_NEAR(w[q], kernel.value_squared(r2), 1e-15 * kernel.value(0.0));
                    } else {
                        ASSERT_EQ(w[q], 0.0);
                    }
                    const Index pair = pairs.of_entry[q] & (Pairs::kUpperEnd - 1);
                    const bool upper_end = (pairs.of_entry[q] & Pairs::kUpperEnd) != 0;
                    const Index low = upper_end ? k : i; // the row that owns the pair
                    ASSERT_EQ(upper_end, k < i);
                    ASSERT_GE(pair, pairs.row_offsets[low]);
                    ASSERT_LT(pair, pairs.row_offsets[low + 1]);
                    ASSERT_EQ(pairs.neighbour[pair], upper_end ? i : k);
                    ASSERT_EQ(w[q], pairs.weight[pair]) << "pair " << i << " - " << k;
                    if (!upper_end) {
                        upper.push_back(pair);
                    }
                    // The entry (k, i) of the other end has the same weight.
                    const auto mirror = std::find(list.indices.begin() + list.offsets[k],
                                                  list.indices.begin() + list.offsets[k + 1], i);
                    ASSERT_NE(mirror, list.indices.begin() + list.offsets[k + 1]);
                    ASSERT_EQ(w[q], w[mirror - list.indices.begin()]);
                }
                // The row's pairs are its entries (i, k), k > i, in list order.
                ASSERT_EQ(static_cast<std::size_t>(pairs.row_offsets[i + 1] - pairs.row_offsets[i]),
                          upper.size())
                    << "row " << i;
                for (std::size_t t = 0; t < upper.size(); ++t) {
                    EXPECT_EQ(pairs.row_offsets[i] + static_cast<Index>(t), upper[t]);
                }
                listed_pairs += upper.size();
            }
            // Each pair is listed by the row of its lower index once (two entries).
            EXPECT_EQ(2 * listed_pairs, list.indices.size());
        }
        // The candidates were reused between searches.
        EXPECT_LT(serial.searches, 12);
        EXPECT_GT(serial.searches, 0);
    }
}

// The thread blocks of balanced_rows cover the rows once, in order, and each holds its share of
// the entries to within one row's entries (rows of 2 to 40 entries, 1 to 3 threads).
TEST(FluidNeighbourFilter, BalancedRowsSplitTheEntriesEvenly) {
    std::mt19937 rng(3);
    std::uniform_int_distribution<Index> size(2, 40);
    std::vector<Index> prefix{0};
    Index largest = 0;
    for (int i = 0; i < 997; ++i) {
        const Index m = size(rng);
        largest = std::max(largest, m);
        prefix.push_back(prefix.back() + m);
    }
    const Index rows = static_cast<Index>(prefix.size()) - 1;
    for (Index threads = 1; threads <= 3; ++threads) {
        Index next = 0;
        for (Index t = 0; t < threads; ++t) {
            const auto [first, last] = balanced_rows(prefix.data(), rows, t, threads);
            ASSERT_EQ(first, next) << "thread " << t << " of " << threads;
            ASSERT_LE(first, last);
            const double share = static_cast<double>(prefix[rows]) / static_cast<double>(threads);
            EXPECT_NEAR(static_cast<double>(prefix[last] - prefix[first]), share,
                        static_cast<double>(largest));
            next = last;
        }
        EXPECT_EQ(next, rows);
    }
}
