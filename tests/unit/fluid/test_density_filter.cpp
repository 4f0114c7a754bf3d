// Unit tests of the density filters (fluid_solver/include/fsi/fluid/density_filter.hpp): the
// Shepard filter (2-24) and its first-order-consistent MLS form.
#include "fsi/fluid/density_filter.hpp"

#include "fsi/core/kernel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

using namespace fsi::fluid;
using fsi::core::GaussianKernel;
using fsi::core::kDim;
using fsi::core::kVertical;
using fsi::core::Vec;

namespace {
constexpr double kDx = 0.01;
constexpr double kH = 1.2 * kDx;
constexpr double kRho0 = 1000.0;
constexpr double kVolume = kDim == 2 ? kDx * kDx : kDx * kDx * kDx;
// Hydrostatic column at c0 = 20 m/s: d rho / dz = -rho0 g / c0^2 [kg/m^4] (z: the vertical).
constexpr double kSlope = -kRho0 * 9.81 / (20.0 * 20.0);
// A linear field is reproduced up to round-off of sums of ~100 terms of size rho0.
constexpr double kRoundOff = 1e-10;
constexpr double kRcondMin = 0.02;

struct Point {
    Vec x;
    double volume;
};

// Square (cubic) lattice of spacing dx over [-n dx, n dx]^(d-1) x [-n dx, top] (the last
// axis vertical), every point moved by a deterministic pseudo-random jitter of up to
// +-jitter dx, volumes varied by +-10 %.
std::vector<Point> lattice(int n, double top, double jitter) {
    std::vector<Point> points;
    unsigned state = 12345u;
    auto uniform = [&state]() { // [-1, 1)
        state = state * 1664525u + 1013904223u;
        return static_cast<double>(state >> 8) / static_cast<double>(1u << 23) - 1.0;
    };
    const int lateral = kDim == 3 ? n : 0;
    for (int j = -n; j <= n; ++j) {
        for (int k = -lateral; k <= lateral; ++k) {
            for (int i = -n; i <= n; ++i) {
                Vec x = Vec::Zero();
                x[0] = i * kDx;
                x[kVertical] = j * kDx;
                if constexpr (kDim == 3) {
                    x[1] = k * kDx;
                }
                if (x[kVertical] > top + 1e-12) {
                    continue;
                }
                const bool centre = i == 0 && j == 0 && k == 0;
                Vec shift = Vec::Zero();
                if (!centre) {
                    for (int a = kDim - 1; a >= 0; --a) { // the last component drawn first
                        shift[a] = uniform() * (jitter * kDx);
                    }
                }
                points.push_back({x + shift, kVolume * (1.0 + 0.1 * uniform())});
            }
        }
    }
    return points;
}

// The hydrostatic density gradient as a vector: kSlope along the vertical.
Vec vertical_slope() {
    Vec k = Vec::Zero();
    k[kVertical] = kSlope;
    return k;
}

// Filter sums of the particle at the origin over the points, with m_J = rho(x_J) V_J.
DensityFilterSums sums_at_origin(const std::vector<Point>& points,
                                 const std::function<double(const Vec&)>& rho) {
    const GaussianKernel kernel(kH);
    DensityFilterSums sums(kH);
    for (const Point& p : points) {
        const double r = p.x.norm();
        if (r <= kernel.support_radius()) {
            sums.add(rho(p.x) * p.volume, p.volume, kernel.value(r), p.x);
        }
    }
    return sums;
}

double hydrostatic(const Vec& x) {
    return kRho0 + kSlope * (x[kVertical] - 0.05);
}
} // namespace

TEST(FluidDensityFilter, UniformFieldIsUnchangedByBothFilters) {
    const auto points = lattice(4, 4 * kDx, 0.2);
    const auto sums = sums_at_origin(points, [](const Vec&) { return kRho0; });
    EXPECT_NEAR(sums.shepard(), kRho0, kRoundOff * kRho0);
    bool fell_back = true;
    EXPECT_NEAR(sums.mls(kRcondMin, &fell_back), kRho0, kRoundOff * kRho0);
    EXPECT_FALSE(fell_back);
}

TEST(FluidDensityFilter, MlsKeepsAHydrostaticProfileOnADisorderedLattice) {
    const auto points = lattice(4, 4 * kDx, 0.2);
    const auto sums = sums_at_origin(points, hydrostatic);
    EXPECT_NEAR(sums.mls(kRcondMin), hydrostatic(Vec::Zero()), kRoundOff * kRho0);
}

// The top row of a still tank (support cut at the free surface): Shepard raises its density
// towards that of the rows below by about rho0 g / c0^2 times the offset of the support's
// centroid (~0.3 h), i.e. > 0.05 kg/m^3 (20 Pa at c0 = 20 m/s); MLS keeps it.
TEST(FluidDensityFilter, MlsKeepsTheHydrostaticProfileUnderAFreeSurfaceWhereShepardDoesNot) {
    const auto points = lattice(4, 0.0, 0.0);
    const auto sums = sums_at_origin(points, hydrostatic);
    const double exact = hydrostatic(Vec::Zero());
    bool fell_back = true;
    EXPECT_NEAR(sums.mls(kRcondMin, &fell_back), exact, kRoundOff * kRho0);
    EXPECT_FALSE(fell_back);
    EXPECT_GT(sums.shepard() - exact, 0.05);
}

TEST(FluidDensityFilter, MlsReproducesALinearFieldInAnyDirection) {
    const auto points = lattice(4, 1 * kDx, 0.3);
    const auto field = [](const Vec& x) {
        return kRho0 + 3.0e3 * x.x() - 1.5e3 * x.y() + (kDim == 3 ? 2.0e3 * x[kDim - 1] : 0.0);
    };
    const auto sums = sums_at_origin(points, field);
    EXPECT_NEAR(sums.mls(kRcondMin), kRho0, kRoundOff * kRho0);
}

TEST(FluidDensityFilter, MlsFallsBackToShepardForASplashParticle) {
    // The particle and one neighbour: A has rank 2 < d + 1.
    const std::vector<Point> points{{Vec::Zero(), kVolume}, {kDx * Vec::UnitX(), kVolume}};
    const auto sums = sums_at_origin(points, hydrostatic);
    bool fell_back = false;
    const double rho = sums.mls(kRcondMin, &fell_back);
    EXPECT_TRUE(fell_back);
    EXPECT_EQ(rho, sums.shepard());
}

// The hydrostatic Shepard form: exact for the hydrostatic profile where the support is cut by
// the free surface (k = the profile's gradient), where plain Shepard is not.
TEST(FluidDensityFilter, HydrostaticShepardKeepsTheProfileUnderAFreeSurface) {
    const auto points = lattice(4, 0.0, 0.2);
    const auto sums = sums_at_origin(points, hydrostatic);
    EXPECT_NEAR(sums.shepard_hydrostatic(vertical_slope()), hydrostatic(Vec::Zero()),
                kRoundOff * kRho0);
}

// Unlike MLS its weights are positive: the result lies between the extremes of the neighbours'
// rho_J - k . x_JI (a noisy field is smoothed, never overshot).
TEST(FluidDensityFilter, HydrostaticShepardStaysWithinTheNeighboursRange) {
    const auto points = lattice(4, 0.0, 0.2);
    const GaussianKernel kernel(kH);
    const auto noisy = [](const Vec& x) {
        return hydrostatic(x) + 0.5 * std::sin(977.0 * x.x() + 1313.0 * x.y());
    };
    double low = 1e300;
    double high = -1e300;
    for (const Point& p : points) {
        if (p.x.norm() <= kernel.support_radius()) {
            const double shifted = noisy(p.x) - kSlope * p.x[kVertical];
            low = std::min(low, shifted);
            high = std::max(high, shifted);
        }
    }
    const double rho = sums_at_origin(points, noisy).shepard_hydrostatic(vertical_slope());
    EXPECT_GE(rho, low);
    EXPECT_LE(rho, high);
    EXPECT_LT(high - low, 1.5); // the noise spans about +-0.5 kg/m^3: the check is not empty
    EXPECT_GT(high - low, 0.5);
}
