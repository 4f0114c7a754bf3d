#pragma once
// The OpenMP schedule of the fluid's particle loops. They are per-particle gathers written as
// `schedule(runtime)`: every row's sum is the same whichever thread computes it, so the
// schedule changes the speed and never a bit of the results.
//
// Default: static blocks, one per thread, the same rows for a thread in every loop of a step,
// so each thread finds the rows' data of the previous loop in its own core's cache. That is
// the fastest while every thread runs all the time. On a machine shared with other jobs, a
// thread that the operating system deschedules holds up each of the step's ~30 barriers until
// its block is done; dynamic chunks (OMP_SCHEDULE=dynamic,128) let the other thread take the
// rest of the loop meanwhile. Measured (docs/performance.md, threads): the 1 m x 2 m dam break,
// 2 threads, on the quiet machine static 32.7 s against dynamic,128 47.2 s; under other load
// static 123-160 s against dynamic,128 65-97 s.

namespace fsi::core {

// Sets the run-time schedule of the calling thread's later parallel loops to static blocks,
// unless the environment sets OMP_SCHEDULE (then that one is kept, e.g. dynamic,128 on a
// shared machine). Returns whether it set it.
bool use_default_loop_schedule();

} // namespace fsi::core
