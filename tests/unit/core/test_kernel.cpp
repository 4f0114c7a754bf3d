// Gaussian kernel (2-17/2-18): normalisation, compact support, sign, consistency of the three
// evaluation functions, and isotropy of the discrete shape tensor on a lattice (h = 1.2 dx).
#include "fsi/core/kernel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

using fsi::core::GaussianKernel;
using fsi::core::kDim;
using fsi::core::Mat;
using fsi::core::Vec;

namespace {

// Measure of the sphere of radius r in kDim dimensions: 2 pi r (2D), 4 pi r^2 (3D).
double sphere_measure(double r) {
    return kDim == 2 ? 2.0 * std::numbers::pi * r : 4.0 * std::numbers::pi * r * r;
}

// Composite Simpson rule of f over [a, b] with n (even) intervals.
template <class F> double simpson(F&& f, double a, double b, int n) {
    const double step = (b - a) / n;
    double sum = f(a) + f(b);
    for (int k = 1; k < n; ++k) {
        sum += (k % 2 ? 4.0 : 2.0) * f(a + k * step);
    }
    return sum * step / 3.0;
}

// Integral of r^power w(r) over the kernel support (radial quadrature; w is smooth on
// [0, delta], the kink at delta is an end point).
double radial_moment(const GaussianKernel& w, int power) {
    return simpson([&](double r) { return sphere_measure(r) * std::pow(r, power) * w.value(r); },
                   0.0, w.support_radius(), 20000);
}

// Discrete shape tensor M = sum_j w(|x_j - x_i|) (x_j - x_i) (x) (x_j - x_i) V_j and the
// discrete kernel sum S = sum_j w V_j of a point x_i = offset * dx relative to a lattice of
// spacing dx (offset 0: x_i is a lattice point, which contributes nothing to M).
struct LatticeMoments {
    Mat shape_tensor = Mat::Zero();
    double kernel_sum = 0.0;
};

LatticeMoments lattice_moments(const GaussianKernel& w, double dx, const Vec& offset) {
    const int reach = static_cast<int>(std::ceil(w.support_radius() / dx)) + 2;
    const double volume = std::pow(dx, kDim);
    LatticeMoments moments;
    const int z_reach = kDim == 3 ? reach : 0;
    for (int k = -z_reach; k <= z_reach; ++k) {
        for (int j = -reach; j <= reach; ++j) {
            for (int i = -reach; i <= reach; ++i) {
                Vec lattice_point = Vec::Zero();
                lattice_point[0] = i;
                lattice_point[1] = j;
                if constexpr (kDim == 3) {
                    lattice_point[2] = k;
                }
                const Vec x = (lattice_point - offset) * dx;
                const double weight = w.value(x.norm()) * volume;
                moments.shape_tensor += weight * x * x.transpose();
                moments.kernel_sum += weight;
            }
        }
    }
    return moments;
}

} // namespace

TEST(CoreGaussianKernel, IntegratesToOneOverItsSupport) {
    // Simpson with 20000 intervals on a smooth integrand: error far below 1e-10.
    constexpr double kQuadratureTolerance = 1e-10;
    for (double h : {1e-3, 0.012, 1.0}) {
        for (double support_factor : {3.0, 2.5, 4.0}) {
            const GaussianKernel w(h, support_factor);
            EXPECT_NEAR(radial_moment(w, 0), 1.0, kQuadratureTolerance)
                << "h = " << h << ", support factor = " << support_factor;
        }
    }
}

TEST(CoreGaussianKernel, PaperNormalisationForSupportThreeH) {
    // (2-18): alpha_2 = 1 / (h^2 pi (1 - 10 exp(-9))); w(0) = alpha_2 (1 - exp(-9)).
    // 3D, the same condition in closed form: the Gaussian over the ball of radius 3h is
    // pi^(3/2) h^3 (erf(3) - 6 exp(-9) / sqrt(pi)), the constant exp(-9) over it
    // 36 pi h^3 exp(-9), so alpha_3 = 1 / (pi^(3/2) h^3 (erf(3) - 42 exp(-9) / sqrt(pi))).
    const double h = 0.0048;
    const GaussianKernel w(h);
    const double pi = std::numbers::pi;
    const double alpha = kDim == 2
                             ? 1.0 / (h * h * pi * (1.0 - 10.0 * std::exp(-9.0)))
                             : 1.0 / (std::pow(pi, 1.5) * h * h * h *
                                      (std::erf(3.0) - 42.0 * std::exp(-9.0) / std::sqrt(pi)));
    EXPECT_NEAR(w.value(0.0), alpha * (1.0 - std::exp(-9.0)), 1e-12 * alpha);
    EXPECT_DOUBLE_EQ(w.support_radius(), 3.0 * h);
}

TEST(CoreGaussianKernel, VanishesAtAndBeyondTheSupportRadius) {
    const GaussianKernel w(0.01);
    const double delta = w.support_radius();
    EXPECT_EQ(w.value(delta), 0.0);
    EXPECT_EQ(w.value(1.5 * delta), 0.0);
    EXPECT_EQ(w.value_squared(delta * delta), 0.0);
    EXPECT_EQ(w.derivative(delta), 0.0);
    // Continuous at delta: at delta (1 - eps), w ~ 2 (delta/h)^2 exp(-9) eps w(0) = 2.2e-12 w(0)
    // for eps = 1e-9.
    EXPECT_LT(w.value(delta * (1.0 - 1e-9)), 1e-11 * w.value(0.0));
    EXPECT_GT(w.value(delta * (1.0 - 1e-9)), 0.0);
}

TEST(CoreGaussianKernel, IsNonNegativeAndDecreasing) {
    const GaussianKernel w(0.02);
    double previous = w.value(0.0);
    EXPECT_GT(previous, 0.0);
    for (int k = 1; k <= 2000; ++k) {
        const double r = 1.2 * w.support_radius() * k / 2000.0;
        const double value = w.value(r);
        EXPECT_GE(value, 0.0) << "r = " << r;
        EXPECT_LE(value, previous) << "r = " << r;
        previous = value;
    }
}

TEST(CoreGaussianKernel, ValueSquaredAgreesWithValue) {
    // Same formula through r^2 instead of (r/h)^2: agreement to a few ulps of the peak.
    constexpr double kRoundOff = 1e-13;
    const GaussianKernel w(0.004 * 1.2);
    for (int k = 0; k <= 500; ++k) {
        const double r = 1.1 * w.support_radius() * k / 500.0;
        EXPECT_NEAR(w.value_squared(r * r), w.value(r), kRoundOff * w.value(0.0)) << r;
    }
}

TEST(CoreGaussianKernel, DerivativeAgreesWithFiniteDifferences) {
    // Central differences with step 1e-5 h: truncation ~1e-10, round-off ~1e-11 of the peak
    // slope.
    constexpr double kFiniteDifferenceTolerance = 1e-7;
    const double h = 0.01;
    const GaussianKernel w(h);
    const double step = 1e-5 * h;
    const double peak_slope = std::abs(w.derivative(h / std::sqrt(2.0)));
    for (int k = 1; k < 300; ++k) {
        const double r = (w.support_radius() - 2.0 * step) * k / 300.0;
        const double fd = (w.value(r + step) - w.value(r - step)) / (2.0 * step);
        EXPECT_NEAR(w.derivative(r), fd, kFiniteDifferenceTolerance * peak_slope) << r;
    }
    EXPECT_EQ(w.derivative(0.0), 0.0);
    EXPECT_LT(w.derivative(h), 0.0);
}

TEST(CoreGaussianKernel, LatticeShapeTensorIsIsotropic) {
    // h = 1.2 dx (DESIGN.md §4). For a lattice point M is isotropic by the lattice symmetry;
    // for a point offset from the lattice nothing forces it, and the smooth Gaussian makes it
    // isotropic to about 1e-4. M's diagonal equals the continuum value (1/d) int w r^2 dV and
    // the kernel sum is 1 (discrete partition of unity).
    const double dx = 0.004;
    const GaussianKernel w(1.2 * dx);
    const double continuum = radial_moment(w, 2) / kDim;
    // Measured deviations are <= 5e-4 (diagonal), 1.5e-4 (anisotropy), 5e-5 (sum) in 2D; the
    // tolerances leave a factor of about 2-4 and would catch a wrong h, support or exponent.
    constexpr double kDiagonalTolerance = 1e-3;
    constexpr double kIsotropyTolerance = 5e-4;
    constexpr double kKernelSumTolerance = 2e-4;
    for (const Vec& offset : {Vec(Vec::Zero()), Vec(Vec::Constant(0.5)),
                              Vec(Vec::LinSpaced(0.3, 0.1)), Vec(Vec::LinSpaced(0.37, 0.21))}) {
        const LatticeMoments moments = lattice_moments(w, dx, offset);
        const Mat& m = moments.shape_tensor;
        const double mean_diagonal = m.trace() / kDim;
        EXPECT_NEAR(mean_diagonal, continuum, kDiagonalTolerance * continuum)
            << "offset " << offset.transpose();
        const Mat anisotropy = m - mean_diagonal * Mat::Identity();
        EXPECT_LT(anisotropy.cwiseAbs().maxCoeff(), kIsotropyTolerance * mean_diagonal)
            << "offset " << offset.transpose() << "\n"
            << m;
        EXPECT_NEAR(moments.kernel_sum, 1.0, kKernelSumTolerance)
            << "offset " << offset.transpose();
    }
}

TEST(CoreExpVectorisable, MatchesStdExpOverTheKernelRange) {
    // Range reduction + degree-13 Taylor polynomial: truncation < 5e-18, round-off of the
    // Estrin sum and the reduction 2 ulp (4.3e-16 measured); 6.7e-16 = three ulps.
    constexpr double kRelative = 6.7e-16;
    double worst = 0.0;
    for (int k = 0; k <= 2000000; ++k) {
        const double x = -9.0 * k / 2000000.0;
        const double exact = std::exp(x);
        worst = std::max(worst, std::abs(fsi::core::exp_vectorisable(x) - exact) / exact);
    }
    EXPECT_LT(worst, kRelative);
    EXPECT_EQ(fsi::core::exp_vectorisable(0.0), 1.0);
}

TEST(CoreExpVectorisable, MatchesStdExpOverItsWholeDomain) {
    // The same bound over [-700, 700]: n ln2 is exact for |n| <= 1010 (ln2 split), and 2^n
    // stays a normal number.
    constexpr double kRelative = 6.7e-16;
    double worst = 0.0;
    for (int k = 0; k <= 200000; ++k) {
        const double x = -700.0 + 1400.0 * k / 200000.0;
        const double exact = std::exp(x);
        worst = std::max(worst, std::abs(fsi::core::exp_vectorisable(x) - exact) / exact);
    }
    EXPECT_LT(worst, kRelative);
}

TEST(CoreGaussianKernel, ValueSquaredInSupportAgreesWithValueSquared) {
    // exp_vectorisable and r2 / h^2 as a product: an ulp of exp plus an ulp of the argument
    // (|x| exp(x) <= 1/e), i.e. a few ulps of the peak value.
    constexpr double kRoundOff = 1e-15;
    const GaussianKernel w(0.004 * 1.2);
    const double support2 = w.support_radius() * w.support_radius();
    for (int k = 0; k < 1000; ++k) {
        const double r2 = support2 * k / 1000.0;
        const double exact = w.value_squared(r2);
        EXPECT_NEAR(w.value_squared_in_support(r2), exact, kRoundOff * w.value(0.0)) << r2;
    }
}
