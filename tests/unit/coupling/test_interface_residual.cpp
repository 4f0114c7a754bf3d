// The interface residual and its amplification estimate (coupler/include/fsi/coupler/
// interface_residual.hpp): the residual of a known motion, and the estimate on synthetic
// residual series - a geometric growth that flips sign every window is caught, a decaying
// oscillation, a steady load and a growth that does not alternate are not.
#include "fsi/coupler/interface_residual.hpp"

#include "fsi/coupler/coupler_settings.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

using fsi::core::Vec;
using namespace fsi::coupler;

// Sums of a few products of exactly representable numbers: round-off only.
constexpr double kRoundOff = 1e-12;
// The amplification of an exact geometric series is recovered to round-off of exp(mean(log)).
constexpr double kFactorRoundOff = 1e-12;
constexpr std::int64_t kWindows = 8;

Vec v2(double x, double y) {
    Vec v = Vec::Zero();
    v[0] = x;
    v[1] = y;
    return v;
}

TEST(CouplerInterfaceResidual, UniformAccelerationLeavesNoResidual) {
    // x(t) = x0 + v t + a t^2 / 2 is what the fluid predicts: the residual vanishes.
    const std::vector<Vec> x = {v2(1.0, 2.0), v2(-1.0, 0.5)};
    const std::vector<Vec> v = {v2(0.5, -1.0), v2(2.0, 0.0)};
    const std::vector<Vec> a = {v2(4.0, 2.0), v2(-8.0, 6.0)};
    const double dt = 0.25;
    std::vector<Vec> x_end;
    for (std::size_t i = 0; i < x.size(); ++i) {
        x_end.push_back(x[i] + v[i] * dt + a[i] * (0.5 * dt * dt));
    }
    std::vector<Vec> r(x.size());
    prediction_residual(x, v, a, x_end, dt, r);
    EXPECT_NEAR(residual_norm(r), 0.0, kRoundOff);
}

TEST(CouplerInterfaceResidual, ResidualIsTheDisplacementThePredictionMissed) {
    // At rest with zero acceleration the fluid predicts no motion: r = x_end - x.
    const std::vector<Vec> x = {v2(0.0, 0.0), v2(1.0, 0.0)};
    const std::vector<Vec> zero = {v2(0.0, 0.0), v2(0.0, 0.0)};
    const std::vector<Vec> x_end = {v2(0.3, 0.0), v2(1.0, -0.4)};
    std::vector<Vec> r(x.size());
    prediction_residual(x, zero, zero, x_end, 0.1, r);
    EXPECT_NEAR(residual_norm(r), 0.5, kRoundOff); // sqrt(0.09 + 0.16)
}

TEST(CouplerInterfaceResidual, CosineIsMinusOneForAFlippedField) {
    const std::vector<Vec> r = {v2(1.0, 2.0), v2(-3.0, 0.5)};
    const std::vector<Vec> s = {v2(-2.0, -4.0), v2(6.0, -1.0)};
    const std::vector<Vec> orthogonal = {v2(-2.0, 1.0), v2(0.0, 0.0)};
    EXPECT_NEAR(residual_cosine(r, s), -1.0, kRoundOff);
    EXPECT_NEAR(residual_cosine(r, r), 1.0, kRoundOff);
    EXPECT_NEAR(residual_cosine(r, orthogonal), 0.0, kRoundOff);
    const std::vector<Vec> zero = {v2(0.0, 0.0), v2(0.0, 0.0)};
    EXPECT_EQ(residual_cosine(r, zero), 0.0);
}

// Pushes |r_n| = r0 g^n, flipping sign every window when `alternate`; returns the estimate.
AmplificationEstimate series(double g, int windows, bool alternate) {
    AmplificationEstimate estimate(kWindows);
    double norm = 1e-6;
    for (int n = 1; n <= windows; ++n) {
        estimate.push(norm, n == 1 ? 0.0 : (alternate ? -1.0 : 1.0));
        norm *= g;
    }
    return estimate;
}

TEST(CouplerAmplificationEstimate, GeometricGrowthThatFlipsSignIsCaught) {
    // r_n = -1.6 r_{n-1}: the added-mass mode with m_added / m_solid = 1.6.
    const AmplificationEstimate estimate = series(1.6, 20, true);
    EXPECT_NEAR(estimate.factor(), 1.6, kFactorRoundOff);
    EXPECT_GT(estimate.factor(), kDefaultResidualGrowth);
}

TEST(CouplerAmplificationEstimate, NeedsTheFullRunOfAlternatingWindows) {
    // The first window has no predecessor: kWindows alternating ratios need kWindows + 1
    // windows.
    EXPECT_TRUE(std::isnan(series(1.6, kWindows, true).factor()));
    EXPECT_FALSE(std::isnan(series(1.6, kWindows + 1, true).factor()));
    EXPECT_EQ(series(1.6, kWindows + 1, true).streak(), kWindows);
}

TEST(CouplerAmplificationEstimate, DecayingOscillationIsNotCaught) {
    // r_n = -0.7 r_{n-1}: a stable scheme damps the interface error.
    const AmplificationEstimate estimate = series(0.7, 40, true);
    EXPECT_NEAR(estimate.factor(), 0.7, kFactorRoundOff);
    EXPECT_LT(estimate.factor(), 1.0);
}

TEST(CouplerAmplificationEstimate, SteadyLoadIsNotCaught) {
    // A steady load: the same small prediction error every window, never flipping.
    const AmplificationEstimate estimate = series(1.0, 40, false);
    EXPECT_TRUE(std::isnan(estimate.factor()));
    EXPECT_EQ(estimate.streak(), 0);
}

TEST(CouplerAmplificationEstimate, GrowthWithoutAlternationIsNotCaught) {
    // A motion that speeds up grows its residual, in the same direction: not the added-mass
    // mode.
    EXPECT_TRUE(std::isnan(series(1.6, 40, false).factor()));
}

TEST(CouplerAmplificationEstimate, OneNonAlternatingWindowRestartsTheCount) {
    AmplificationEstimate estimate(kWindows);
    double norm = 1e-6;
    for (int n = 1; n <= 30; ++n) {
        // Window 20 keeps the direction: only windows 21..30 (10 ratios) count afterwards.
        estimate.push(norm, n == 1 || n == 20 ? 0.9 : -1.0);
        norm *= 1.6;
    }
    EXPECT_EQ(estimate.streak(), 10);
    EXPECT_NEAR(estimate.factor(), 1.6, kFactorRoundOff);
}

TEST(CouplerAmplificationEstimate, MeanIsGeometricOverTheLastWindows) {
    // Ratios 2 and 1/2 alternating: geometric mean 1 over an even count (arithmetic: 1.25).
    AmplificationEstimate estimate(kWindows);
    double norm = 1.0;
    for (int n = 1; n <= 3 * kWindows; ++n) {
        estimate.push(norm, n == 1 ? 0.0 : -1.0);
        norm *= n % 2 == 0 ? 2.0 : 0.5;
    }
    EXPECT_NEAR(estimate.factor(), 1.0, kFactorRoundOff);
}

TEST(CouplerInterfaceResidualMonitor, AddedMassModeOfAPrescribedMotionIsMeasured) {
    // Two particles at rest in window 0; then a displacement +-d_n along x with |d_n| = 1e-6 *
    // 1.5^n, sign flipping every window, reported with zero velocity and acceleration (the
    // prediction is "stay"): r_n = x_n - x_{n-1} alternates and grows by about 1.5 (exactly:
    // the displacement step between +d_{n-1} and -d_n is d_{n-1} + d_n, ratio 1.5).
    fsi::coupling::InterfaceData solid;
    solid.positions = {v2(0.0, 0.0), v2(0.0, 0.01)};
    solid.velocities = {v2(0.0, 0.0), v2(0.0, 0.0)};
    solid.accelerations = solid.velocities;
    InterfaceResidualMonitor monitor(kWindows);
    monitor.start(solid);
    double d = 1e-6;
    for (int n = 1; n <= 20; ++n) {
        d *= 1.5;
        const double x = n % 2 == 0 ? d : -d;
        solid.positions = {v2(x, 0.0), v2(x, 0.01)};
        monitor.end_window(solid, 1e-3);
    }
    EXPECT_NEAR(monitor.cosine(), -1.0, kRoundOff);
    EXPECT_NEAR(monitor.amplification(), 1.5, 1e-9); // relative round-off of the steps
    EXPECT_NEAR(monitor.step(), monitor.residual(), kRoundOff);
}

} // namespace
