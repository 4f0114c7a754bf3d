#pragma once
// Gaussian kernel of the paper, Eqs. (2-17)/(2-18):
//   w(r, h) = alpha_d * (exp(-(r/h)^2) - C),   r <= delta,  C = exp(-9) for delta = 3h,
//   alpha_d = 1 / (h^d pi^(d/2) (1 - 10 exp(-9)))          (2D normalisation, d = 2).
// The constant C makes w vanish at the support radius delta. For a support factor other
// than 3 we use C = exp(-(delta/h)^2) and the matching 2D normalisation
//   alpha_2 = 1 / (pi h^2 (1 - (1 + (delta/h)^2) exp(-(delta/h)^2))),
// which reduces to (2-18) for delta = 3h. In 3D the normalisation is computed numerically
// from the same condition (integral of w over the support = 1).
// h is typically 1.2 dx (DESIGN.md §4).

#include "fsi/core/types.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace fsi::core {

// exp(x) without a libm call or a branch, so that loops over it vectorise (SSE2 in the
// portable build, AVX2/AVX-512 with FSI_NATIVE): x = n ln2 + r with n = round(x / ln2)
// (|r| <= ln2 / 2, ln2 split in two parts so that n ln2 is exact), exp(r) by its Taylor
// polynomial of degree 13 (truncation < 5e-18 relative) by Estrin's scheme, 2^n added to the
// exponent bits.
// Valid for x in [-700, 700] (the result stays a normal number; outside, the exponent bits
// overflow and the result is meaningless): no clamp, because a comparison is a branch to GCC
// under the default -ftrapping-math and stops the vectorisation. Max relative error against
// std::exp: 4.4e-16 (2 ulp) over [-9, 0], the Gaussian kernel's range, and over [-700, 700]
// (CoreExpVectorisable tests). Needs round-to-nearest and no -ffast-math (the
// shifter trick).
inline double exp_vectorisable(double x) {
    constexpr double kLog2e = 1.4426950408889634074;
    constexpr double kLn2Hi = 6.93147180369123816490e-01; // ln 2 with 32 low zero bits
    constexpr double kLn2Lo = 1.90821492927058770002e-10; // ln 2 - kLn2Hi
    constexpr double kShifter = 0x1.8p52;                 // x + kShifter rounds x to an integer
    const double t = x * kLog2e + kShifter;
    const double n = t - kShifter;
    const double r = (x - n * kLn2Hi) - n * kLn2Lo;
    // Estrin's scheme (depth 4 instead of Horner's 13 dependent multiply-adds), c_k = 1/k!.
    const double r2 = r * r;
    const double r4 = r2 * r2;
    const double r8 = r4 * r4;
    const double p01 = 1.0 + r;
    const double p23 = 0.5 + r * (1.0 / 6.0);
    const double p45 = 1.0 / 24.0 + r * (1.0 / 120.0);
    const double p67 = 1.0 / 720.0 + r * (1.0 / 5040.0);
    const double p89 = 1.0 / 40320.0 + r * (1.0 / 362880.0);
    const double p1011 = 1.0 / 3628800.0 + r * (1.0 / 39916800.0);
    const double p1213 = 1.0 / 479001600.0 + r * (1.0 / 6227020800.0);
    const double p03 = p01 + r2 * p23;
    const double p47 = p45 + r2 * p67;
    const double p811 = p89 + r2 * p1011;
    const double p07 = p03 + r4 * p47;
    const double p813 = p811 + r4 * p1213;
    const double p = p07 + r8 * p813;
    // The low bits of t hold n (two's complement): shifted into the exponent field they
    // multiply p (in [0.7, 1.5]) by 2^n.
    const std::uint64_t scale = std::bit_cast<std::uint64_t>(t) << 52;
    return std::bit_cast<double>(std::bit_cast<std::uint64_t>(p) + scale);
}

class GaussianKernel {
  public:
    // smoothing_length h [m]; support_factor q = delta / h (paper: 3).
    GaussianKernel(double smoothing_length, double support_factor = 3.0)
        : h_(smoothing_length), q_(support_factor), support_(support_factor * smoothing_length),
          offset_(std::exp(-support_factor * support_factor)),
          inverse_h2_(1.0 / (smoothing_length * smoothing_length)) {
        const double q2 = q_ * q_;
        if constexpr (kDim == 2) {
            alpha_ = 1.0 / (std::numbers::pi * h_ * h_ * (1.0 - (1.0 + q2) * offset_));
        } else {
            // integral_0^{q h} 4 pi r^2 (exp(-(r/h)^2) - C) dr
            const double sqrt_pi = std::sqrt(std::numbers::pi);
            const double gauss = 4.0 * std::numbers::pi * h_ * h_ * h_ *
                                 (sqrt_pi / 4.0 * std::erf(q_) - q_ / 2.0 * offset_);
            const double constant = 4.0 / 3.0 * std::numbers::pi * std::pow(q_ * h_, 3) * offset_;
            alpha_ = 1.0 / (gauss - constant);
        }
    }

    double smoothing_length() const { return h_; }
    double support_radius() const { return support_; }

    // w(r); zero outside the support.
    double value(double r) const {
        if (r >= support_) {
            return 0.0;
        }
        const double s = r / h_;
        return alpha_ * (std::exp(-s * s) - offset_);
    }
    // w from the squared distance (avoids a sqrt in pair loops).
    double value_squared(double r2) const {
        if (r2 >= support_ * support_) {
            return 0.0;
        }
        return alpha_ * (std::exp(-r2 / (h_ * h_)) - offset_);
    }
    // w from a squared distance inside the support (0 <= r2 < support^2, not checked: no
    // branch, so that loops over it vectorise), with exp_vectorisable; equal to
    // value_squared within a few ulp.
    double value_squared_in_support(double r2) const {
        return alpha_ * (exp_vectorisable(-r2 * inverse_h2_) - offset_);
    }
    // alpha c, the constant subtracted to make w vanish at the support: w + alpha c is the
    // untruncated Gaussian alpha exp(-r^2/h^2), so dw/dr = -(2 r / h^2) (w + alpha c).
    double truncation() const { return alpha_ * offset_; }
    // dw/dr (used by the textbook-SPH comparison operators).
    double derivative(double r) const {
        if (r >= support_) {
            return 0.0;
        }
        const double s = r / h_;
        return -2.0 * alpha_ * s / h_ * std::exp(-s * s);
    }

  private:
    double h_;
    double q_;
    double support_;
    double offset_;
    double inverse_h2_;
    double alpha_ = 0.0;
};

} // namespace fsi::core
