// The coupling interface of the finite-element solid: placement of the sample points on the
// fluid's lattice and the transfer between points and nodes.
#include "fem_test_case.hpp"

#include "fsi/fem/elastic_model.hpp"
#include "fsi/fem/interface_band.hpp"
#include "fsi/fem/point_sampler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace fsi::fem {
namespace {

using testing::box_case;
using testing::settings_from;

TEST(FemInterfaceBand, VolumesTileTheBodyWhenTheBandCoversIt) {
    // The plate of the dam-break case: 12 mm x 86 mm, lattice 4 mm from the origin, band
    // 14.4 mm (deeper than half the thickness: the whole body).
    const std::vector<BoxSettings> boxes{{Vec(0.292, -0.006), Vec(0.304, 0.08)}};
    const BandPoints band = band_points(boxes, std::nullopt, 0.004, 0.0144, Vec::Zero());
    double area = 0.0;
    for (double v : band.volumes) {
        area += v;
    }
    // Exact clipping of each lattice cell by the box: round-off only.
    EXPECT_NEAR(area, 0.012 * 0.086, 1e-12);
    // Sites x = 0.292 .. 0.304 (4 columns, the outer two on the faces: half cells) and
    // y = -0.004 .. 0.08 (22 rows; the cell of y = -0.008 meets the body on a line only).
    EXPECT_EQ(band.positions.size(), 4u * 22u);
    for (const Vec& p : band.positions) {
        EXPECT_TRUE(p[0] >= 0.292 - 1e-12 && p[0] <= 0.304 + 1e-12 && p[1] >= -0.006 - 1e-12 &&
                    p[1] <= 0.08 + 1e-12);
    }
}

TEST(FemInterfaceBand, ThinBandOfAThickBodyHasTheBandArea) {
    // A 0.2 m x 0.1 m block, band 0.01 m, lattice 0.004 m offset by (0.001, 0.002), wetted
    // above y = 0.02: band = block ∩ {y >= 0.02} within 0.01 of the outside.
    const std::vector<BoxSettings> boxes{{Vec(0.0, 0.0), Vec(0.2, 0.1)}};
    const BoxSettings wetted{Vec(-1.0, 0.02), Vec(1.0, 1.0)};
    const BandPoints band = band_points(boxes, wetted, 0.004, 0.01, Vec(0.001, 0.002));
    double area = 0.0;
    for (double v : band.volumes) {
        area += v;
    }
    // Two side strips 0.01 x 0.08 and the top strip 0.18 x 0.01 (convex body: polygonal band).
    const double exact = 2.0 * 0.01 * 0.08 + 0.18 * 0.01;
    // The inner edge is resolved to spacing / 2^8 by bisection: error <= perimeter x that.
    EXPECT_NEAR(area, exact, 0.4 * 0.004 / 256.0);
    for (std::size_t s = 0; s < band.positions.size(); ++s) {
        EXPECT_LE(depth_in_body(boxes, band.positions[s]), 0.01 + 0.004) << s;
        EXPECT_GT(band.volumes[s], 0.0);
    }
}

class FemPointSamplerTest : public ::testing::TestWithParam<int> {};

TEST_P(FemPointSamplerTest, NodalForcesKeepTheTotalForceAndTheVirtualWork) {
    const ElasticModel model(settings_from(box_case("linear_elastic", GetParam())));
    std::mt19937 random(12345);
    std::uniform_real_distribution<double> unit(0.0, 1.0), signed_unit(-1.0, 1.0);
    std::vector<Vec> points, forces;
    for (int s = 0; s < 50; ++s) {
        points.emplace_back(unit(random), 0.5 * unit(random));
        forces.emplace_back(signed_unit(random), signed_unit(random));
    }
    const PointSampler sampler(model, points);
    dealii::Vector<double> nodal(model.dof_count());
    sampler.distribute(forces, nodal);
    Vec total_points = Vec::Zero(), total_nodes = Vec::Zero();
    for (const Vec& f : forces) {
        total_points += f;
    }
    for (DofIndex i = 0; i < model.dof_count(); ++i) {
        total_nodes[model.dof_component(i)] += nodal(i);
    }
    // Partition of unity: equal to round-off of 50 sums.
    EXPECT_LT((total_points - total_nodes).norm(), 1e-13);

    dealii::Vector<double> u(model.dof_count());
    for (DofIndex i = 0; i < model.dof_count(); ++i) {
        u(i) = signed_unit(random);
    }
    std::vector<Vec> u_points;
    sampler.evaluate(u, u_points);
    double work_points = 0.0;
    for (std::size_t s = 0; s < points.size(); ++s) {
        work_points += forces[s].dot(u_points[s]);
    }
    EXPECT_NEAR(nodal * u, work_points, 1e-12);
}

TEST_P(FemPointSamplerTest, InterpolationReproducesALinearField) {
    const ElasticModel model(settings_from(box_case("linear_elastic", GetParam())));
    dealii::Vector<double> u(model.dof_count());
    for (DofIndex i = 0; i < model.dof_count(); ++i) {
        const dealii::Point<dim>& X = model.support_point(i);
        u(i) = model.dof_component(i) == 0 ? 0.1 + 2.0 * X[0] - X[1] : -0.3 + X[0] + 0.5 * X[1];
    }
    const std::vector<Vec> points{Vec(0.0, 0.0), Vec(0.3337, 0.1234), Vec(1.0, 0.5)};
    const PointSampler sampler(model, points);
    for (std::size_t s = 0; s < points.size(); ++s) {
        const Vec X = points[s];
        const Vec value = sampler.evaluate(u, s);
        EXPECT_NEAR(value[0], 0.1 + 2.0 * X[0] - X[1], 1e-13);
        EXPECT_NEAR(value[1], -0.3 + X[0] + 0.5 * X[1], 1e-13);
    }
}

TEST_P(FemPointSamplerTest, CellTransferOfAUniformDensityIsTheConsistentNodalLoad) {
    // Lattice 0.1 m (coarser than the 0.125 / 2 node spacing of Q2) offset from the mesh: each
    // point's force rho V_s g spread with int N_i over its cell gives exactly int rho g N_i dX,
    // M 1 g: the load of a rigid acceleration g, whatever the mesh.
    const ElasticModel model(settings_from(box_case("linear_elastic", GetParam())));
    const std::vector<BoxSettings> boxes{{Vec(0.0, 0.0), Vec(1.0, 0.5)}};
    const BandPoints band = band_points(boxes, std::nullopt, 0.1, 1.0, Vec(0.013, 0.037), 0.125);
    const PointSampler sampler(model, band.quadrature);
    const Vec g(0.3, -0.2);
    std::vector<Vec> forces;
    for (double volume : band.volumes) {
        forces.push_back(1000.0 * volume * g);
    }
    dealii::Vector<double> nodal(model.dof_count()), ones(model.dof_count()),
        consistent(model.dof_count());
    sampler.distribute(forces, nodal);
    for (DofIndex i = 0; i < model.dof_count(); ++i) {
        ones(i) = g[model.dof_component(i)];
    }
    model.mass_matrix().vmult(consistent, ones);
    nodal -= consistent;
    // Exact quadrature (2 x 2 Gauss per part, parts cut at element lines): round-off only.
    EXPECT_LT(nodal.linfty_norm(), 1e-12 * consistent.linfty_norm());
    // The averaged kinematics of a linear field: its value at the cell's centroid.
    dealii::Vector<double> u(model.dof_count());
    for (DofIndex i = 0; i < model.dof_count(); ++i) {
        const dealii::Point<dim>& X = model.support_point(i);
        u(i) = model.dof_component(i) == 0 ? 2.0 * X[0] - X[1] : X[0] + 0.5 * X[1];
    }
    for (std::size_t s = 0; s < band.centroids.size(); ++s) {
        const Vec c = band.centroids[s];
        const Vec value = sampler.evaluate(u, s);
        EXPECT_NEAR(value[0], 2.0 * c[0] - c[1], 1e-13);
        EXPECT_NEAR(value[1], c[0] + 0.5 * c[1], 1e-13);
    }
}

INSTANTIATE_TEST_SUITE_P(BothDegrees, FemPointSamplerTest, ::testing::Values(1, 2));

TEST(FemMesh, BoxesThatTouchWithoutSharedNodesAreRefused) {
    // Element size 0.125: the second box's x-range 0.3 is not a multiple, its nodes along the
    // common edge y = 0.5 do not match the first box's.
    const std::string text =
        box_case("linear_elastic", 1, "[[solid.body]]\nlower = [0.0, 0.5]\nupper = [0.3, 1.0]\n");
    try {
        ElasticModel model(settings_from(text));
        FAIL() << "expected a ConfigError";
    } catch (const core::ConfigError& error) {
        EXPECT_NE(std::string(error.what()).find("without shared nodes"), std::string::npos)
            << error.what();
    }
    // Matching nodes merge into one body: an L of 8 x 4 + 2 x 4 cells.
    const ElasticModel merged(settings_from(box_case(
        "linear_elastic", 1, "[[solid.body]]\nlower = [0.0, 0.5]\nupper = [0.25, 1.0]\n")));
    EXPECT_EQ(merged.mesh().n_active_cells(), 40u);
    EXPECT_EQ(merged.dof_count(), 2u * (9u * 5u + 3u * 4u));
}

TEST(FemMesh, OverlappingBoxesAreRefused) {
    const std::string text =
        box_case("linear_elastic", 1, "[[solid.body]]\nlower = [0.5, 0.25]\nupper = [1.5, 1.0]\n");
    EXPECT_THROW(ElasticModel model(settings_from(text)), core::ConfigError);
}

} // namespace
} // namespace fsi::fem
