#pragma once
// The one time loop of every solver program (docs/architecture.md): a stand-alone run and a
// coupled run advance, write snapshots and probe rows, report progress and write the final
// state through the same TimeLoop; a coupled run is the stand-alone one whose step sizes and
// inputs come from the coupler's windows.
//
// Also the time bookkeeping it uses: the coupling windows, the substeps inside a window, the
// output cadence, and the window average of a per-particle quantity. Part of fsi_base
// (standard library and Eigen only), so that fsi_coupling can use it.

#include "fsi/core/log.hpp"
#include "fsi/core/types.hpp"

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace fsi::core {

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
    void accumulate(std::span<const Vec> values, double dt);
    // Average so far (zero if nothing was accumulated).
    void average(std::span<Vec> out) const;
    double duration() const { return duration_; }

  private:
    std::vector<Vec> sum_;
    double duration_ = 0.0;
};

// What a solver offers the time loop.
class Steppable {
  public:
    virtual ~Steppable() = default;
    // Largest stable step at the current state [s] (a fixed step: that step).
    virtual double stable_time_step() = 0;
    // One step from t to t + dt.
    virtual void advance(double t, double dt) = 0;
    // Snapshot / probe row at time t (the cadence, the start, the end, the last good state).
    virtual void write_output(double t) = 0;
    virtual void write_probes(double t) = 0;
    // After a step that reached t: true ends the run there (a damped static solve that
    // converged); the final output follows.
    virtual bool done_early(double /*t*/) { return false; }
};

// The loop's clock and cadence, stored in a checkpoint so that a restarted loop continues
// exactly.
struct LoopState {
    std::int64_t window = 0;        // the coupling window just finished (coupled runs)
    double t = 0.0;                 // [s]
    std::int64_t substeps = 0;      // steps since the start of the run
    std::int64_t next_snapshot = 0; // Cadence::next_index of the snapshots
    std::int64_t next_probe = 0;    // ... and of the probe rows
    double last_output_t = 0.0;     // [s] time of the last snapshot
    double last_probe_t = 0.0;      // [s] time of the last probe row
};

// How the loop sizes its steps towards a target time:
//   split_evenly - the remaining time split into equal steps no larger than the stable step
//                  (next_substep), landing on the target exactly: coupling windows;
//   clip_last    - the stable step, the last one clipped to the target: a stand-alone run.
enum class StepRule { split_evenly, clip_last };

class TimeLoop {
  public:
    // Snapshots every output_interval, probe rows every probe_interval from t_begin;
    // progress lines on stderr under `component` unless quiet.
    TimeLoop(std::string component, double t_begin, double t_end, double output_interval,
             double probe_interval, bool quiet);

    // The outputs of the initial state.
    void start(Steppable& solver);
    // Steps to t_target by `rule`, with the outputs that fall due and a progress line;
    // `between_steps` runs after every step (a coupled run's heartbeat). On a
    // SimulationError the last good state (the solver restores it) is written before the
    // error propagates. Returns the number of steps; stops early when done_early().
    std::int64_t run_to(Steppable& solver, double t_target, StepRule rule,
                        const std::function<void()>& between_steps = {});
    // The end of the run: the probe row and snapshot of the final state unless written at
    // this time already, and the last progress line.
    void finish(Steppable& solver);

    double time() const { return t_; }
    std::int64_t steps() const { return steps_; }
    bool stopped_early() const { return stopped_early_; }
    // Set the clock (a coupled window starts at the coupler's time).
    void set_time(double t) { t_ = t; }
    LoopState state(std::int64_t window) const;
    void restore(const LoopState& state);

  private:
    double t_;
    std::int64_t steps_ = 0;
    Cadence snapshots_;
    Cadence probes_;
    double last_output_t_;
    double last_probe_t_;
    bool stopped_early_ = false;
    Progress progress_;
};

} // namespace fsi::core
