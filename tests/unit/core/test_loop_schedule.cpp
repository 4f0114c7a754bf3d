// core::use_default_loop_schedule: static blocks unless OMP_SCHEDULE says otherwise.
#include "fsi/core/loop_schedule.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <omp.h>

// Without it: static blocks (not libgomp's own default for schedule(runtime), dynamic,1).
TEST(LoopSchedule, DefaultIsStaticBlocksWithoutTheEnvironment) {
    ::unsetenv("OMP_SCHEDULE");
    omp_set_schedule(omp_sched_dynamic, 1);
    EXPECT_TRUE(fsi::core::use_default_loop_schedule());
    omp_sched_t kind;
    int chunk = -1;
    omp_get_schedule(&kind, &chunk);
    EXPECT_EQ(kind, omp_sched_static);
    EXPECT_LE(chunk, 0); // 0 (or below): the default block partition
}

TEST(LoopSchedule, TheEnvironmentsChoiceIsKept) {
    ::setenv("OMP_SCHEDULE", "static", 1);
    omp_set_schedule(omp_sched_guided, 7);
    EXPECT_FALSE(fsi::core::use_default_loop_schedule());
    omp_sched_t kind;
    int chunk = 0;
    omp_get_schedule(&kind, &chunk);
    EXPECT_EQ(kind, omp_sched_guided);
    EXPECT_EQ(chunk, 7);
    ::unsetenv("OMP_SCHEDULE");
}
