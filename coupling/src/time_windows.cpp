#include "fsi/coupling/time_windows.hpp"

#include "fsi/core/error.hpp"

#include <cmath>
#include <sstream>

namespace fsi::coupling {
namespace {
// Fraction of a window (or step) below which a remainder counts as round-off.
constexpr double kRoundOff = 1e-9;
} // namespace

WindowSchedule::WindowSchedule(double t_begin, double t_end, double window_size)
    : t_begin_(t_begin), t_end_(t_end), window_size_(window_size) {
    if (!(window_size > 0.0) || !std::isfinite(window_size) || !(t_end > t_begin)) {
        std::ostringstream what;
        what << "invalid coupling windows: window = " << window_size << " s from t = " << t_begin
             << " s to " << t_end << " s";
        throw core::ConfigError(what.str());
    }
    const double windows = (t_end - t_begin) / window_size;
    count_ = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(windows - kRoundOff)));
}

double WindowSchedule::begin(std::int64_t window) const {
    FSI_ASSERT(window >= 1 && window <= count_);
    return t_begin_ + static_cast<double>(window - 1) * window_size_;
}

double WindowSchedule::end(std::int64_t window) const {
    FSI_ASSERT(window >= 1 && window <= count_);
    if (window == count_) {
        return t_end_;
    }
    return t_begin_ + static_cast<double>(window) * window_size_;
}

double next_substep(double remaining, double stable_step) {
    if (!(stable_step > 0.0) || !std::isfinite(stable_step)) {
        std::ostringstream what;
        what << "the solver reported an unusable stable time step " << stable_step << " s";
        throw core::SimulationError(what.str());
    }
    if (remaining <= stable_step * (1.0 + kRoundOff)) {
        return remaining;
    }
    const double parts = std::ceil(remaining / stable_step - kRoundOff);
    return remaining / parts;
}

Cadence::Cadence(double t_begin, double interval) : t_begin_(t_begin), interval_(interval) {}

bool Cadence::due(double t) const {
    if (!(interval_ > 0.0)) {
        return false;
    }
    const double next = t_begin_ + static_cast<double>(next_index_) * interval_;
    return t >= next - kRoundOff * interval_;
}

void Cadence::mark_done(double t) {
    if (!(interval_ > 0.0)) {
        return;
    }
    while (due(t)) {
        ++next_index_;
    }
}

WindowAverage::WindowAverage(std::size_t particle_count) {
    resize(particle_count);
}

void WindowAverage::resize(std::size_t particle_count) {
    sum_.assign(particle_count, core::Vec::Zero());
    duration_ = 0.0;
}

void WindowAverage::reset() {
    for (core::Vec& v : sum_) {
        v.setZero();
    }
    duration_ = 0.0;
}

void WindowAverage::accumulate(std::span<const core::Vec> values, double dt) {
    FSI_ASSERT(values.size() == sum_.size());
    for (std::size_t i = 0; i < sum_.size(); ++i) {
        sum_[i] += dt * values[i];
    }
    duration_ += dt;
}

void WindowAverage::average(std::span<core::Vec> out) const {
    FSI_ASSERT(out.size() == sum_.size());
    const double scale = duration_ > 0.0 ? 1.0 / duration_ : 0.0;
    for (std::size_t i = 0; i < sum_.size(); ++i) {
        out[i] = scale * sum_[i];
    }
}

} // namespace fsi::coupling
