#include "fsi/core/time_loop.hpp"

#include "fsi/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace fsi::core {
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
        throw ConfigError(what.str());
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
        throw SimulationError(what.str());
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
    sum_.assign(particle_count, Vec::Zero());
    duration_ = 0.0;
}

void WindowAverage::reset() {
    for (Vec& v : sum_) {
        v.setZero();
    }
    duration_ = 0.0;
}

void WindowAverage::accumulate(std::span<const Vec> values, double dt) {
    FSI_ASSERT(values.size() == sum_.size());
    for (std::size_t i = 0; i < sum_.size(); ++i) {
        sum_[i] += dt * values[i];
    }
    duration_ += dt;
}

void WindowAverage::average(std::span<Vec> out) const {
    FSI_ASSERT(out.size() == sum_.size());
    const double scale = duration_ > 0.0 ? 1.0 / duration_ : 0.0;
    for (std::size_t i = 0; i < sum_.size(); ++i) {
        out[i] = scale * sum_[i];
    }
}

TimeLoop::TimeLoop(std::string component, double t_begin, double t_end, double output_interval,
                   double probe_interval, bool quiet)
    : t_(t_begin), snapshots_(t_begin, output_interval), probes_(t_begin, probe_interval),
      last_output_t_(t_begin), last_probe_t_(t_begin),
      progress_(std::move(component), t_end, quiet) {}

void TimeLoop::start(Steppable& solver) {
    solver.write_output(t_);
    snapshots_.mark_done(t_);
    last_output_t_ = t_;
    solver.write_probes(t_);
    probes_.mark_done(t_);
    last_probe_t_ = t_;
}

std::int64_t TimeLoop::run_to(Steppable& solver, double t_target, StepRule rule,
                              const std::function<void()>& between_steps) {
    // clip_last: a remainder below this is round-off of the step sums, not a step.
    const double eps = kRoundOff * t_target;
    std::int64_t steps = 0;
    while (!stopped_early_ &&
           (rule == StepRule::split_evenly ? t_ < t_target : t_ < t_target - eps)) {
        double dt = 0.0;
        if (rule == StepRule::split_evenly) {
            dt = next_substep(t_target - t_, solver.stable_time_step());
        } else {
            dt = std::min(solver.stable_time_step(), t_target - t_);
        }
        try {
            solver.advance(t_, dt);
        } catch (const SimulationError&) {
            solver.write_output(t_); // the last good state (the solver restored it)
            throw;
        }
        ++steps;
        ++steps_;
        if (rule == StepRule::split_evenly) {
            t_ = (t_target - t_ <= dt) ? t_target : t_ + dt;
        } else {
            t_ += dt;
        }
        stopped_early_ = solver.done_early(t_);
        if (snapshots_.due(t_)) {
            solver.write_output(t_);
            snapshots_.mark_done(t_);
            last_output_t_ = t_;
        }
        if (probes_.due(t_)) {
            solver.write_probes(t_);
            probes_.mark_done(t_);
            last_probe_t_ = t_;
        }
        progress_.update(t_, steps_);
        if (between_steps) {
            between_steps();
        }
    }
    return steps;
}

void TimeLoop::finish(Steppable& solver) {
    if (t_ > last_probe_t_) {
        solver.write_probes(t_);
        last_probe_t_ = t_;
    }
    if (t_ > last_output_t_) {
        solver.write_output(t_);
        last_output_t_ = t_;
    }
    progress_.finish(t_, steps_);
}

LoopState TimeLoop::state(std::int64_t window) const {
    return LoopState{
        window,         t_,           steps_, snapshots_.next_index(), probes_.next_index(),
        last_output_t_, last_probe_t_};
}

void TimeLoop::restore(const LoopState& state) {
    t_ = state.t;
    steps_ = state.substeps;
    snapshots_.set_next_index(state.next_snapshot);
    probes_.set_next_index(state.next_probe);
    last_output_t_ = state.last_output_t;
    last_probe_t_ = state.last_probe_t;
}

} // namespace fsi::core
