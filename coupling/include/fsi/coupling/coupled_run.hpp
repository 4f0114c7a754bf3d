#pragma once
// The coupled time loop, written once for every solver (STYLE.md rule 3):
//
//   connect (Hello -> Welcome), initialize, the solid: send its InterfaceDefinition
//   (describe()); write output at t_begin, send the initial data (window 0); then for each
//   instruction of the coupler:
//     AdvanceRequest(window n): read_interface, substeps to the window end (output at the
//       case cadence, heartbeats between substeps), write_interface, send Advanced(n)
//     Checkpoint: checkpoint() / restore()
//     Finish: final output, return
//
// Any exception (solver failure, lost coupler, Abort from the coupler) is reported to the
// coupler with an Abort before it propagates, so the other participant stops as well.

#include "fsi/coupling/solver_adapter.hpp"

#include <cstdint>
#include <filesystem>
#include <string>

namespace fsi::coupling {

struct CoupledRunOptions {
    std::string endpoint; // the coupler's endpoint (the --coupler option)
    Role role = Role::fluid;
    std::string solver_name;       // "fluid_solver", "solid_solver", "fake_solid", ...
    bool quiet = false;            // no progress lines
    double connect_timeout = 60.0; // [s] to wait for the Welcome
    std::uint32_t protocol_version = kProtocolVersion; // announced (tests of the check)
    int dim = core::kDim;                              // announced (tests of the check)
    std::filesystem::path keys_dir = {}; // tcp://: CURVE keys (curve_keys.hpp); empty: none
};

struct CoupledRunSummary {
    std::int64_t windows = 0;
    std::int64_t substeps = 0;
    double t_end = 0.0;
    double compute_seconds = 0.0; // [s] wall time advancing windows (read, substeps, output, write)
    double wait_seconds = 0.0; // [s] wall time blocked on the coupler (receive) after the Welcome
};

CoupledRunSummary run_coupled(SolverAdapter& adapter, const CoupledRunOptions& options);

} // namespace fsi::coupling
