// Constitutive laws of the NOSB-PD solid: analytic values and identities.
#include "fsi/solid/constitutive.hpp"

#include "fsi/core/error.hpp"
#include "test_vectors.hpp"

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
    if constexpr (kDim == 3) {
        // A 3D build ignores `plane`: the 3D constants, under uniaxial stress sigma_xx / eps_xx
        // = E with the Poisson contraction along y and z.
        EXPECT_EQ(stress.lambda, strain.lambda);
        Mat F = Mat::Identity();
        const double eps = 1e-4;
        F(0, 0) += eps;
        F(1, 1) -= nu * eps;
        F(2, 2) -= nu * eps;
        const Mat sigma = linear_elastic_stress(F, stress);
        EXPECT_NEAR(sigma(0, 0), E * eps, 1e-9 * E * eps);
        EXPECT_NEAR(sigma(1, 1), 0.0, 1e-9 * E * eps);
        EXPECT_NEAR(sigma(2, 2), 0.0, 1e-9 * E * eps);
        return;
    }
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
    const Mat sigma = fsi::testing::mat(3.0, 1.0, 1.0, -2.0, 0.5);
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
    if constexpr (kDim == 2) { // the out-of-plane stress of plane strain (3D: in u.stress)
        sigma(2, 2) = c.lambda * eps_e.trace() + 2.0 * c.mu * eps_e(2, 2);
    }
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

namespace {
// Material-point driver of plane-strain compression with a free lateral side: eps_yy is
// decreased in steps, eps_xx found at each step so that sigma_xx = 0 (secant iterations),
// eps_zz = 0 (plane strain). Returns q = -sigma_yy at the end.
double unconfined_plane_strain_strength(const ElasticConstants& c,
                                        const DruckerPragerParameters& dp, double final_strain,
                                        int increments) {
    Mat3 plastic = Mat3::Zero();
    double exx = 0.0;
    double q = 0.0;
    for (int n = 1; n <= increments; ++n) {
        const double eyy = -final_strain * n / increments;
        auto sxx = [&](double e) {
            Mat F = Mat::Identity();
            F(0, 0) += e;
            F(1, 1) += eyy;
            return drucker_prager_update(F, plastic, c, dp);
        };
        double a = exx, b = exx + 1e-6;
        double fa = sxx(a).stress(0, 0), fb = sxx(b).stress(0, 0);
        for (int it = 0; it < 60 && std::abs(fb) > 1e-9 * dp.k && fb != fa; ++it) {
            const double next = b - fb * (b - a) / (fb - fa);
            a = b;
            fa = fb;
            b = next;
            fb = sxx(b).stress(0, 0);
        }
        exx = b;
        const PlasticUpdate u = sxx(exx);
        plastic = u.plastic_strain;
        q = -u.stress(1, 1);
    }
    return q;
}
} // namespace

TEST(SolidDruckerPrager, AssociatedPlaneStrainStrengthIsMohrCoulomb) {
    // With the plane-strain match and psi = phi, the unconfined plane-strain limit is the
    // Mohr-Coulomb strength 2 c cos(phi) / (1 - sin(phi)) (a consistency check of the
    // return mapping, the flow rule and the parameter match together).
    const double phi = 30.0 * std::numbers::pi / 180.0;
    const double cohesion = 20e3;
    const ElasticConstants c = elastic_constants(50e6, 0.3, PlaneModel::plane_strain);
    const DruckerPragerParameters dp = drucker_prager_parameters(cohesion, phi, phi);
    const double q = unconfined_plane_strain_strength(c, dp, 0.01, 200);
    const double mohr_coulomb = 2.0 * cohesion * std::cos(phi) / (1.0 - std::sin(phi));
    // Secant iterations to 1e-9 k, then the plateau is exact up to round-off.
    EXPECT_NEAR(q / mohr_coulomb, 1.0, 1e-6);
}

TEST(SolidDruckerPrager, NonDilatantPlaneStrainStrengthIsClosedForm) {
    // psi = 0: no plastic volume change, s_zz = 0 at the limit, so sigma_zz = sigma_yy / 2,
    // sqrt(J2) = q / 2, and f = 0 gives q = 2 k / (1 - 3 alpha) -- below the associated value
    // (non-associated flow is weaker in plane strain).
    const double phi = 30.0 * std::numbers::pi / 180.0;
    const ElasticConstants c = elastic_constants(50e6, 0.3, PlaneModel::plane_strain);
    const DruckerPragerParameters dp = drucker_prager_parameters(20e3, phi, 0.0);
    // sigma_zz approaches its limit gradually (elastic zz strain is traded for plastic x-y
    // flow): 5 % strain brings q to within 1e-6 of the limit.
    const double q = unconfined_plane_strain_strength(c, dp, 0.05, 1000);
    EXPECT_NEAR(q / (2.0 * dp.k / (1.0 - 3.0 * dp.alpha)), 1.0, 1e-6);
    const DruckerPragerParameters associated = drucker_prager_parameters(20e3, phi, phi);
    EXPECT_LT(q, unconfined_plane_strain_strength(c, associated, 0.01, 200));
}

TEST(SolidDruckerPrager, ReturnIsConsistentWithElasticLawAndFlowDirection) {
    const ElasticConstants c = elastic_constants(22e9, 0.2, PlaneModel::plane_strain);
    const double phi = 30.0 * std::numbers::pi / 180.0;
    for (double psi : {0.0, 10.0 * std::numbers::pi / 180.0, phi}) {
        const DruckerPragerParameters dp = drucker_prager_parameters(3e6, phi, psi);
        Mat F = Mat::Identity();
        F(0, 1) = 2e-3;
        F(1, 0) = 1e-3;
        F(1, 1) -= 4e-4;
        const PlasticUpdate u = drucker_prager_update(F, Mat3::Zero(), c, dp);
        ASSERT_TRUE(u.yielded);
        // sigma = C : (eps - eps_p) with the updated plastic strain (in-plane part).
        Mat3 eps = Mat3::Zero();
        eps.topLeftCorner<kDim, kDim>() = 0.5 * (F + F.transpose()) - Mat::Identity();
        const Mat3 e = eps - u.plastic_strain;
        const Mat3 sigma = c.lambda * e.trace() * Mat3::Identity() + 2.0 * c.mu * e;
        EXPECT_LT((sigma.topLeftCorner<kDim, kDim>() - u.stress).norm(), 1e-9 * dp.k);
        // Flow direction dg/dsigma = s / (2 sqrt(J2)) + beta I at the returned stress (radial
        // return: s is parallel to the trial deviator): deviatoric part of d eps_p is
        // parallel to s, volumetric part 3 beta dgamma (0 for psi = 0, dilatant for psi > 0).
        const Mat3 s = sigma - sigma.trace() / 3.0 * Mat3::Identity();
        const double sqrt_j2 = std::sqrt(0.5 * (s.array() * s.array()).sum());
        const Mat3 expected =
            u.equivalent_plastic_increment * (s / (2.0 * sqrt_j2) + dp.beta * Mat3::Identity());
        EXPECT_LT((u.plastic_strain - expected).norm(), 1e-9 * u.plastic_strain.norm()) << psi;
        if (psi == 0.0) {
            EXPECT_NEAR(u.plastic_strain.trace(), 0.0, 1e-15);
        } else {
            EXPECT_GT(u.plastic_strain.trace(), 0.0);
        }
    }
}
