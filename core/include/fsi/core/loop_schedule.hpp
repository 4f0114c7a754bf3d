#pragma once
// The OpenMP schedule of the particle loops. The fluid's loops are per-particle gathers
// written as `schedule(runtime)`: every row's sum is the same whichever thread computes it, so
// the schedule changes the speed and never a bit of the results.
//
// Static blocks (one per thread) are fastest only while every thread runs all the time. On a
// shared machine a thread that the operating system deschedules holds up every barrier of the
// step (about 30) until its block is done; with dynamic chunks the other thread takes the
// rest of the loop meanwhile (docs/performance.md, threads: the same run took 123-160 s with
// static blocks and 65-97 s with dynamic chunks of 128 under the same other load).

namespace fsi::core {

// Rows per chunk of the default schedule.
inline constexpr int kLoopChunk = 128;

// Sets the run-time schedule of the calling thread's later parallel loops to dynamic chunks
// of kLoopChunk rows, unless the environment sets OMP_SCHEDULE (then that one is kept: e.g.
// OMP_SCHEDULE=static for one block per thread). Returns whether it set it.
bool use_default_loop_schedule();

} // namespace fsi::core
