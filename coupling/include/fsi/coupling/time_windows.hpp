#pragma once
// The coupling windows, substeps, output cadence and window averages are the time loop's
// bookkeeping, shared with stand-alone runs: fsi/core/time_loop.hpp. These names keep the
// coupling code's spelling.

#include "fsi/core/time_loop.hpp"

namespace fsi::coupling {

using core::Cadence;
using core::next_substep;
using core::WindowAverage;
using core::WindowSchedule;

} // namespace fsi::coupling
