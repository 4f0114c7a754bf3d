// Cell-linked list against the brute-force reference: random points, lattices with distances
// exactly at the radius, coincident points, distinct target sets, boundary points, errors.
#include "fsi/core/error.hpp"
#include "fsi/core/neighbour_search.hpp"

#include <gtest/gtest.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

using fsi::core::Box;
using fsi::core::brute_force_neighbours;
using fsi::core::CellList;
using fsi::core::ConfigError;
using fsi::core::Index;
using fsi::core::kDim;
using fsi::core::NeighbourList;
using fsi::core::SimulationError;
using fsi::core::Vec;

namespace {

Box unit_box(double size = 1.0) {
    Box b;
    b.lower = Vec::Zero();
    b.upper = Vec::Constant(size);
    return b;
}

std::vector<Vec> random_points(std::size_t n, const Box& box, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::vector<Vec> p(n);
    for (auto& x : p) {
        for (int a = 0; a < kDim; ++a) {
            std::uniform_real_distribution<double> u(box.lower[a], box.upper[a]);
            x[a] = u(rng);
        }
    }
    return p;
}

// Cell-centred lattice of n^d points at spacing dx starting at origin + dx/2.
std::vector<Vec> lattice(int n, double dx) {
    std::vector<Vec> p;
    std::vector<int> i(kDim, 0);
    const long total = static_cast<long>(std::pow(n, kDim));
    for (long k = 0; k < total; ++k) {
        long r = k;
        Vec x;
        for (int a = 0; a < kDim; ++a) {
            x[a] = (static_cast<double>(r % n) + 0.5) * dx;
            r /= n;
        }
        p.push_back(x);
    }
    return p;
}

void expect_equal_lists(const NeighbourList& a, const NeighbourList& b) {
    ASSERT_EQ(a.offsets, b.offsets);
    ASSERT_EQ(a.indices, b.indices);
}

void expect_sorted_lists(const NeighbourList& list) {
    for (Index i = 0; i + 1 < static_cast<Index>(list.offsets.size()); ++i) {
        const auto row = list.of(i);
        EXPECT_TRUE(std::is_sorted(row.begin(), row.end())) << "target " << i;
    }
}

} // namespace

TEST(CoreCellList, MatchesBruteForceOnRandomPoints) {
    const Box box = unit_box(2.0);
    for (unsigned seed : {1u, 2u, 3u, 4u}) {
        for (std::size_t n :
             {std::size_t{2}, std::size_t{50}, std::size_t{700}, std::size_t{3000}}) {
            const auto points = random_points(n, box, seed);
            for (double radius : {0.05, 0.13, 0.4}) {
                CellList cells(box, radius);
                cells.build(points);
                NeighbourList fast;
                NeighbourList slow;
                cells.self_query(radius, fast);
                brute_force_neighbours(points, points, radius, true, slow);
                expect_equal_lists(fast, slow);
                cells.query(points, radius, true, fast);
                expect_equal_lists(fast, slow);
            }
        }
    }
}

TEST(CoreCellList, CellLargerThanRadiusGivesSameLists) {
    const Box box = unit_box();
    const auto points = random_points(2000, box, 11);
    const double radius = 0.03;
    CellList cells(box, 0.1); // cells ~3 radii wide: more candidates, same neighbours
    cells.build(points);
    NeighbourList fast;
    NeighbourList slow;
    cells.self_query(radius, fast);
    brute_force_neighbours(points, points, radius, true, slow);
    expect_equal_lists(fast, slow);
}

TEST(CoreCellList, LatticeAtExactRadiusAgreesWithBruteForce) {
    // Radii equal to lattice distances (dx, sqrt(2) dx, 2 dx, 3 dx) put many pairs exactly at
    // the radius (dx = 0.125: exactly in binary; dx = 0.1: within an ulp of it). Both searches
    // evaluate the same expression, so they must agree pair for pair.
    const int side = kDim == 2 ? 30 : 10;
    for (double dx : {0.125, 0.1}) {
        const auto points = lattice(side, dx);
        Box box;
        box.lower = Vec::Zero();
        box.upper = Vec::Constant(side * dx);
        for (double radius : {dx, std::sqrt(2.0) * dx, 2.0 * dx, 3.0 * dx, 3.6 * dx}) {
            CellList cells(box, radius);
            cells.build(points);
            NeighbourList fast;
            NeighbourList slow;
            cells.self_query(radius, fast);
            brute_force_neighbours(points, points, radius, true, slow);
            expect_equal_lists(fast, slow);
            if (dx == 0.125 && radius == 2.0 * dx && kDim == 2) {
                // Exact distances: offsets with i^2 + j^2 < 4 only (the 4 at distance 2 dx
                // are excluded by the strict rule): 8 neighbours.
                EXPECT_EQ(fast.count(side / 2 + side * (side / 2)), 8);
            }
        }
    }
}

TEST(CoreCellList, StrictRadiusExcludesPairAtExactlyTheRadius) {
    // Spacing 0.25 is exact in binary: the pair is at exactly the radius and is excluded.
    std::vector<Vec> points(2, Vec::Constant(0.5));
    points[1][0] = 0.75;
    CellList cells(unit_box(), 0.25);
    cells.build(points);
    NeighbourList list;
    cells.self_query(0.25, list);
    EXPECT_EQ(list.pair_count(), 0u);
    // One ulp further the pair is inside.
    CellList wider(unit_box(), 0.3);
    wider.build(points);
    wider.self_query(std::nextafter(0.25, 1.0), list);
    EXPECT_EQ(list.pair_count(), 2u);
}

TEST(CoreCellList, InteriorLatticePointHasExpectedNeighbourCount) {
    // Radius 3.6 dx (the fluid's 3h with h = 1.2 dx). 2D: lattice offsets with i^2 + j^2 <
    // 12.96 are the 7 x 7 block minus the 12 with i^2 + j^2 in {13, 18}, minus the origin: 36.
    // 3D: the offsets with i^2 + j^2 + k^2 <= 12 are r_3(n) summed over n = 0 ... 12
    // (1 + 6 + 12 + 8 + 6 + 24 + 24 + 0 + 12 + 30 + 24 + 24 + 8 = 179), minus the origin: 178.
    const int n = kDim == 2 ? 40 : 20;
    const double dx = 1.0 / n;
    const auto points = lattice(n, dx);
    CellList cells(unit_box(), 3.6 * dx);
    cells.build(points);
    NeighbourList list;
    cells.self_query(3.6 * dx, list);
    const Index half = n / 2;
    const Index centre = kDim == 2 ? half + n * half : half + n * (half + n * half);
    EXPECT_EQ(list.count(centre), kDim == 2 ? 36 : 178);
}

TEST(CoreCellList, CoincidentParticlesAreNeighbours) {
    std::vector<Vec> points(3, Vec::Constant(0.3));
    points.push_back(Vec::Constant(0.9));
    CellList cells(unit_box(), 0.1);
    cells.build(points);
    NeighbourList list;
    cells.self_query(0.1, list);
    ASSERT_EQ(list.count(0), 2);
    EXPECT_EQ(list.of(0)[0], 1);
    EXPECT_EQ(list.of(0)[1], 2);
    EXPECT_EQ(list.count(3), 0);
    // Without exclude_self a particle finds itself (distance 0 < radius).
    cells.query(points, 0.1, false, list);
    EXPECT_EQ(list.count(0), 3);
    EXPECT_EQ(list.count(3), 1);
}

TEST(CoreCellList, DistinctTargetSetMatchesBruteForce) {
    // Fluid-ghost use: sources are wall points, targets are fluid points.
    const Box box = unit_box();
    const auto sources = random_points(1500, box, 21);
    const auto targets = random_points(900, box, 22);
    const double radius = 0.07;
    CellList cells(box, radius);
    cells.build(sources);
    NeighbourList fast;
    NeighbourList slow;
    cells.query(targets, radius, false, fast);
    brute_force_neighbours(targets, sources, radius, false, slow);
    expect_equal_lists(fast, slow);
    EXPECT_EQ(fast.offsets.size(), targets.size() + 1);
}

TEST(CoreCellList, ListsAreSortedAscending) {
    const Box box = unit_box();
    const auto points = random_points(4000, box, 5);
    CellList cells(box, 0.05);
    cells.build(points);
    NeighbourList list;
    cells.self_query(0.05, list);
    ASSERT_GT(list.pair_count(), 0u);
    expect_sorted_lists(list);
}

TEST(CoreCellList, PointsOnDomainBoundaryAreAccepted) {
    // Corners and faces of the domain (upper faces included) are inside.
    const Box box = unit_box();
    std::vector<Vec> points = {Vec::Zero(), Vec::Constant(1.0), Vec::Constant(0.5)};
    Vec face = Vec::Constant(0.999);
    face[0] = 1.0;
    points.push_back(face);
    CellList cells(box, 0.3);
    cells.build(points);
    NeighbourList fast;
    NeighbourList slow;
    cells.self_query(0.3, fast);
    brute_force_neighbours(points, points, 0.3, true, slow);
    expect_equal_lists(fast, slow);
    EXPECT_EQ(fast.count(1), 1); // the upper corner sees the face point
}

TEST(CoreCellList, SourceOutsideDomainIsNamed) {
    std::vector<Vec> points(4, Vec::Constant(0.5));
    points[2][0] = 1.25;
    CellList cells(unit_box(), 0.1);
    try {
        cells.build(points);
        FAIL() << "expected SimulationError";
    } catch (const SimulationError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("particle 2"), std::string::npos) << message;
        EXPECT_NE(message.find("1.25"), std::string::npos) << message;
        EXPECT_NE(message.find("outside the domain"), std::string::npos) << message;
    }
}

TEST(CoreCellList, TargetOutsideDomainIsNamed) {
    std::vector<Vec> sources(4, Vec::Constant(0.5));
    std::vector<Vec> targets(3, Vec::Constant(0.5));
    targets[1][kDim - 1] = -0.5;
    CellList cells(unit_box(), 0.1);
    cells.build(sources);
    NeighbourList list;
    try {
        cells.query(targets, 0.1, false, list);
        FAIL() << "expected SimulationError";
    } catch (const SimulationError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("target particle 1"), std::string::npos) << message;
        EXPECT_NE(message.find("-0.5"), std::string::npos) << message;
    }
}

TEST(CoreCellList, NanPositionIsReported) {
    std::vector<Vec> points(5, Vec::Constant(0.5));
    points[3][0] = std::numeric_limits<double>::quiet_NaN();
    CellList cells(unit_box(), 0.1);
    try {
        cells.build(points);
        FAIL() << "expected SimulationError";
    } catch (const SimulationError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("particle 3"), std::string::npos) << message;
        EXPECT_NE(message.find("non-finite"), std::string::npos) << message;
    }
}

TEST(CoreCellList, EmptySetGivesEmptyLists) {
    CellList cells(unit_box(), 0.1);
    cells.build({});
    NeighbourList list;
    cells.self_query(0.1, list);
    EXPECT_EQ(list.offsets.size(), 1u);
    EXPECT_EQ(list.pair_count(), 0u);
    const std::vector<Vec> targets(2, Vec::Constant(0.5));
    cells.query(targets, 0.1, false, list);
    EXPECT_EQ(list.offsets.size(), 3u);
    EXPECT_EQ(list.pair_count(), 0u);
}

TEST(CoreCellList, SingleParticleHasNoNeighbours) {
    const std::vector<Vec> points(1, Vec::Constant(0.2));
    CellList cells(unit_box(), 0.5);
    cells.build(points);
    NeighbourList list;
    cells.self_query(0.5, list);
    ASSERT_EQ(list.offsets.size(), 2u);
    EXPECT_EQ(list.count(0), 0);
}

TEST(CoreCellList, RadiusLargerThanCellSizeIsRejected) {
    const std::vector<Vec> points(2, Vec::Constant(0.2));
    CellList cells(unit_box(), 0.1);
    cells.build(points);
    NeighbourList list;
    try {
        cells.self_query(0.15, list);
        FAIL() << "expected ConfigError";
    } catch (const ConfigError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("0.15"), std::string::npos) << message;
        EXPECT_NE(message.find("cell size"), std::string::npos) << message;
    }
    EXPECT_THROW(cells.query(points, 0.15, false, list), ConfigError);
    EXPECT_THROW(cells.query(points, -1.0, false, list), ConfigError);
}

TEST(CoreCellList, BadConstructionArgumentsAreRejected) {
    EXPECT_THROW(CellList(unit_box(), 0.0), ConfigError);
    EXPECT_THROW(CellList(unit_box(), std::numeric_limits<double>::quiet_NaN()), ConfigError);
    Box flat = unit_box();
    flat.upper[0] = flat.lower[0];
    EXPECT_THROW(CellList(flat, 0.1), ConfigError);
    EXPECT_THROW(CellList(unit_box(1e6), 1e-6), ConfigError); // 10^24 cells
}

TEST(CoreCellList, RebuildAfterMotionMatchesBruteForce) {
    const Box box = unit_box();
    auto points = random_points(1000, box, 8);
    CellList cells(box, 0.06);
    NeighbourList fast;
    NeighbourList slow;
    for (int step = 0; step < 3; ++step) {
        cells.build(points);
        cells.self_query(0.06, fast);
        brute_force_neighbours(points, points, 0.06, true, slow);
        expect_equal_lists(fast, slow);
        for (auto& x : points) {
            x = (x * 1.3 + Vec::Constant(0.17)).unaryExpr([](double v) {
                return v - std::floor(v);
            });
        }
    }
}

TEST(CoreCellList, ResultIndependentOfThreadCount) {
    const Box box = unit_box();
    const auto points = random_points(20000, box, 9); // several thread blocks
    CellList cells(box, 0.04);
    cells.build(points);
    NeighbourList parallel;
    cells.self_query(0.04, parallel);
#ifdef _OPENMP
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
#endif
    NeighbourList serial;
    cells.self_query(0.04, serial);
    NeighbourList serial_query;
    cells.query(points, 0.04, true, serial_query);
#ifdef _OPENMP
    omp_set_num_threads(threads);
#endif
    expect_equal_lists(parallel, serial);
    NeighbourList parallel_query;
    cells.query(points, 0.04, true, parallel_query);
    expect_equal_lists(parallel_query, serial_query);
    expect_equal_lists(parallel_query, parallel);
}

TEST(CoreCellList, SpatialOrderIsPermutationSortedByCell) {
    const Box box = unit_box();
    const auto points = random_points(3000, box, 13);
    const double cell = 0.1;
    const auto order = fsi::core::spatial_sort_permutation(points, cell, box);
    ASSERT_EQ(order.size(), points.size());
    auto sorted = order;
    std::sort(sorted.begin(), sorted.end());
    std::vector<Index> identity(points.size());
    std::iota(identity.begin(), identity.end(), Index{0});
    EXPECT_EQ(sorted, identity);
    // Consecutive particles in the order are in non-decreasing cells (row-major, x fastest).
    CellList cells(box, cell);
    const int n_axis =
        static_cast<int>(std::floor(1.0 / (cell / CellList::kSubdivision * (1.0 + 1e-10))));
    auto cell_of = [&](const Vec& x) {
        long c = 0;
        for (int a = kDim - 1; a >= 0; --a) {
            c = c * n_axis + std::min(n_axis - 1, static_cast<int>(x[a] * n_axis));
        }
        return c;
    };
    for (std::size_t k = 1; k < order.size(); ++k) {
        EXPECT_LE(cell_of(points[order[k - 1]]), cell_of(points[order[k]]));
    }
    // Reordering the input does not change who is neighbour of whom.
    std::vector<Vec> reordered(points.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
        reordered[k] = points[order[k]];
    }
    NeighbourList original;
    NeighbourList permuted;
    cells.build(points);
    cells.self_query(cell, original);
    cells.build(reordered);
    cells.self_query(cell, permuted);
    EXPECT_EQ(original.pair_count(), permuted.pair_count());
    for (std::size_t k = 0; k < order.size(); ++k) {
        std::vector<Index> mapped;
        for (Index j : permuted.of(static_cast<Index>(k))) {
            mapped.push_back(order[j]);
        }
        std::sort(mapped.begin(), mapped.end());
        const auto row = original.of(order[k]);
        EXPECT_TRUE(std::equal(mapped.begin(), mapped.end(), row.begin(), row.end()));
    }
}

TEST(CoreCellList, ReorderingBySpatialOrderKeepsNeighboursCloseInMemory) {
    // After apply_permutation by spatial_order(), particle index order is cell order (which
    // also lets the query skip sorting its lists), and inverse_permutation maps old indices to
    // new ones.
    const Box box = unit_box();
    auto points = random_points(6000, box, 17);
    const auto original = points;
    CellList cells(box, 0.03);
    cells.build(points);
    const auto order = cells.spatial_order();
    std::vector<Vec> scratch;
    fsi::core::apply_permutation<Vec>(order, points, scratch);
    const auto position = fsi::core::inverse_permutation(order);
    for (std::size_t i = 0; i < original.size(); ++i) {
        EXPECT_EQ(points[position[i]], original[i]);
    }
    // In cell order, consecutive particles are close: the mean index distance of neighbours
    // drops from ~N/3 (random order) to about one cell row.
    auto mean_index_gap = [&](const std::vector<Vec>& p) {
        CellList c(box, 0.03);
        c.build(p);
        NeighbourList list;
        c.self_query(0.03, list);
        double sum = 0.0;
        for (Index i = 0; i < static_cast<Index>(p.size()); ++i) {
            for (Index j : list.of(i)) {
                sum += std::abs(static_cast<double>(j - i));
            }
        }
        return sum / static_cast<double>(list.pair_count());
    };
    EXPECT_GT(mean_index_gap(original), 1000.0);
    EXPECT_LT(mean_index_gap(points), 300.0);
    EXPECT_THROW(fsi::core::inverse_permutation(std::vector<Index>{0, 0, 1}), SimulationError);
    EXPECT_THROW(fsi::core::inverse_permutation(std::vector<Index>{0, 3, 1}), SimulationError);
}

namespace {

// Fraction of the neighbour pairs (radius r) of `points` whose indices differ by less than
// `window`: how many of the neighbours a sweep over the arrays finds in its recent past.
double fraction_within_window(const std::vector<Vec>& points, const Box& box, double r,
                              Index window) {
    CellList cells(box, r);
    cells.build(points);
    NeighbourList list;
    cells.query(points, r, true, list);
    double near = 0.0;
    for (Index i = 0; i < static_cast<Index>(points.size()); ++i) {
        for (Index j : list.of(i)) {
            near += std::abs(j - i) < window ? 1.0 : 0.0;
        }
    }
    return near / static_cast<double>(list.pair_count());
}

} // namespace

TEST(CoreMortonOrder, IsAPermutationWithTiesInInputOrder) {
    const Box box = unit_box();
    auto points = random_points(5000, box, 23);
    points.push_back(points[10]); // a tie: same cell as point 10, later in the input
    std::vector<Index> order;
    std::vector<std::uint64_t> keys;
    fsi::core::morton_order(points, box, 0.01, order, keys);
    ASSERT_EQ(order.size(), points.size());
    const auto position = fsi::core::inverse_permutation(order); // throws if not a permutation
    EXPECT_LT(position[10], position[5000]);
    // Z-order: of two points in the two halves of the box along x (same y half, at the first
    // level of the curve) the lower-x one comes first.
    const std::vector<Vec> two = {Vec::Constant(0.75), Vec::Constant(0.25)};
    fsi::core::morton_order(two, box, 0.01, order, keys);
    EXPECT_EQ(order, (std::vector<Index>{1, 0}));
    EXPECT_THROW(fsi::core::morton_order(two, box, 0.0, order, keys), ConfigError);
    const std::vector<Vec> outside = {Vec::Constant(0.5), Vec::Constant(1.5)};
    EXPECT_THROW(fsi::core::morton_order(outside, box, 0.01, order, keys), SimulationError);
}

TEST(CoreMortonOrder, KeepsNeighboursInABoundedIndexWindowAtAnySize) {
    // Same neighbour count (~30) at 4e3 and 2.56e5 points. In row-major cell order a sweep
    // holds a few rows of cells of the whole domain (a window that grows as sqrt(N)); in
    // Z-order most neighbours stay within a fixed window whatever N.
    constexpr Index kWindow = 512; // ~17 neighbour counts: a few tens of kB of particle data
    std::vector<double> in_morton;
    std::vector<double> in_rows;
    for (const std::size_t n : {std::size_t{4000}, std::size_t{256000}}) {
        const Box box = unit_box();
        const double r = std::sqrt(30.0 / (M_PI * static_cast<double>(n)));
        auto points = random_points(n, box, 29);
        std::vector<Index> order;
        std::vector<std::uint64_t> keys;
        fsi::core::morton_order(points, box, 0.5 * r, order, keys);
        std::vector<Vec> scratch;
        auto morton = points;
        fsi::core::apply_permutation<Vec>(order, morton, scratch);
        auto rows = points;
        CellList cells(box, r);
        cells.build(points);
        fsi::core::apply_permutation<Vec>(cells.spatial_order(), rows, scratch);
        in_morton.push_back(fraction_within_window(morton, box, r, kWindow));
        in_rows.push_back(fraction_within_window(rows, box, r, kWindow));
        std::cout << n << " points: fraction of neighbours within " << kWindow
                  << " indices: Z-order " << in_morton.back() << ", row-major cells "
                  << in_rows.back() << "\n";
    }
    EXPECT_GT(in_morton[0], 0.8);
    EXPECT_GT(in_morton[1], in_morton[0] - 0.05); // bounded window: does not drop with N
    EXPECT_LT(in_rows[1], in_rows[0] - 0.2);      // rows: drops as the domain widens
}

TEST(CoreCellList, UnsortedListsHoldTheSameNeighboursInAFixedOrder) {
    // sort_lists = false: each list is the sorted list's set, in cell-visit order, the same
    // for one and two threads.
    const Box box = unit_box();
    auto points = random_points(9000, box, 31);
    std::vector<Index> order;
    std::vector<std::uint64_t> keys;
    fsi::core::morton_order(points, box, 0.01, order, keys);
    std::vector<Vec> scratch;
    fsi::core::apply_permutation<Vec>(order, points, scratch);
    CellList cells(box, 0.03);
    cells.build(points);
    NeighbourList sorted;
    NeighbourList unsorted;
    cells.query(points, 0.03, true, sorted);
    cells.query(points, 0.03, true, unsorted, false);
    ASSERT_EQ(sorted.offsets, unsorted.offsets);
    bool any_unsorted = false;
    for (Index i = 0; i < static_cast<Index>(points.size()); ++i) {
        std::vector<Index> row(unsorted.of(i).begin(), unsorted.of(i).end());
        any_unsorted |= !std::is_sorted(row.begin(), row.end());
        std::sort(row.begin(), row.end());
        ASSERT_TRUE(std::equal(row.begin(), row.end(), sorted.of(i).begin(), sorted.of(i).end()));
    }
    EXPECT_TRUE(any_unsorted); // Z-order sources: the visit order is not ascending
#ifdef _OPENMP
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    NeighbourList one;
    cells.query(points, 0.03, true, one, false);
    omp_set_num_threads(2);
    NeighbourList two;
    cells.query(points, 0.03, true, two, false);
    omp_set_num_threads(threads);
    EXPECT_EQ(one.indices, two.indices);
    EXPECT_EQ(one.indices, unsorted.indices);
#endif
}
