// The one time loop (fsi/core/time_loop.hpp): the same cadence of snapshots and probe rows
// for a stand-alone run (clip_last) and a coupled run (split_evenly over windows), the final
// state written once, an early stop, and the last good state written on a failure.
#include "fsi/core/error.hpp"
#include "fsi/core/time_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace fsi::core;

namespace {

// A solver with a fixed stable step that records what the loop asks of it.
class Recorder final : public Steppable {
  public:
    explicit Recorder(double stable_step) : stable_step_(stable_step) {}
    double stable_time_step() override { return stable_step_; }
    void advance(double t, double dt) override {
        if (fail_at_step >= 0 && steps == fail_at_step) {
            throw SimulationError("recorder: failed at t = " + std::to_string(t));
        }
        EXPECT_LE(dt, stable_step_ * (1.0 + 1e-12));
        clock += dt;
        ++steps;
    }
    void write_output(double t) override { outputs.push_back(t); }
    void write_probes(double t) override { probes.push_back(t); }
    bool done_early(double t) override { return stop_at > 0.0 && t >= stop_at; }

    double clock = 0.0;
    int steps = 0;
    int fail_at_step = -1;
    double stop_at = 0.0;
    std::vector<double> outputs, probes;

  private:
    double stable_step_;
};

// Every event time t_k = k * interval (0 <= t_k <= t_end) appears once, within one step
// after t_k, and the final state appears at t_end.
void expect_cadence(const std::vector<double>& times, double interval, double t_end, double step) {
    ASSERT_FALSE(times.empty());
    EXPECT_EQ(times.front(), 0.0);
    const auto events = static_cast<int>(std::floor(t_end / interval + 1e-9));
    std::size_t next = 1;
    for (int k = 1; k <= events; ++k) {
        ASSERT_LT(next, times.size()) << "event " << k << " missing";
        EXPECT_GE(times[next], k * interval - 1e-12) << "event " << k;
        EXPECT_LT(times[next], k * interval + step) << "event " << k;
        ++next;
    }
    if (next < times.size()) {
        EXPECT_NEAR(times[next], t_end, 1e-12); // the final state, off the cadence
        ++next;
    }
    EXPECT_EQ(next, times.size()) << "an event was written twice";
    EXPECT_NEAR(times.back(), t_end, 1e-12);
}

} // namespace

TEST(TimeLoop, StandAloneAndCoupledRunsWriteTheSameCadence) {
    const double t_end = 0.1;
    const double output = 0.02;
    const double probe = 0.0075; // not a divisor of t_end: the final row is off the cadence
    const double step = 7e-4;

    Recorder alone(step);
    TimeLoop loop_alone("test", 0.0, t_end, output, probe, true);
    loop_alone.start(alone);
    loop_alone.run_to(alone, t_end, StepRule::clip_last);
    loop_alone.finish(alone);

    Recorder coupled(step);
    TimeLoop loop_coupled("test", 0.0, t_end, output, probe, true);
    loop_coupled.start(coupled);
    const WindowSchedule windows(0.0, t_end, 0.003);
    for (std::int64_t n = 1; n <= windows.count(); ++n) {
        loop_coupled.set_time(windows.begin(n));
        loop_coupled.run_to(coupled, windows.end(n), StepRule::split_evenly);
    }
    loop_coupled.finish(coupled);

    expect_cadence(alone.outputs, output, t_end, step);
    expect_cadence(alone.probes, probe, t_end, step);
    expect_cadence(coupled.outputs, output, t_end, step);
    expect_cadence(coupled.probes, probe, t_end, step);
    ASSERT_EQ(alone.outputs.size(), coupled.outputs.size());
    ASSERT_EQ(alone.probes.size(), coupled.probes.size());
    EXPECT_NEAR(alone.clock, t_end, 1e-12);
    EXPECT_EQ(loop_coupled.time(), t_end); // windows land on t_end exactly
}

TEST(TimeLoop, EarlyStopWritesTheFinalStateOnce) {
    Recorder solver(1e-3);
    solver.stop_at = 0.0105;
    TimeLoop loop("test", 0.0, 1.0, 0.01, 0.01, true);
    loop.start(solver);
    loop.run_to(solver, 1.0, StepRule::clip_last);
    loop.finish(solver);
    EXPECT_TRUE(loop.stopped_early());
    EXPECT_EQ(solver.steps, 11);
    ASSERT_EQ(solver.outputs.size(), 3u); // 0, 0.01, the stop at 0.011
    EXPECT_NEAR(solver.outputs.back(), 0.011, 1e-12);
    EXPECT_NEAR(solver.probes.back(), 0.011, 1e-12);
}

TEST(TimeLoop, FailureWritesTheLastGoodStateAndPropagates) {
    Recorder solver(1e-3);
    solver.fail_at_step = 5;
    TimeLoop loop("test", 0.0, 1.0, 0.5, 0.5, true);
    loop.start(solver);
    EXPECT_THROW(loop.run_to(solver, 1.0, StepRule::clip_last), SimulationError);
    ASSERT_EQ(solver.outputs.size(), 2u);
    EXPECT_NEAR(solver.outputs.back(), 0.005, 1e-12);
}

TEST(TimeLoop, StateRoundTripsThroughACheckpoint) {
    Recorder solver(1e-3);
    TimeLoop loop("test", 0.0, 1.0, 0.01, 0.004, true);
    loop.start(solver);
    loop.run_to(solver, 0.0105, StepRule::split_evenly);
    const LoopState state = loop.state(7);
    TimeLoop again("test", 0.0, 1.0, 0.01, 0.004, true);
    again.restore(state);
    EXPECT_EQ(again.state(7).t, state.t);
    EXPECT_EQ(again.state(7).substeps, state.substeps);
    EXPECT_EQ(again.state(7).next_snapshot, state.next_snapshot);
    EXPECT_EQ(again.state(7).next_probe, state.next_probe);
    EXPECT_EQ(state.window, 7);
}
