#pragma once
// Time bookkeeping of a coupled run: the coupling windows, the substeps inside a window, the
// output cadence, and the window average of a per-particle quantity.

#include "fsi/core/types.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace fsi::coupling {

// Windows of size `window_size` from t_begin to t_end. Window n (1 <= n <= count()) covers
// [begin(n), end(n)]; all windows have the nominal size except possibly the last, which is
// shortened to land on t_end exactly (a remainder below 1e-9 windows is absorbed into the
// previous window instead of making a sliver).
class WindowSchedule {
  public:
    WindowSchedule(double t_begin, double t_end, double window_size);
    std::int64_t count() const { return count_; }
    double begin(std::int64_t window) const;
    double end(std::int64_t window) const;
    double size(std::int64_t window) const { return end(window) - begin(window); }

  private:
    double t_begin_, t_end_, window_size_;
    std::int64_t count_;
};

// Size of the next substep when `remaining` time is left in the window and the solver's
// stable step is `stable_step`: the remaining time split into ceil(remaining / stable_step)
// equal parts, so that the window end is hit without a tiny last step and no substep exceeds
// the stable step. Returns `remaining` when it is within round-off of one stable step.
double next_substep(double remaining, double stable_step);

// Fixed-cadence events (snapshots, probe rows): due() after a step reaching time t tells
// whether an event time t_k = t_begin + k * interval with t_k <= t (+ round-off) has passed
// since the last one; mark_done() moves past every such t_k.
class Cadence {
  public:
    Cadence(double t_begin, double interval);
    bool due(double t) const;
    void mark_done(double t);
    // Index of the next event time (checkpoint and restart of a run).
    std::int64_t next_index() const { return next_index_; }
    void set_next_index(std::int64_t index) { next_index_ = index; }

  private:
    double t_begin_, interval_;
    std::int64_t next_index_ = 0;
};

// Time average of a per-particle vector quantity over a window: (1/T) sum_k f_k dt_k with
// T = sum_k dt_k. Storage is sized once (no allocation per step).
class WindowAverage {
  public:
    explicit WindowAverage(std::size_t particle_count = 0);
    void resize(std::size_t particle_count);
    void reset();
    void accumulate(std::span<const core::Vec> values, double dt);
    // Average so far (zero if nothing was accumulated).
    void average(std::span<core::Vec> out) const;
    double duration() const { return duration_; }

  private:
    std::vector<core::Vec> sum_;
    double duration_ = 0.0;
};

} // namespace fsi::coupling
