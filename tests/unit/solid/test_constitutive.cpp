// Constitutive laws of the NOSB-PD solid: analytic values and identities.
#include "fsi/solid/constitutive.hpp"

#include "fsi/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace fsi::solid;

namespace {
// Relative tolerance for closed-form comparisons in double precision (a few ulps of 1e10 Pa).
constexpr double kRoundOff = 1e-12;
// Central finite differences of the energy, step 1e-6: truncation error ~1e-12 relative,
// cancellation ~1e-10 relative.
constexpr double kFiniteDifference = 1e-6;

Mat rotation(double angle) {
    Mat R = Mat::Identity();
    R(0, 0) = std::cos(angle);
    R(0, 1) = -std::sin(angle);
    R(1, 0) = std::sin(angle);
    R(1, 1) = std::cos(angle);
    return R;
}

Mat sample_gradient() {
    Mat F = Mat::Identity();
    F(0, 0) = 1.003;
    F(0, 1) = 0.002;
    F(1, 0) = -0.001;
    F(1, 1) = 0.998;
    return F;
}
} // namespace

TEST(SolidElasticConstants, PlaneStressUsesReducedLambda) {
    const double E = 22e9, nu = 0.3;
    const ElasticConstants strain = elastic_constants(E, nu, PlaneModel::plane_strain);
    const ElasticConstants stress = elastic_constants(E, nu, PlaneModel::plane_stress);
    EXPECT_NEAR(strain.mu, E / 2.6, kRoundOff * E);
    EXPECT_NEAR(strain.lambda, E * nu / (1.3 * 0.4), kRoundOff * E);
    EXPECT_NEAR(stress.mu, strain.mu, kRoundOff * E);
    // lambda* = E nu / (1 - nu^2): sigma_xx / eps_xx under uniaxial stress is then E.
    EXPECT_NEAR(stress.lambda, E * nu / (1.0 - nu * nu), kRoundOff * E);
    Mat F = Mat::Identity();
    const double eps = 1e-4;
    F(0, 0) += eps;
    F(1, 1) -= nu * eps; // plane-stress Poisson contraction
    const Mat sigma = linear_elastic_stress(F, stress);
    EXPECT_NEAR(sigma(0, 0), E * eps, 1e-9 * E * eps);
    EXPECT_NEAR(sigma(1, 1), 0.0, 1e-9 * E * eps);
}

TEST(SolidElasticConstants, RejectsImpossiblePoissonRatio) {
    EXPECT_THROW(elastic_constants(1e9, 0.5, PlaneModel::plane_strain), fsi::core::ConfigError);
    EXPECT_THROW(elastic_constants(-1e9, 0.3, PlaneModel::plane_strain), fsi::core::ConfigError);
}

TEST(SolidLinearElastic, StressIsDerivativeOfEnergy) {
    const ElasticConstants c = elastic_constants(22e9, 0.3, PlaneModel::plane_strain);
    const Mat F = sample_gradient();
    const Mat P = linear_elastic_stress(F, c);
    for (int a = 0; a < kDim; ++a) {
        for (int b = 0; b < kDim; ++b) {
            Mat Fp = F, Fm = F;
            Fp(a, b) += kFiniteDifference;
            Fm(a, b) -= kFiniteDifference;
            const double dW = (linear_elastic_energy(Fp, c) - linear_elastic_energy(Fm, c)) /
                              (2.0 * kFiniteDifference);
            EXPECT_NEAR(dW, P(a, b), 1e-6 * P.norm()) << a << b;
        }
    }
}

TEST(SolidSaintVenantKirchhoff, RigidRotationGivesZeroStress) {
    const ElasticConstants c = elastic_constants(22e9, 0.3, PlaneModel::plane_stress);
    for (double angle : {0.1, 1.0, 2.5}) {
        const Mat R = rotation(angle);
        EXPECT_LT(saint_venant_kirchhoff_piola(R, c).norm(), kRoundOff * c.mu);
        EXPECT_LT(saint_venant_kirchhoff_energy(R, c), kRoundOff * c.mu);
        // while the small-strain law is not objective:
        EXPECT_GT(linear_elastic_stress(R, c).norm(), 1e-3 * c.mu);
    }
}

TEST(SolidSaintVenantKirchhoff, PiolaIsDerivativeOfEnergy) {
    const ElasticConstants c = elastic_constants(1e6, 0.3, PlaneModel::plane_strain);
    Mat F = sample_gradient();
    F(0, 1) = 0.3; // large shear
    const Mat P = saint_venant_kirchhoff_piola(F, c);
    for (int a = 0; a < kDim; ++a) {
        for (int b = 0; b < kDim; ++b) {
            Mat Fp = F, Fm = F;
            Fp(a, b) += kFiniteDifference;
            Fm(a, b) -= kFiniteDifference;
            const double dW =
                (saint_venant_kirchhoff_energy(Fp, c) - saint_venant_kirchhoff_energy(Fm, c)) /
                (2.0 * kFiniteDifference);
            EXPECT_NEAR(dW, P(a, b), 1e-6 * P.norm()) << a << b;
        }
    }
}

TEST(SolidSaintVenantKirchhoff, SmallStrainLimitMatchesLinear) {
    const ElasticConstants c = elastic_constants(22e9, 0.3, PlaneModel::plane_strain);
    Mat F = Mat::Identity();
    F(0, 0) += 1e-6;
    F(0, 1) += 2e-6;
    const Mat linear = linear_elastic_stress(F, c);
    // Difference is second order in the strain: ~1e-6 relative.
    EXPECT_LT((saint_venant_kirchhoff_piola(F, c) - linear).norm(), 1e-5 * linear.norm());
}

TEST(SolidCauchy, RoundTripOfPiolaRelation) {
    const Mat F = sample_gradient();
    Mat sigma;
    sigma << 3.0, 1.0, 1.0, -2.0;
    const Mat P = F.determinant() * sigma * F.inverse().transpose(); // (2-35)
    EXPECT_LT((cauchy_from_piola(P, F) - sigma).norm(), kRoundOff * sigma.norm());
}

TEST(SolidDruckerPrager, ElasticInsideYieldSurface) {
    const ElasticConstants c = elastic_constants(22e9, 0.2, PlaneModel::plane_strain);
    const DruckerPragerParameters dp =
        drucker_prager_parameters(3e6, 30.0 * std::numbers::pi / 180.0, 0.0);
    Mat F = Mat::Identity();
    F(0, 0) -= 1e-5; // 0.2 MPa-ish compression, far below yield
    const PlasticUpdate u = drucker_prager_update(F, Mat3::Zero(), c, dp);
    EXPECT_FALSE(u.yielded);
    EXPECT_LT((u.stress - linear_elastic_stress(F, c)).norm(), kRoundOff * u.stress.norm());
}

TEST(SolidDruckerPrager, ReturnLandsOnYieldSurface) {
    const ElasticConstants c = elastic_constants(22e9, 0.2, PlaneModel::plane_strain);
    const DruckerPragerParameters dp = drucker_prager_parameters(
        3e6, 30.0 * std::numbers::pi / 180.0, 10.0 * std::numbers::pi / 180.0);
    Mat F = Mat::Identity();
    F(0, 1) = 2e-3; // strong shear
    F(1, 0) = 2e-3;
    F(0, 0) -= 5e-4;
    const PlasticUpdate u = drucker_prager_update(F, Mat3::Zero(), c, dp);
    ASSERT_TRUE(u.yielded);
    Mat3 sigma = Mat3::Zero();
    sigma.topLeftCorner<kDim, kDim>() = u.stress;
    const Mat3 eps_e = [&] {
        Mat3 e = Mat3::Zero();
        e.topLeftCorner<kDim, kDim>() = 0.5 * (F + F.transpose()) - Mat::Identity();
        return Mat3(e - u.plastic_strain);
    }();
    sigma(2, 2) = c.lambda * eps_e.trace() + 2.0 * c.mu * eps_e(2, 2);
    // On the surface to round-off of stresses ~1e8 Pa.
    EXPECT_NEAR(drucker_prager_yield(sigma, dp), 0.0, 1e-6 * dp.k);
    EXPECT_GT(u.equivalent_plastic_increment, 0.0);
    // Non-associated flow: volumetric plastic strain = 3 beta dgamma.
    EXPECT_NEAR(u.plastic_strain.trace(), 3.0 * dp.beta * u.equivalent_plastic_increment, 1e-12);
}

TEST(SolidDruckerPrager, ApexReturnUnderTriaxialTension) {
    const ElasticConstants c = elastic_constants(22e9, 0.2, PlaneModel::plane_strain);
    const DruckerPragerParameters dp = drucker_prager_parameters(
        1e6, 30.0 * std::numbers::pi / 180.0, 30.0 * std::numbers::pi / 180.0);
    const Mat F = Mat::Identity() * (1.0 + 1e-3); // biaxial tension well beyond the apex
    const PlasticUpdate u = drucker_prager_update(F, Mat3::Zero(), c, dp);
    ASSERT_TRUE(u.yielded);
    // Hydrostatic stress at the apex: sigma = k / (3 alpha) I.
    EXPECT_NEAR(u.stress(0, 0), dp.k / (3.0 * dp.alpha), 1e-9 * dp.k);
    EXPECT_NEAR(u.stress(0, 1), 0.0, 1e-9 * dp.k);
}

TEST(SolidDruckerPrager, RejectsDilatancyAboveFriction) {
    EXPECT_THROW(drucker_prager_parameters(1e6, 0.2, 0.3), fsi::core::ConfigError);
}
