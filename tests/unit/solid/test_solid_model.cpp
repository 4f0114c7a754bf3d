// NOSB-PD correspondence model: patch tests, momentum, objectivity, zero-energy control,
// failure and checkpointing.
#include "fsi/solid/solid_model.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/geometry.hpp"
#include "test_vectors.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

using namespace fsi::solid;
using fsi::core::Index;
using fsi::testing::vec;

namespace {
constexpr double kDx = 0.01;
constexpr double kVolume = kDim == 2 ? kDx * kDx : kDx * kDx * kDx;
// The blocks are plates in the plane; in 3D they are kThickness thick along z.
constexpr double kThickness = 0.05;
// A point load of a 2D test [N/m] is, in 3D, that load on a particle of one layer: times dx [N].
constexpr double kPerLayer = kDim == 2 ? 1.0 : kDx;
// Force scale of a particle under a stress sigma: sigma dx [N/m] in 2D, sigma dx^2 [N] in 3D.
constexpr double kForceArea = kDim == 2 ? kDx : kDx * kDx;
// Side of the blocks whose bulk (beyond 2 horizons from every face) is tested: a 0.2 m cube in
// 3D (8000 particles).
constexpr double kBulkSide = kDim == 2 ? 0.3 : 0.2;

SolidParameters concrete(MaterialModel model = MaterialModel::linear_elastic) {
    SolidParameters p;
    p.density = 2400.0;
    p.youngs_modulus = 22e9;
    p.poisson_ratio = 0.3;
    p.plane = PlaneModel::plane_stress;
    p.model = model;
    p.horizon = 3.015 * kDx;
    p.influence = Influence::gaussian;
    return p;
}

SolidModel block(const SolidParameters& p, double length = 0.2, double depth = 0.1,
                 double thickness = kThickness) {
    std::vector<Vec> x = fsi::core::fill_box(Vec::Zero(), vec(length, depth, thickness), kDx);
    std::vector<double> v(x.size(), kVolume);
    return SolidModel(std::move(x), std::move(v), kDx, p);
}

// Distance of x to the boundary of the box [0, L] x [0, D] (x [0, T] in 3D).
double distance_to_edge(const Vec& x, double length, double depth, double thickness = kThickness) {
    const double in_plane = std::min({x[0], length - x[0], x[1], depth - x[1]});
    return kDim == 2 ? in_plane : std::min({in_plane, x[kDim - 1], thickness - x[kDim - 1]});
}

Mat gradient_sample() {
    Mat A = fsi::testing::mat(2e-4, -1e-4, 3e-4, 1e-4, -2e-4);
    if constexpr (kDim == 3) {
        A(0, 2) = 1.5e-4;
        A(2, 0) = -0.5e-4;
        A(1, 2) = 2.5e-4;
    }
    return A;
}

// A rotation by `angle`: about z in 2D, about the axis (1, 2, 3) in 3D.
Mat rotation(double angle) {
    Mat R;
    if constexpr (kDim == 2) {
        R << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
    } else {
        const Eigen::Matrix3d r3 =
            Eigen::AngleAxisd(angle, Eigen::Vector3d(1.0, 2.0, 3.0).normalized())
                .toRotationMatrix();
        R = r3.topLeftCorner<kDim, kDim>();
    }
    return R;
}
} // namespace

TEST(SolidKinematics, LinearFieldGivesExactDeformationGradient) {
    SolidModel model = block(concrete());
    const Mat A = gradient_sample();
    std::vector<Vec> u(model.size());
    for (Index i = 0; i < model.size(); ++i) {
        u[i] = A * model.reference_positions()[i] + vec(1e-3, -2e-3, 0.5e-3);
    }
    model.set_displacements(u);
    model.update_internal_forces();
    // Every particle, boundary ones included: K and F use the same bonds. Round-off of sums
    // of ~30 (~120) terms of size 1.
    constexpr double kRoundOff = 1e-12;
    for (Index i = 0; i < model.size(); ++i) {
        EXPECT_LT((model.deformation_gradients()[i] - (Mat::Identity() + A)).norm(), kRoundOff)
            << "particle " << i;
    }
}

TEST(SolidModel, LinearFieldGivesZeroInteriorForce) {
    for (double stabilisation : {0.0, 1.0}) {
        SolidParameters p = concrete();
        p.stabilisation = stabilisation;
        SolidModel model = block(p, kBulkSide, kBulkSide, kBulkSide);
        const Mat A = gradient_sample();
        std::vector<Vec> u(model.size());
        for (Index i = 0; i < model.size(); ++i) {
            u[i] = A * model.reference_positions()[i];
        }
        model.set_displacements(u);
        model.update_internal_forces();
        // Scale of one bond's force contribution: stress * V * (sum omega V xi) / K ~ sigma dx
        // (sigma dx^2 in 3D).
        const double sigma = model.cauchy_stresses()[0].norm();
        const double scale = sigma * kForceArea;
        double max_boundary = 0.0;
        int interior = 0;
        for (Index i = 0; i < model.size(); ++i) {
            const double d =
                distance_to_edge(model.reference_positions()[i], kBulkSide, kBulkSide, kBulkSide);
            const double f = model.internal_forces()[i].norm();
            if (d > 2.0 * p.horizon) {
                ++interior;
                EXPECT_LT(f, 1e-10 * scale) << "interior particle " << i;
            } else {
                max_boundary = std::max(max_boundary, f);
            }
        }
        EXPECT_GT(interior, 0);
        // The boundary particles carry the surface traction: not zero (the test can fail).
        EXPECT_GT(max_boundary, 0.1 * scale);
    }
}

TEST(SolidModel, PairForcesConserveLinearMomentum) {
    SolidParameters p = concrete(MaterialModel::saint_venant_kirchhoff);
    p.stabilisation = 0.5;
    SolidModel model = block(p);
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> noise(-1e-4, 1e-4);
    std::vector<Vec> u(model.size());
    for (Vec& ui : u) {
        ui = fsi::testing::vec_from([&](int) { return noise(rng); });
    }
    model.set_displacements(u);
    model.update_internal_forces();
    Vec total = Vec::Zero();
    double magnitude = 0.0;
    for (const Vec& f : model.internal_forces()) {
        total += f;
        magnitude += f.norm();
    }
    ASSERT_GT(magnitude, 0.0);
    // Pairwise antisymmetric terms cancel to the round-off of the sum (n ~ 200 (1000) terms).
    EXPECT_LT(total.norm(), 1e-12 * magnitude);
}

TEST(SolidModel, RigidRotationGivesZeroStressWithSaintVenantKirchhoff) {
    SolidParameters p = concrete(MaterialModel::saint_venant_kirchhoff);
    p.stabilisation = 1.0;
    SolidModel model = block(p);
    const double angle = 0.6; // 34 degrees: far outside the small-strain range
    const Mat R = rotation(angle);
    std::vector<Vec> u(model.size());
    for (Index i = 0; i < model.size(); ++i) {
        const Vec& X = model.reference_positions()[i];
        u[i] = R * X - X + vec(0.3, 0.1, -0.2);
    }
    model.set_displacements(u);
    model.update_internal_forces();
    const double E = p.youngs_modulus;
    for (Index i = 0; i < model.size(); ++i) {
        // F = R to round-off, so stresses are round-off of E * 1e-15.
        EXPECT_LT(model.cauchy_stresses()[i].norm(), 1e-11 * E) << i;
        EXPECT_LT(model.internal_forces()[i].norm(), 1e-11 * E * kDx) << i;
    }
    EXPECT_LT(model.energies().strain, 1e-20 * E);
}

namespace {
// Cantilever block, clamped over its first three columns, a point load on the top corner at
// the free end, no damping: the concentrated load excites the zero-energy modes of the
// correspondence model. Returns the hourglass indicator after `steps` steps.
double hourglass_after_point_load(double stabilisation, int steps) {
    SolidParameters p = concrete();
    p.influence = Influence::constant;
    p.stabilisation = stabilisation;
    std::vector<Vec> x = fsi::core::fill_box(Vec::Zero(), vec(0.3, 0.1, kThickness), kDx);
    std::vector<double> v(x.size(), kVolume);
    SolidModel model(x, v, kDx, p);
    const std::vector<Index> clamp =
        fsi::core::select_in_box(x, Vec::Constant(-1.0), vec(0.03, 1.0, 1.0));
    model.add_velocity_region(clamp, Vec::Zero(), 0.0);
    Index tip = 0;
    for (Index i = 0; i < model.size(); ++i) {
        if ((x[i] - vec(0.295, 0.095, 0.005)).norm() < 1e-9) {
            tip = i;
        }
    }
    const std::vector<Index> loaded{tip};
    const std::vector<Vec> force{vec(0.0, -2e5 * kPerLayer)};
    model.add_load(loaded, force, 0.0);
    const double dt = 0.5 * model.stable_time_step();
    for (int s = 0; s < steps; ++s) {
        model.step(dt);
    }
    return model.hourglass_indicator();
}
} // namespace

TEST(SolidModel, ZeroEnergyModeGrowsWithoutControlAndStaysSmallWithIt) {
    const int steps = 1500; // ~ 2 periods of the block's first bending mode
    const double without = hourglass_after_point_load(0.0, steps);
    const double with = hourglass_after_point_load(1.0, steps);
    std::cout << "hourglass indicator: control off " << without << ", on " << with << "\n";
    // A smooth field has |Y - F xi| of second order (~ xi / L relative); a zero-energy mode
    // makes it comparable to the bond deformation itself.
    EXPECT_GT(without, 0.5);
    EXPECT_LT(with, 0.25);
    EXPECT_GT(without, 3.0 * with);
}

TEST(SolidModel, OverstretchedBondsBreakSymmetricallyAndIsolatedPointIsReleased) {
    SolidParameters p = concrete();
    p.critical_stretch = 1e-3;
    p.stabilisation = 0.5;
    SolidModel model = block(p, 0.1, 0.1);
    // Pull one interior particle far out: every bond of it exceeds s0.
    const Index moved = model.size() / 2 + 5;
    std::vector<Vec> u(model.size(), Vec::Zero());
    u[moved] = vec(0.05, 0.05, 0.05);
    model.set_displacements(u);
    model.update_internal_forces();
    const BondFamily& bonds = model.bonds();
    for (std::size_t b = 0; b < bonds.bond_count(); ++b) {
        EXPECT_EQ(bonds.intact[b], bonds.intact[bonds.mirror[b]]) << "bond " << b;
    }
    EXPECT_EQ(model.released_count(), 1);
    EXPECT_EQ(model.released()[moved], 1);
    std::vector<double> phi(model.size());
    model.damage(phi);
    EXPECT_DOUBLE_EQ(phi[moved], 1.0);
    EXPECT_GT(phi[moved + 1], 0.0);
    EXPECT_LT(phi[moved + 1], 0.2);
    EXPECT_EQ(model.broken_bond_count(),
              static_cast<std::size_t>(bonds.end(moved) - bonds.begin(moved)));
    // The released point moves on, stress-free and finite.
    for (int s = 0; s < 10; ++s) {
        model.step(0.5 * model.stable_time_step());
    }
    EXPECT_TRUE(model.cauchy_stresses()[moved].isZero());
    for (Index i = 0; i < model.size(); ++i) {
        ASSERT_TRUE(model.positions()[i].allFinite());
        ASSERT_TRUE(model.cauchy_stresses()[i].allFinite());
    }
}

TEST(SolidModel, NotchBreaksOnlyBondsCrossingIt) {
    if constexpr (kDim != 2) {
        GTEST_SKIP() << "pre-notches are segments, implemented for 2D builds only";
    }
    SolidModel model = block(concrete(), 0.1, 0.1);
    const std::size_t broken = model.add_notch(vec(-0.01, 0.05), vec(0.032, 0.05));
    EXPECT_GT(broken, 0u);
    const BondFamily& bonds = model.bonds();
    const auto X = model.reference_positions();
    for (Index i = 0; i < model.size(); ++i) {
        for (Index b = bonds.begin(i); b < bonds.end(i); ++b) {
            const Vec& a = X[i];
            const Vec c = X[bonds.neighbour[b]];
            const bool crosses = (a[1] - 0.05) * (c[1] - 0.05) < 0.0 &&

                                 // x at which the bond crosses y = 0.05
                                 a[0] + (c[0] - a[0]) * (0.05 - a[1]) / (c[1] - a[1]) <= 0.032;
            EXPECT_EQ(bonds.intact[b] == 0, crosses) << i << " -> " << bonds.neighbour[b];
        }
    }
}

TEST(SolidModel, CheckpointRestoreRepeatsStepsBitForBit) {
    SolidParameters p = concrete(MaterialModel::saint_venant_kirchhoff);
    p.stabilisation = 0.3;
    p.damping = 100.0;
    SolidModel model = block(p);
    const std::vector<Index> loaded{5, 6, 7};
    const std::vector<Vec> forces(3, kPerLayer * vec(1e4, -3e4, 2e4));
    model.add_load(loaded, forces, 1e-4);
    const double dt = 0.5 * model.stable_time_step();
    for (int s = 0; s < 20; ++s) {
        model.step(dt);
    }
    const SolidModel::State saved = model.checkpoint();
    for (int s = 0; s < 20; ++s) {
        model.step(dt);
    }
    const std::vector<Vec> first(model.displacements().begin(), model.displacements().end());
    model.restore(saved);
    for (int s = 0; s < 20; ++s) {
        model.step(dt);
    }
    for (Index i = 0; i < model.size(); ++i) {
        ASSERT_EQ(first[i], model.displacements()[i]) << i;
    }
}

TEST(SolidModel, UnstableStepIsUndoneBeforeItsErrorIsThrown) {
    // Steps far above the stability limit blow up within a few hundred steps; the step that
    // detects it must leave the model in the state it started from (the last good state).
    SolidParameters p = concrete();
    SolidModel model = block(p);
    const std::vector<Index> loaded{5, 6, 7};
    const std::vector<Vec> forces(3, kPerLayer * vec(1e4, -3e4, 2e4));
    model.add_load(loaded, forces, 0.0);
    const double dt = 3.0 * model.stable_time_step();
    SolidModel::State before;
    bool thrown = false;
    for (int s = 0; s < 2000 && !thrown; ++s) {
        model.checkpoint(before);
        try {
            model.step(dt);
        } catch (const fsi::core::SimulationError& e) {
            thrown = true;
            EXPECT_NE(std::string(e.what()).find("last good step"), std::string::npos) << e.what();
        }
    }
    ASSERT_TRUE(thrown) << "a step 3x the stability limit did not blow up";
    EXPECT_EQ(model.time(), before.time);
    for (Index i = 0; i < model.size(); ++i) {
        ASSERT_EQ(model.displacements()[i], before.displacement[i]) << i;
        ASSERT_TRUE(model.displacements()[i].allFinite()) << i;
    }
}

TEST(SolidModel, UndampedRunConservesEnergy) {
    SolidParameters p = concrete(MaterialModel::saint_venant_kirchhoff);
    p.stabilisation = 0.5;
    SolidModel model = block(p);
    std::vector<Vec> v(model.size());
    for (Index i = 0; i < model.size(); ++i) {
        const Vec& X = model.reference_positions()[i];
        v[i] = vec(0.0, 0.5 * std::sin(3.14159 * X[0] / 0.2)); // bending-like velocity field
    }
    model.set_initial_velocities(v);
    const double e0 = model.energies().kinetic;
    const double dt = 0.5 * model.stable_time_step();
    double worst = 0.0;
    double max_strain = 0.0;
    for (int s = 0; s < 1000; ++s) {
        model.step(dt);
        if (s % 25 == 0) {
            const SolidEnergies e = model.energies();
            worst = std::max(worst, std::abs(e.kinetic + e.strain - e0) / e0);
            max_strain = std::max(max_strain, e.strain);
        }
    }
    EXPECT_GT(max_strain, 0.1 * e0); // energy really moved into strain and back
    // Velocity Verlet with dt = dt_crit / 2: energy error O(dt^2), well under 1 %.
    EXPECT_LT(worst, 1e-2);
}

TEST(SolidModel, RejectsHorizonNotLargerThanSpacing) {
    SolidParameters p = concrete();
    p.horizon = 0.5 * kDx;
    EXPECT_THROW(block(p), fsi::core::ConfigError);
}

TEST(SolidModel, DruckerPragerStressStaysOnYieldSurfaceUnderLargeShear) {
    SolidParameters p = concrete(MaterialModel::drucker_prager);
    p.plane = PlaneModel::plane_strain;
    p.cohesion = 2e6;
    p.friction_angle = 30.0 * 3.14159265358979 / 180.0;
    p.dilatancy_angle = 0.0;
    SolidModel model = block(p, kBulkSide, kBulkSide, kBulkSide);
    const DruckerPragerParameters dp =
        drucker_prager_parameters(p.cohesion, p.friction_angle, p.dilatancy_angle);
    std::vector<Vec> u(model.size());
    for (Index i = 0; i < model.size(); ++i) {
        const Vec& X = model.reference_positions()[i];
        u[i] = vec(1e-3 * X[1], 0.0); // simple shear gamma = 1e-3: far beyond yield
    }
    model.set_displacements(u);
    model.update_internal_forces();
    const ElasticConstants c = model.elastic();
    for (Index i = 0; i < model.size(); ++i) {
        const Mat& s = model.cauchy_stresses()[i];
        // Elastic shear stress would be mu * gamma ~ 8.5 MPa; the cap is ~ k = 1.7 MPa.
        EXPECT_LT(std::abs(s(0, 1)), 0.5 * c.mu * 1e-3) << i;
        Mat3 s3 = Mat3::Zero();
        s3.topLeftCorner<kDim, kDim>() = s;
        if constexpr (kDim == 2) {
            s3(2, 2) = c.lambda * s.trace() / (2.0 * (c.lambda + c.mu)); // eps_zz^e = 0
        }
        EXPECT_LT(drucker_prager_yield(s3, dp), 1e-6 * dp.k + 0.05 * dp.k) << i;
    }
}

TEST(SolidModel, PrescribedDisplacementFollowsItsRampExactly) {
    SolidModel model = block(concrete());
    const std::vector<Index> held{0, 1, 2};
    const std::vector<Vec> target(3, vec(1e-4, -2e-4, 3e-4));
    const double ramp = 1e-4;
    model.add_displacement_region(held, target, ramp);
    const double dt = 0.5 * model.stable_time_step();
    for (int s = 0; s < 30; ++s) {
        model.step(dt);
    }
    const double r = std::min(model.time() / ramp, 1.0);
    for (Index i : held) {
        EXPECT_LT((model.displacements()[i] - r * target[0]).norm(), 1e-15);
    }
}

TEST(SolidModel, MirrorClampKeepsAntisymmetricPartners) {
    SolidModel model = block(concrete(), 0.2, 0.1);
    const auto X = model.reference_positions();
    // Mirror the first two columns (x < 0.02) across the plane x = 0.02.
    std::vector<Index> clamped, partners;
    for (Index i = 0; i < model.size(); ++i) {
        if (X[i][0] < 0.02) {
            Vec image = X[i];
            image[0] = 0.04 - X[i][0];
            for (Index j = 0; j < model.size(); ++j) {
                if ((X[j] - image).norm() < 1e-9) {
                    clamped.push_back(i);
                    partners.push_back(j);
                }
            }
        }
    }
    ASSERT_EQ(clamped.size(), kDim == 2 ? 20u : 100u); // 2 columns x 10 rows (x 5 layers)
    model.add_mirror_region(clamped, partners);
    const std::vector<Index> loaded{model.size() - 1};
    const std::vector<Vec> force{vec(0.0, -1e5 * kPerLayer)};
    model.add_load(loaded, force, 0.0);
    for (int s = 0; s < 50; ++s) {
        model.step(0.5 * model.stable_time_step());
    }
    for (std::size_t k = 0; k < clamped.size(); ++k) {
        EXPECT_EQ(model.displacements()[clamped[k]], Vec(-model.displacements()[partners[k]]));
    }
    EXPECT_GT(model.displacements()[partners[0]].norm(), 0.0);
}

TEST(SolidKinematics, SecondOrderFitGivesExactGradientOfQuadraticField) {
    SolidParameters p = concrete();
    p.kinematics = Kinematics::second_order;
    SolidModel model = block(p);
    // u = (a x^2 + b x y, c y^2 + d x y): grad u = [[2 a x + b y, b x], [d y, 2 c y + d x]];
    // in 3D also u_z = e y z: (grad u)_zy = e z, (grad u)_zz = e y.
    const double a = 1e-3, b = -2e-3, c = 5e-4, d = 1.5e-3, e = -1e-3;
    std::vector<Vec> u(model.size());
    for (Index i = 0; i < model.size(); ++i) {
        const Vec& X = model.reference_positions()[i];
        u[i] = vec(a * X[0] * X[0] + b * X[0] * X[1], c * X[1] * X[1] + d * X[0] * X[1],
                   e * X[1] * X[kDim - 1]);
    }
    model.set_displacements(u);
    model.update_internal_forces();
    for (Index i = 0; i < model.size(); ++i) {
        const Vec& X = model.reference_positions()[i];
        Mat expected = Mat::Identity();
        expected(0, 0) += 2 * a * X[0] + b * X[1];
        expected(0, 1) += b * X[0];
        expected(1, 0) += d * X[1];
        expected(1, 1) += 2 * c * X[1] + d * X[0];
        if constexpr (kDim == 3) {
            expected(2, 1) += e * X[2];
            expected(2, 2) += e * X[1];
        }
        // Round-off of the 5x5 (9x9) fit (condition ~1e3) on gradients of size 1e-3.
        EXPECT_LT((model.deformation_gradients()[i] - expected).norm(), 1e-12) << i;
    }
    // The first-order fit is off by O(delta * |H|) near the surfaces: the test can fail.
    SolidModel first = block(concrete());
    first.set_displacements(u);
    first.update_internal_forces();
    double worst = 0.0;
    for (Index i = 0; i < first.size(); ++i) {
        worst = std::max(
            worst, (first.deformation_gradients()[i] - model.deformation_gradients()[i]).norm());
    }
    EXPECT_GT(worst, 1e-5);
}

TEST(SolidModel, SecondOrderPairForcesConserveMomentumAndVanishForLinearFields) {
    SolidParameters p = concrete();
    p.kinematics = Kinematics::second_order;
    p.stabilisation = 1.0;
    SolidModel model = block(p, kBulkSide, kBulkSide, kBulkSide);
    const Mat A = gradient_sample();
    std::vector<Vec> u(model.size());
    for (Index i = 0; i < model.size(); ++i) {
        u[i] = A * model.reference_positions()[i];
    }
    model.set_displacements(u);
    model.update_internal_forces();
    const double scale = model.cauchy_stresses()[0].norm() * kForceArea;
    Vec total = Vec::Zero();
    double magnitude = 0.0;
    for (Index i = 0; i < model.size(); ++i) {
        const Vec& f = model.internal_forces()[i];
        total += f;
        magnitude += f.norm();
        if (distance_to_edge(model.reference_positions()[i], kBulkSide, kBulkSide, kBulkSide) >
            2.0 * p.horizon) {
            EXPECT_LT(f.norm(), 1e-9 * scale) << i;
        }
    }
    EXPECT_LT(total.norm(), 1e-12 * magnitude);
}

namespace {
// Block whose outer layer, two horizons thick, carries the linear field u = A X (prescribed
// displacement, no ramp); the interior starts at rest from u = 0. The static solution is
// u = A X everywhere: a linear field gives zero internal force on every particle whose
// neighbours all have complete families, i.e. farther than 2 delta from the free surface.
SolidModel patch_block(const SolidParameters& p, const Mat& A) {
    constexpr double kSide = kBulkSide;
    SolidModel model = block(p, kSide, kSide, kSide);
    const auto X = model.reference_positions();
    std::vector<Index> edge;
    std::vector<Vec> target;
    for (Index i = 0; i < model.size(); ++i) {
        if (distance_to_edge(X[i], kSide, kSide, kSide) < 2.0 * p.horizon) {
            edge.push_back(i);
            target.push_back(A * X[i]);
        }
    }
    model.add_displacement_region(edge, target, 0.0);
    return model;
}

double patch_error(const SolidModel& model, const Mat& A) {
    double error = 0.0;
    double scale = 0.0;
    for (Index i = 0; i < model.size(); ++i) {
        const Vec exact = A * model.reference_positions()[i];
        error = std::max(error, (model.displacements()[i] - exact).norm());
        scale = std::max(scale, exact.norm());
    }
    return error / scale;
}
} // namespace

TEST(SolidRelaxation, AdaptiveDynamicRelaxationConvergesToStaticLinearField) {
    const Mat A = gradient_sample();
    SolidParameters p = concrete();
    p.stabilisation = 1.0;
    p.damping_type = DampingType::adaptive_dynamic_relaxation;
    SolidModel model = patch_block(p, A);
    EXPECT_DOUBLE_EQ(model.stable_time_step(), 1.0 / p.time_step_safety); // pseudo time
    // Tolerance of the stop criterion, and the resulting field error it implies (the
    // residual is a force, the error a displacement: a few orders of conditioning apart).
    constexpr double kTolerance = 1e-8;
    constexpr double kFieldError = 1e-5;
    int iterations = 0;
    while (iterations < 20000) {
        model.step(1.0);
        ++iterations;
        if (model.relative_residual() < kTolerance) {
            break;
        }
    }
    std::cout << "ADR: " << iterations << " iterations to relative residual "
              << model.relative_residual() << ", field error " << patch_error(model, A)
              << ", last c = " << model.damping_coefficient() << "\n";
    EXPECT_LT(model.relative_residual(), kTolerance);
    EXPECT_LT(patch_error(model, A), kFieldError);
    // The adaptive coefficient is positive and below the cap 1.9 / dt.
    EXPECT_GT(model.damping_coefficient(), 0.0);
    EXPECT_LT(model.damping_coefficient(), 1.9);
}

TEST(SolidRelaxation, UndampedRunDoesNotConvergeWhereRelaxationDoes) {
    // The same problem without any damping oscillates about the static state: its residual
    // stays large after as many steps as the relaxation needed (so the test above is not
    // trivially satisfied by the initial state or by the plain integrator).
    const Mat A = gradient_sample();
    SolidParameters p = concrete();
    SolidModel model = patch_block(p, A);
    const double dt = 0.8 * model.stable_time_step();
    for (int s = 0; s < 1000; ++s) { // ~4x the relaxation's iteration count
        model.step(dt);
    }
    EXPECT_GT(model.relative_residual(), 1e-3);
}

TEST(SolidModel, RollerPrescribesOnlyItsComponent) {
    SolidModel model = block(concrete());
    const auto X = model.reference_positions();
    std::vector<Index> bottom;
    for (Index i = 0; i < model.size(); ++i) {
        if (X[i][1] < kDx) {
            bottom.push_back(i);
        }
    }
    // Rollers on the bottom row: v_y = -0.01 m/s prescribed, the x entry (0.3 m/s) ignored.
    model.add_velocity_region(bottom, vec(0.3, -0.01), 0.0, {false, true});
    // A force along x on one roller moves it along x, which a full clamp would forbid.
    const std::vector<Index> pushed{bottom.front()};
    const std::vector<Vec> force{vec(1e4 * kPerLayer, 0.0)};
    model.add_load(pushed, force, 0.0);
    const double dt = 0.5 * model.stable_time_step();
    for (int s = 0; s < 40; ++s) {
        model.step(dt);
    }
    for (Index i : bottom) {
        EXPECT_DOUBLE_EQ(model.velocities()[i][1], -0.01);
        EXPECT_NEAR(model.displacements()[i][1], -0.01 * model.time(), 1e-15);
        // x is free: nowhere near the ignored 0.3 m/s drift.
        EXPECT_GT(std::abs(model.displacements()[i][0] - 0.3 * model.time()),
                  0.5 * 0.3 * model.time())
            << i;
    }
    EXPECT_GT(model.displacements()[bottom.front()][0], 0.0);
}
