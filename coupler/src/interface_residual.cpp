#include "fsi/coupler/interface_residual.hpp"

#include "fsi/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace fsi::coupler {

using core::Vec;

void prediction_residual(std::span<const Vec> x, std::span<const Vec> v, std::span<const Vec> a,
                         std::span<const Vec> x_end, double dt, std::span<Vec> r) {
    FSI_ASSERT(x.size() == x_end.size() && v.size() == x_end.size() && a.size() == x_end.size() &&
               r.size() == x_end.size());
    for (std::size_t i = 0; i < x_end.size(); ++i) {
        r[i] = (x_end[i] - x[i]) - (v[i] * dt + a[i] * (0.5 * dt * dt));
    }
}

double residual_norm(std::span<const Vec> r) {
    double sum = 0.0;
    for (const Vec& ri : r) { // fixed order: deterministic
        sum += ri.squaredNorm();
    }
    return std::sqrt(sum);
}

double residual_cosine(std::span<const Vec> r, std::span<const Vec> s) {
    FSI_ASSERT(r.size() == s.size());
    double dot = 0.0;
    for (std::size_t i = 0; i < r.size(); ++i) {
        dot += r[i].dot(s[i]);
    }
    const double norms = residual_norm(r) * residual_norm(s);
    return norms > 0.0 ? dot / norms : 0.0;
}

AmplificationEstimate::AmplificationEstimate(std::int64_t windows)
    : log_(static_cast<std::size_t>(std::max<std::int64_t>(windows, 1)), 0.0) {}

void AmplificationEstimate::push(double norm, double cosine) {
    const bool alternating =
        pushed_ > 0 && previous_ > 0.0 && norm > 0.0 && cosine < -kAlternationCosine;
    if (alternating) {
        log_[static_cast<std::size_t>(streak_) % log_.size()] = std::log(norm / previous_);
        ++streak_;
    } else {
        streak_ = 0;
    }
    previous_ = norm;
    ++pushed_;
}

double AmplificationEstimate::factor() const {
    if (streak_ < windows()) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    // The ring holds exactly the last `windows` entries of the streak; summed in ring order.
    const double sum = std::accumulate(log_.begin(), log_.end(), 0.0);
    return std::exp(sum / static_cast<double>(log_.size()));
}

void InterfaceResidualMonitor::start(const coupling::InterfaceData& solid) {
    x_ = solid.positions;
    v_ = solid.velocities;
    a_ = solid.accelerations;
    r_.assign(x_.size(), Vec::Zero());
    r_prev_.assign(x_.size(), Vec::Zero());
}

void InterfaceResidualMonitor::end_window(const coupling::InterfaceData& solid, double dt) {
    const std::size_t n = x_.size();
    if (solid.positions.size() != n || solid.velocities.size() != n ||
        solid.accelerations.size() != n) {
        throw coupling::CouplingError("interface residual: the solid data of a window does not "
                                      "have the size of the initial data (" +
                                      std::to_string(n) + " particles)");
    }
    std::swap(r_, r_prev_);
    prediction_residual(x_, v_, a_, solid.positions, dt, r_);
    norm_ = residual_norm(r_);
    cosine_ = residual_cosine(r_, r_prev_);
    estimate_.push(norm_, cosine_);
    double step = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        step += (solid.positions[i] - x_[i]).squaredNorm();
    }
    step_ = std::sqrt(step);
    // Same sizes every window: these copies reuse the buffers.
    std::copy(solid.positions.begin(), solid.positions.end(), x_.begin());
    std::copy(solid.velocities.begin(), solid.velocities.end(), v_.begin());
    std::copy(solid.accelerations.begin(), solid.accelerations.end(), a_.begin());
}

} // namespace fsi::coupler
