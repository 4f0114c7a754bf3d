// Windows, substeps, output cadence and window averages of the coupled time loop.
#include "fsi/coupling/time_windows.hpp"

#include "fsi/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>

using fsi::core::Vec;
using namespace fsi::coupling;

namespace {
// Round-off allowed on sums of a few thousand steps of size ~1e-4.
constexpr double kTimeTolerance = 1e-15;
} // namespace

TEST(CouplingWindowSchedule, ExactMultipleGivesEqualWindowsEndingOnTEnd) {
    // 0.01 / 1e-3 is 10.000000000000002 in floating point: still 10 windows.
    const WindowSchedule schedule(0.0, 0.01, 1e-3);
    ASSERT_EQ(schedule.count(), 10);
    EXPECT_EQ(schedule.end(10), 0.01);
    for (std::int64_t n = 1; n < schedule.count(); ++n) {
        EXPECT_EQ(schedule.end(n), schedule.begin(n + 1));
        EXPECT_NEAR(schedule.size(n), 1e-3, kTimeTolerance);
    }
}

TEST(CouplingWindowSchedule, RemainderBecomesAShorterLastWindow) {
    const WindowSchedule schedule(0.0, 1.0, 0.3);
    ASSERT_EQ(schedule.count(), 4);
    EXPECT_EQ(schedule.end(4), 1.0);
    EXPECT_NEAR(schedule.size(4), 0.1, 1e-12);
}

TEST(CouplingWindowSchedule, NonPositiveWindowIsAConfigError) {
    EXPECT_THROW(WindowSchedule(0.0, 1.0, 0.0), fsi::core::ConfigError);
    EXPECT_THROW(WindowSchedule(0.0, 1.0, -1.0), fsi::core::ConfigError);
    EXPECT_THROW(WindowSchedule(1.0, 1.0, 0.1), fsi::core::ConfigError);
}

TEST(CouplingSubsteps, EqualSubstepsLandOnTheWindowEndWithinTheStableStep) {
    const double window = 1e-3;
    const double stable = 3e-4;
    double t = 0.0;
    int count = 0;
    while (t < window) {
        const double dt = next_substep(window - t, stable);
        EXPECT_LE(dt, stable);
        EXPECT_GT(dt, 0.2 * stable); // no sliver steps
        t = (window - t <= dt) ? window : t + dt;
        ++count;
    }
    EXPECT_EQ(count, 4); // ceil(1e-3 / 3e-4)
    EXPECT_EQ(t, window);
}

TEST(CouplingSubsteps, StableStepLargerThanTheWindowTakesOneStep) {
    EXPECT_EQ(next_substep(1e-3, 1.0), 1e-3);
}

TEST(CouplingSubsteps, UnusableStableStepIsASimulationError) {
    EXPECT_THROW(next_substep(1e-3, 0.0), fsi::core::SimulationError);
    EXPECT_THROW(next_substep(1e-3, std::nan("")), fsi::core::SimulationError);
    EXPECT_THROW(next_substep(1e-3, INFINITY), fsi::core::SimulationError);
}

TEST(CouplingCadence, FiresOncePerIntervalAndCatchesUpAfterALongStep) {
    Cadence cadence(0.0, 0.1);
    EXPECT_TRUE(cadence.due(0.0));
    cadence.mark_done(0.0);
    EXPECT_FALSE(cadence.due(0.05));
    EXPECT_TRUE(cadence.due(0.1 - 1e-14)); // round-off of summed steps still counts
    cadence.mark_done(0.1);
    EXPECT_FALSE(cadence.due(0.15));
    cadence.mark_done(0.35); // a step over 0.2 and 0.3: one event, then the next is 0.4
    EXPECT_FALSE(cadence.due(0.39));
    EXPECT_TRUE(cadence.due(0.4));
}

TEST(CouplingWindowAverage, LinearSignalSampledAtMidpointsAveragesToTheWindowMidpoint) {
    // f(t) = a + b t over [0, T] in unequal steps: the average is f(T/2).
    WindowAverage average(2);
    const double a = 3.0;
    const double b = -40.0;
    const double steps[] = {1e-4, 3e-4, 2.5e-4, 3.5e-4};
    double t = 0.0;
    std::vector<Vec> value(2);
    for (double dt : steps) {
        const double f = a + b * (t + 0.5 * dt);
        value[0] = Vec::Constant(f);
        value[1] = Vec::Constant(-2.0 * f);
        average.accumulate(value, dt);
        t += dt;
    }
    std::vector<Vec> out(2);
    average.average(out);
    const double expected = a + b * 0.5 * t;
    EXPECT_NEAR(out[0][0], expected, 1e-14);
    EXPECT_NEAR(out[1][0], -2.0 * expected, 1e-14);
    EXPECT_NEAR(average.duration(), t, kTimeTolerance);
    average.reset();
    average.average(out);
    EXPECT_EQ(out[0][0], 0.0);
    EXPECT_EQ(average.duration(), 0.0);
}
