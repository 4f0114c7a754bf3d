// Particle generation: lattice counts and spacing, polygons, tank wall layers (no overlap with
// the fluid, full kernel support, corners), carving, box selection.
#include "fsi/core/error.hpp"
#include "fsi/core/geometry.hpp"
#include "fsi/core/neighbour_search.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

using namespace fsi::core;

namespace {

// Relative slack for lattice coordinates computed as x0 + (i + 1/2) dx.
constexpr double kRoundOff = 1e-9;

Vec vec(double x, double y, double z = 0.0) {
    Vec v;
    v[0] = x;
    v[1] = y;
    if constexpr (kDim == 3) {
        v[2] = z;
    }
    return v;
}

double min_distance(const std::vector<Vec>& a, const std::vector<Vec>& b, bool same_set) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < a.size(); ++i) {
        for (std::size_t j = same_set ? i + 1 : 0; j < b.size(); ++j) {
            best = std::min(best, (a[i] - b[j]).norm());
        }
    }
    return best;
}

} // namespace

TEST(CoreGeometryFillBox, CountAndSpacingMatchTheLattice) {
    const double dx = 0.1;
    const auto points = fill_box(vec(0.0, 0.0, 0.0), vec(1.0, 0.5, 0.3), dx);
    const std::size_t expected = kDim == 2 ? 10 * 5 : 10 * 5 * 3;
    ASSERT_EQ(points.size(), expected);
    EXPECT_NEAR(min_distance(points, points, true), dx, kRoundOff * dx);
    EXPECT_NEAR(points[0][0], 0.05, kRoundOff);
    EXPECT_NEAR(points[0][1], 0.05, kRoundOff);
    EXPECT_NEAR(points[1][0], 0.15, kRoundOff); // first axis fastest
    for (const auto& x : points) {
        EXPECT_GT(x[0], 0.0);
        EXPECT_LT(x[0], 1.0);
        EXPECT_GT(x[1], 0.0);
        EXPECT_LT(x[1], 0.5);
    }
}

TEST(CoreGeometryFillBox, WidthNotMultipleOfSpacingRoundsCount) {
    const auto points = fill_box(vec(0.0, 0.0, 0.0), vec(1.04, 0.26, 0.26), 0.1);
    const std::size_t expected = kDim == 2 ? 10 * 3 : 10 * 3 * 3;
    EXPECT_EQ(points.size(), expected);
}

TEST(CoreGeometryFillBox, TouchingBoxesShareNoParticle) {
    const double dx = 0.05;
    const auto left = fill_box(vec(0.0, 0.0, 0.0), vec(0.5, 0.5, 0.2), dx);
    const auto right = fill_box(vec(0.5, 0.0, 0.0), vec(1.0, 0.5, 0.2), dx);
    EXPECT_NEAR(min_distance(left, right, false), dx, kRoundOff * dx);
}

TEST(CoreGeometryFillBox, BadSpacingOrTooSmallBoxIsRejected) {
    EXPECT_THROW(fill_box(vec(0, 0, 0), vec(1, 1, 1), 0.0), ConfigError);
    EXPECT_THROW(fill_box(vec(0, 0, 0), vec(1, 1, 1), -0.1), ConfigError);
    EXPECT_THROW(fill_box(vec(0, 0, 0), vec(1, 1, 1), std::nan("")), ConfigError);
    EXPECT_THROW(fill_box(vec(0, 0, 0), vec(1, 0.05, 1), 0.1), ConfigError);
    EXPECT_THROW(fill_box(vec(0, 0, 0), vec(1, 1, 1), 1e-7), ConfigError); // 10^14 points
    // Exactly one spacing wide is fine: one particle across.
    EXPECT_EQ(fill_box(vec(0, 0, 0), vec(0.1, 0.1, 0.1), 0.1).size(), 1u);
}

TEST(CoreGeometryFillPolygon, RectangleEqualsFillBox) {
    if constexpr (kDim != 2) {
        GTEST_SKIP() << "polygons are 2D";
    }
    const double dx = 0.02;
    const std::vector<Vec> rectangle = {vec(0.1, 0.2), vec(0.5, 0.2), vec(0.5, 0.34),
                                        vec(0.1, 0.34)};
    const auto from_polygon = fill_polygon(rectangle, dx, vec(0.1, 0.2));
    const auto from_box = fill_box(vec(0.1, 0.2), vec(0.5, 0.34), dx);
    ASSERT_EQ(from_polygon.size(), from_box.size());
    for (std::size_t k = 0; k < from_box.size(); ++k) {
        EXPECT_NEAR((from_polygon[k] - from_box[k]).norm(), 0.0, kRoundOff * dx);
    }
}

TEST(CoreGeometryFillPolygon, TriangleCountApproachesAreaAndPointsAreInside) {
    if constexpr (kDim != 2) {
        GTEST_SKIP() << "polygons are 2D";
    }
    const double dx = 0.01;
    const std::vector<Vec> triangle = {vec(0.0, 0.0), vec(1.0, 0.0), vec(0.0, 0.6)};
    const auto points = fill_polygon(triangle, dx, Vec::Zero());
    const double area = 0.5 * 1.0 * 0.6;
    // Boundary error of a lattice count is O(perimeter / dx) = ~300 of ~3000 points; the
    // count lies within half of it.
    const double perimeter = 1.0 + 0.6 + std::hypot(1.0, 0.6);
    EXPECT_NEAR(static_cast<double>(points.size()), area / (dx * dx), 0.5 * perimeter / dx);
    for (const auto& x : points) {
        EXPECT_GT(x[0], 0.0);
        EXPECT_GT(x[1], 0.0);
        EXPECT_LT(x[0] / 1.0 + x[1] / 0.6, 1.0);
    }
    // Reversed orientation selects the same points.
    const std::vector<Vec> reversed(triangle.rbegin(), triangle.rend());
    EXPECT_EQ(fill_polygon(reversed, dx, Vec::Zero()).size(), points.size());
}

TEST(CoreGeometryFillPolygon, NonConvexPolygonLeavesTheNotchEmpty) {
    if constexpr (kDim != 2) {
        GTEST_SKIP() << "polygons are 2D";
    }
    // U shape: 1 x 1 square with the notch [0.4, 0.6] x [0.3, 1] removed.
    const std::vector<Vec> u = {vec(0, 0),     vec(1, 0),     vec(1, 1),     vec(0.6, 1),
                                vec(0.6, 0.3), vec(0.4, 0.3), vec(0.4, 1.0), vec(0, 1)};
    const double dx = 0.05;
    const auto points = fill_polygon(u, dx, Vec::Zero());
    EXPECT_EQ(points.size(), 400u - 4u * 14u);
    for (const auto& x : points) {
        EXPECT_FALSE(x[0] > 0.4 && x[0] < 0.6 && x[1] > 0.3);
    }
}

TEST(CoreGeometryFillPolygon, DegeneratePolygonIsRejected) {
    if constexpr (kDim != 2) {
        GTEST_SKIP() << "polygons are 2D";
    }
    const std::vector<Vec> two = {vec(0, 0), vec(1, 0)};
    EXPECT_THROW(fill_polygon(two, 0.1, Vec::Zero()), ConfigError);
    const std::vector<Vec> bad = {vec(0, 0), vec(1, 0), vec(std::nan(""), 1)};
    EXPECT_THROW(fill_polygon(bad, 0.1, Vec::Zero()), ConfigError);
}

TEST(CoreGeometryTankWalls, CountsForOpenAndClosedTank) {
    const double dx = 0.1;
    const int layers = 4;
    const auto open = tank_wall_layers(vec(0, 0, 0), vec(1.0, 0.6, 0.5), dx, layers, false);
    const auto closed = tank_wall_layers(vec(0, 0, 0), vec(1.0, 0.6, 0.5), dx, layers, true);
    if constexpr (kDim == 2) {
        EXPECT_EQ(open.size(), static_cast<std::size_t>((10 + 8) * (6 + 4) - 10 * 6));
        EXPECT_EQ(closed.size(), static_cast<std::size_t>((10 + 8) * (6 + 8) - 10 * 6));
    } else {
        EXPECT_EQ(open.size(), static_cast<std::size_t>(18 * 14 * 9 - 10 * 6 * 5));
        EXPECT_EQ(closed.size(), static_cast<std::size_t>(18 * 14 * 13 - 10 * 6 * 5));
    }
}

TEST(CoreGeometryTankWalls, WallsDoNotOverlapFluidAndCornersAreFilled) {
    const double dx = 0.05;
    const int layers = 4;
    const Vec lower = vec(0.0, 0.0, 0.0);
    const Vec upper = vec(1.0, 0.5, 0.4);
    const auto fluid = fill_box(lower, upper, dx);
    const auto walls = tank_wall_layers(lower, upper, dx, layers, false);
    // Fluid + walls is one lattice: no two points closer than dx.
    std::vector<Vec> all = fluid;
    all.insert(all.end(), walls.begin(), walls.end());
    EXPECT_NEAR(min_distance(all, all, true), dx, kRoundOff * dx);
    // The outermost bottom-left and bottom-right corner points exist.
    const double outer = (layers - 0.5) * dx;
    for (double x : {lower[0] - outer, upper[0] + outer}) {
        Vec corner = Vec::Constant(lower[1] - outer);
        corner[0] = x;
        const bool found = std::any_of(walls.begin(), walls.end(), [&](const Vec& p) {
            return (p - corner).norm() < kRoundOff;
        });
        EXPECT_TRUE(found) << "corner at x = " << x;
    }
    // No wall point above the open top.
    for (const auto& p : walls) {
        EXPECT_LT(p[kDim - 1], upper[kDim - 1]);
    }
}

TEST(CoreGeometryTankWalls, FourLayersCoverTheKernelSupportOfEveryFluidParticle) {
    // Support 3h = 3.6 dx: with >= 4 layers every fluid particle of a closed tank sees the full
    // neighbourhood of an infinite lattice (36 neighbours in 2D, 178 in 3D: the counts of
    // CoreCellList.InteriorLatticePointHasExpectedNeighbourCount), i.e. the support is never
    // truncated by the walls.
    const double dx = 0.02;
    const Vec lower = vec(0.0, 0.0, 0.0);
    const Vec upper = vec(0.4, 0.3, 0.2);
    const auto fluid = fill_box(lower, upper, dx);
    const auto walls = tank_wall_layers(lower, upper, dx, 4, true);
    Box domain;
    domain.lower = lower - Vec::Constant(5 * dx);
    domain.upper = upper + Vec::Constant(5 * dx);
    const double radius = 3.6 * dx;
    CellList cells(domain, radius);
    NeighbourList fluid_fluid;
    NeighbourList fluid_wall;
    cells.build(fluid);
    cells.self_query(radius, fluid_fluid);
    cells.build(walls);
    cells.query(fluid, radius, false, fluid_wall);
    for (Index i = 0; i < static_cast<Index>(fluid.size()); ++i) {
        EXPECT_EQ(fluid_fluid.count(i) + fluid_wall.count(i), kDim == 2 ? 36 : 178)
            << "fluid particle " << i;
    }
}

TEST(CoreGeometryTankWalls, BadArgumentsAreRejected) {
    EXPECT_THROW(tank_wall_layers(vec(0, 0, 0), vec(1, 1, 1), 0.1, 0, false), ConfigError);
    EXPECT_THROW(tank_wall_layers(vec(0, 0, 0), vec(1, 1, 1), 0.0, 4, false), ConfigError);
    EXPECT_THROW(tank_wall_layers(vec(0, 0, 0), vec(-1, 1, 1), 0.1, 4, false), ConfigError);
}

TEST(CoreGeometryRemoveOverlapping, RemovesExactlyThePointsCloserThanTolerance) {
    const double dx = 0.05;
    const auto wall = fill_box(vec(0, 0, 0), vec(1, 1, 0.2), dx);
    const std::vector<Vec> solid = {vec(0.5, 0.5, 0.1), vec(0.52, 0.55, 0.1), vec(0.9, 0.1, 0.1)};
    const double tolerance = 0.07;
    const auto kept = remove_overlapping(wall, solid, tolerance);
    std::vector<Vec> expected;
    for (const auto& p : wall) {
        const bool near = std::any_of(solid.begin(), solid.end(), [&](const Vec& s) {
            return squared_distance(s, p) < tolerance * tolerance;
        });
        if (!near) {
            expected.push_back(p);
        }
    }
    ASSERT_LT(expected.size(), wall.size());
    ASSERT_EQ(kept.size(), expected.size());
    for (std::size_t k = 0; k < kept.size(); ++k) {
        EXPECT_EQ(kept[k], expected[k]); // same points, same order
    }
}

TEST(CoreGeometryRemoveOverlapping, ZeroToleranceOrEmptyOtherKeepsAll) {
    const auto points = fill_box(vec(0, 0, 0), vec(1, 1, 0.2), 0.1);
    EXPECT_EQ(remove_overlapping(points, points, 0.0).size(), points.size());
    EXPECT_EQ(remove_overlapping(points, {}, 0.5).size(), points.size());
    EXPECT_TRUE(remove_overlapping(points, points, 0.01).empty());
    EXPECT_THROW(remove_overlapping(points, points, -1.0), ConfigError);
}

TEST(CoreGeometrySelectInBox, SelectionIsInclusiveAndOrdered) {
    const std::vector<Vec> points = {vec(0, 0, 0), vec(0.5, 0.5, 0.5), vec(1, 1, 1),
                                     vec(1.01, 0.5, 0.5), vec(0.2, -0.1, 0.2)};
    const auto selected = select_in_box(points, vec(0, 0, 0), vec(1, 1, 1));
    EXPECT_EQ(selected, (std::vector<Index>{0, 1, 2}));
}
