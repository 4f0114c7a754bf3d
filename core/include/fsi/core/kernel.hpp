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

#include <cmath>
#include <numbers>

namespace fsi::core {

class GaussianKernel {
  public:
    // smoothing_length h [m]; support_factor q = delta / h (paper: 3).
    GaussianKernel(double smoothing_length, double support_factor = 3.0)
        : h_(smoothing_length), q_(support_factor), support_(support_factor * smoothing_length),
          offset_(std::exp(-support_factor * support_factor)) {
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
    double alpha_ = 0.0;
};

} // namespace fsi::core
