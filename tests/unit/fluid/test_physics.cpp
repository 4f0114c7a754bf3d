// Unit tests of the stateless ULPH physics laws (fluid_solver/include/fsi/fluid/physics.hpp).
#include "fsi/fluid/physics.hpp"

#include "fsi/core/kernel.hpp"
#include "test_vectors.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace fsi::fluid;
using fsi::core::kDim;
using fsi::core::Mat;
using fsi::core::Vec;
using fsi::testing::mat;
using fsi::testing::vec;

namespace {
constexpr double kRho0 = 1000.0;
constexpr double kC0 = 40.0;
constexpr double kGamma = 7.0;
// pow/exp round-trips lose a few ulps relative to the density.
constexpr double kRoundTrip = 1e-12;
} // namespace

TEST(FluidEos, PressureVanishesAtRestDensity) {
    EXPECT_EQ(tait_pressure(kRho0, kRho0, kC0, kGamma), 0.0);
}

TEST(FluidEos, InverseRoundTripsOverTheWorkingRange) {
    for (double ratio = 0.9; ratio <= 1.1; ratio += 0.01) {
        const double rho = ratio * kRho0;
        const double p = tait_pressure(rho, kRho0, kC0, kGamma);
        EXPECT_NEAR(tait_density(p, kRho0, kC0, kGamma), rho, kRoundTrip * rho);
    }
}

TEST(FluidEos, SlopeAtRestIsSoundSpeedSquared) {
    const double drho = 1e-4;
    const double slope = (tait_pressure(kRho0 + drho, kRho0, kC0, kGamma) -
                          tait_pressure(kRho0 - drho, kRho0, kC0, kGamma)) /
                         (2.0 * drho);
    // central difference error ~ drho^2 * p''' ; relative 1e-8 is ample
    EXPECT_NEAR(slope, kC0 * kC0, 1e-8 * kC0 * kC0);
    EXPECT_DOUBLE_EQ(tait_sound_speed(kRho0, kRho0, kC0, kGamma), kC0);
}

TEST(FluidEos, InverseClampsBelowTheTensionFloor) {
    const double rho = tait_density(-1e9, kRho0, kC0, kGamma);
    EXPECT_TRUE(std::isfinite(rho));
    EXPECT_GT(rho, 0.0);
}

TEST(FluidEos, PressureFloorBoundsOnlyTension) {
    const double stretched = tait_pressure(0.98 * kRho0, kRho0, kC0, kGamma); // ~ -30 kPa
    const double compressed = tait_pressure(1.01 * kRho0, kRho0, kC0, kGamma);
    ASSERT_LT(stretched, -1000.0);
    EXPECT_EQ(floored_pressure(stretched, 0.0), 0.0);
    EXPECT_EQ(floored_pressure(stretched, -1000.0), -1000.0);
    EXPECT_EQ(floored_pressure(compressed, 0.0), compressed);
    EXPECT_EQ(floored_pressure(-500.0, -1000.0), -500.0); // above the floor: unchanged
}

TEST(FluidArtificialViscosity, ActsOnlyOnApproachingPairsAndIsSymmetric) {
    const double h = 0.012;
    const Vec x = vec(0.01, 0.003);
    const Vec approaching = vec(-1.0, 0.2);
    const double pi = artificial_viscosity_pi(approaching, x, h);
    EXPECT_LT(pi, 0.0);
    EXPECT_EQ(artificial_viscosity_pi(-approaching, -x, h), pi);
    EXPECT_EQ(artificial_viscosity_pi(-approaching, x, h), 0.0);
    EXPECT_DOUBLE_EQ(pi, approaching.dot(x) / (x.squaredNorm() + 0.01 * h * h));
}

TEST(FluidStrainRate, IsSymmetricWithOneThirdTraceRemoved) {
    const Mat grad = mat(1.0, 2.0, -3.0, 4.0); // 3D: no motion along z
    const Mat e = strain_rate(grad);
    EXPECT_DOUBLE_EQ(e(0, 1), e(1, 0));
    EXPECT_DOUBLE_EQ(e(0, 1), -0.5);
    EXPECT_DOUBLE_EQ(e(0, 0), 1.0 - 5.0 / 3.0);
    EXPECT_DOUBLE_EQ(e(1, 1), 4.0 - 5.0 / 3.0);
    if constexpr (kDim == 3) {
        EXPECT_DOUBLE_EQ(e(2, 2), -5.0 / 3.0);
        EXPECT_EQ(e(0, 2), 0.0);
    }
    // Rigid rotation gives no strain rate.
    const Mat rotation = mat(0.0, -1.0, 1.0, 0.0);
    EXPECT_EQ(strain_rate(rotation).norm(), 0.0);
}

TEST(FluidStress, IsPressurePlusViscousPart) {
    const Mat e = mat(0.1, 0.2, 0.2, -0.3, 0.2); // traceless in 3D too
    const Mat s = newtonian_stress(5.0, 2.0, e);
    EXPECT_DOUBLE_EQ(s(0, 0), -5.0 + 0.4);
    EXPECT_DOUBLE_EQ(s(0, 1), 0.8);
    EXPECT_DOUBLE_EQ(s(1, 1), -5.0 - 1.2);
    if constexpr (kDim == 3) {
        EXPECT_DOUBLE_EQ(s(2, 2), -5.0 + 0.8);
        EXPECT_EQ(s(1, 2), 0.0);
    }
}

TEST(FluidShapeTensor, WellConditionedTensorIsInvertedExactly) {
    const Mat m = mat(2.0, 0.5, 0.5, 1.0, 1.5);
    const ShapeInverse inv = invert_shape_tensor(m, 30, 5, 0.05, 1.0);
    EXPECT_FALSE(inv.fallback);
    // 2x2 (3x3) inverse: a few ulps
    EXPECT_LT((inv.inverse * m - Mat::Identity()).norm(), 1e-14);
}

TEST(FluidShapeTensor, IllConditionedOrSparseTensorFallsBackToIsotropicValue) {
    const Mat line = mat(1.0, 0.0, 0.0, 1e-4, 1.0); // a filament (a sheet in 3D): rcond 1e-4
    const ShapeInverse a = invert_shape_tensor(line, 30, 5, 0.05, 0.5);
    EXPECT_TRUE(a.fallback);
    EXPECT_EQ(a.inverse, Mat::Identity() / 0.5);
    const ShapeInverse b = invert_shape_tensor(Mat::Identity(), 3, 5, 0.05, 0.5);
    EXPECT_TRUE(b.fallback);
    const ShapeInverse c = invert_shape_tensor(Mat::Zero(), 30, 5, 0.05, 0.5);
    EXPECT_TRUE(c.fallback);
}

TEST(FluidWallPressure, IncreasesHydrostaticallyIntoAFloor) {
    // One fluid neighbour at height 0.1 above the ghost, pressure 100 Pa, rho 1000, g = -9.81.
    const Vec g = vec(0.0, -9.81);
    const double w = 0.7;
    const Vec xsf = vec(0.0, 0.1);
    const double p = wall_pressure(100.0 * w, 1000.0 * w * xsf, w, g, Vec::Zero());
    EXPECT_NEAR(p, 100.0 + 1000.0 * 9.81 * 0.1, 1e-9);
    // An upward wall acceleration adds to the effective gravity.
    const double pa = wall_pressure(100.0 * w, 1000.0 * w * xsf, w, g, vec(0.0, 2.0));
    EXPECT_NEAR(pa, 100.0 + 1000.0 * 11.81 * 0.1, 1e-9);
    EXPECT_EQ(wall_pressure(0.0, Vec::Zero(), 0.0, g, Vec::Zero()), 0.0);
}

TEST(FluidNoSlip, MirrorsTheFluidVelocityAboutTheWallVelocity) {
    const Vec v = no_slip_velocity(vec(1.0, 0.0), vec(0.5, 0.25));
    EXPECT_DOUBLE_EQ(v(0), 1.5);
    EXPECT_DOUBLE_EQ(v(1), -0.25);
}

TEST(FluidTimeStep, IsTheSmallestOfTheThreeLimits) {
    const TimeStepLimits l =
        stable_time_step(0.0012, 40.0, 2.0, 1000.0, 0.355, 9.81, 0.25, 0.125, 0.25);
    EXPECT_DOUBLE_EQ(l.acoustic, 0.25 * 0.0012 / 42.0);
    EXPECT_DOUBLE_EQ(l.viscous, 0.125 * 1000.0 * 0.0012 * 0.0012 / 0.355);
    EXPECT_DOUBLE_EQ(l.force, 0.25 * std::sqrt(0.0012 / 9.81));
    EXPECT_DOUBLE_EQ(l.value(), std::min({l.acoustic, l.viscous, l.force}));
    EXPECT_TRUE(
        std::isinf(stable_time_step(0.001, 40, 0, 1000, 0.0, 9.81, 0.25, 0.125, 0.25).viscous));
}

TEST(FluidSinusoidalMotion, VelocityAndAccelerationAreDerivativesOfTheMotion) {
    SinusoidalMotion m;
    m.amplitude = 0.032;
    m.period = 1.875;
    const double eps = 1e-6;
    // central differences: error ~ eps^2 * omega^3 A ~ 1e-12; allow 1e-8
    for (double t : {0.0, 0.3, 1.1, 2.5}) {
        const Vec dv = (m.displacement(t + eps) - m.displacement(t - eps)) / (2 * eps);
        const Vec da = (m.velocity(t + eps) - m.velocity(t - eps)) / (2 * eps);
        EXPECT_NEAR((dv - m.velocity(t)).norm(), 0.0, 1e-8);
        EXPECT_NEAR((da - m.acceleration(t)).norm(), 0.0, 1e-8);
    }
    EXPECT_EQ(m.displacement(0.0).norm(), 0.0);
    // (2-51): u(t) = -(2 pi / T) A0 sin(2 pi t / T)
    const double t = 0.4;
    EXPECT_DOUBLE_EQ(m.velocity(t)(0),
                     -(2 * M_PI / m.period) * m.amplitude * std::sin(2 * M_PI * t / m.period));
}

TEST(FluidReynolds, GivesViscosityFromReferenceScales) {
    EXPECT_DOUBLE_EQ(viscosity_from_reynolds(120.0, 1000.0, 0.75, 0.057),
                     1000.0 * 0.75 * 0.057 / 120.0);
    EXPECT_DOUBLE_EQ(minimum_sound_speed(1000.0 * 9.81 * 0.1, 1000.0, 1.4), 14.0);
}

TEST(FluidArtificialStress, IsZeroWithoutTensionAndProportionalToIt) {
    EXPECT_EQ(artificial_stress(0.0, 0.2), 0.0);
    EXPECT_EQ(artificial_stress(3900.0, 0.2), 0.0);
    EXPECT_DOUBLE_EQ(artificial_stress(-3900.0, 0.2), 0.2 * 3900.0);
    EXPECT_EQ(artificial_stress(-3900.0, 0.0), 0.0);
}

TEST(FluidArtificialStress, WeightIsOneAtTheSpacingAndGrowsAsAPairClosesIn) {
    const double dx = 0.005;
    const fsi::core::GaussianKernel kernel(1.2 * dx);
    const double w_dx = kernel.value(dx);
    EXPECT_DOUBLE_EQ(artificial_stress_weight(w_dx, w_dx, 4), 1.0);
    const double phi = kernel.value(0.5 * dx) / w_dx;
    EXPECT_GT(phi, 1.0);
    // phi^4 by repeated products against pow: a few ulps
    EXPECT_NEAR(artificial_stress_weight(kernel.value(0.5 * dx), w_dx, 4), std::pow(phi, 4),
                1e-14 * std::pow(phi, 4));
    EXPECT_LT(artificial_stress_weight(kernel.value(1.5 * dx), w_dx, 4), 1.0);
}

TEST(FluidArtificialStress, PairForcesAreRepulsiveAndAntisymmetric) {
    const Mat minv_i = mat(2.0e4, 3.0e3, 3.0e3, 1.5e4, 1.8e4);
    const Mat minv_j = mat(1.7e4, -2.0e3, -2.0e3, 2.2e4, 1.9e4);
    const Vec x_ij = vec(0.004, 0.0013, 0.0007);
    const double w = 3.1e3;
    const double phi_n = 1.7;
    const Vec f_ij =
        ulph_artificial_stress_force(2.4e-5, 2.6e-5, w, phi_n, 780.0, minv_i, 120.0, minv_j, x_ij);
    const Vec f_ji =
        ulph_artificial_stress_force(2.6e-5, 2.4e-5, w, phi_n, 120.0, minv_j, 780.0, minv_i, -x_ij);
    EXPECT_EQ(f_ij, -f_ji);
    EXPECT_LT(f_ij.dot(x_ij), 0.0); // pushes I away from J
    const double gradient_factor = 4.0e7;
    const Vec g_ab =
        sph_artificial_stress_force(0.025, 0.026, 7.8e-4, 1.2e-4, phi_n, gradient_factor, x_ij);
    const Vec g_ba =
        sph_artificial_stress_force(0.026, 0.025, 1.2e-4, 7.8e-4, phi_n, gradient_factor, -x_ij);
    EXPECT_EQ(g_ab, -g_ba);
    EXPECT_LT(g_ab.dot(x_ij), 0.0);
    // Without tension on either side the term vanishes exactly.
    EXPECT_EQ(
        ulph_artificial_stress_force(2.4e-5, 2.6e-5, w, phi_n, 0.0, minv_i, 0.0, minv_j, x_ij),
        Vec::Zero());
}

// A pair of particles in uniform tension p = -P on an isotropic lattice (M^-1 = I / m0): the
// pressure part of (2-23) attracts with 2 P V^2 w r / m0; with the artificial stress
// (epsilon = 0.2, n = 4) the pair still attracts at the spacing dx but repels once closer than
// r* with (w(r*) / w(dx))^4 = 1 / epsilon, i.e. r* = 0.65 dx for h = 1.2 dx: the clumping
// distance becomes a repulsion.
TEST(FluidArtificialStress, StretchedPairAttractsAtTheSpacingAndRepelsWhenClose) {
    const double dx = 0.005;
    const double h = 1.2 * dx;
    const fsi::core::GaussianKernel kernel(h);
    const double w_dx = kernel.value(dx);
    const double p = -3900.0; // [Pa]
    const double epsilon = 0.2;
    const double v = dx * dx;
    const Mat minv = Mat::Identity() / (0.5 * h * h); // m0 -> h^2 / 2 (physics.hpp)
    const auto radial_force = [&](double r) {         // on I, along x_IJ (> 0: attraction)
        const Vec x_ij = vec(r, 0.0);
        const double w = kernel.value(r);
        const Vec pressure = v * v * w * ((-p) * minv + (-p) * minv) * x_ij;
        const Vec stress = ulph_artificial_stress_force(
            v, v, w, artificial_stress_weight(w, w_dx, 4), artificial_stress(p, epsilon), minv,
            artificial_stress(p, epsilon), minv, x_ij);
        return (pressure + stress).dot(x_ij) / r;
    };
    EXPECT_GT(radial_force(dx), 0.0);
    EXPECT_GT(radial_force(0.7 * dx), 0.0);
    EXPECT_LT(radial_force(0.6 * dx), 0.0);
    EXPECT_LT(radial_force(0.3 * dx), 0.0);
}
