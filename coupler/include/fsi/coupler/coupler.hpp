#pragma once
// The coupler process: binds one ROUTER endpoint, accepts one fluid and one solid
// participant (Hello -> Welcome/Reject), then owns the clock of the run and drives the
// explicit schemes window by window (docs/coupling.md):
//
//   serial   window n: fluid advances on the solid state at t_{n-1} -> its window-averaged
//            forces -> solid advances on them -> solid state at t_n
//   parallel window n: both advance at once, the fluid on the solid state at t_{n-1}, the
//            solid on the fluid forces of window n-1
//
// Every receive has a deadline: a peer silent for longer than [coupling] timeout aborts the
// run with a message naming it and the window. Any failure sends Abort to every connected
// participant before run() throws.

#include "fsi/coupler/coupler_settings.hpp"

#include <csignal>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>

namespace fsi::coupler {

struct CouplerOptions {
    std::string bind_endpoint;        // tcp://*:5555, ipc:///tmp/x/coupler.ipc
    std::filesystem::path output_dir; // windows.csv goes here (empty: no file)
    bool quiet = false;
    // tcp:// only: CURVE with the keys of this directory (coupling/curve_keys.hpp); empty =
    // not encrypted.
    std::filesystem::path keys_dir;
    // --record FILE: the exchange with the solid, replayable by the conformance kit
    // (fsi_conform --replay FILE); empty: none.
    std::filesystem::path record_file;
    // Messages larger than this are refused by ZeroMQ before they are allocated (0: any).
    std::int64_t max_message_bytes = 0;
    // Set asynchronously (signal handler) to stop the run: peers get an Abort.
    const volatile std::sig_atomic_t* stop_requested = nullptr;
    // Restart from the last complete checkpoint of the run whose coupler output is in this
    // directory (= output_dir); empty: a fresh run. docs/coupling.md "Checkpoint and restart".
    std::filesystem::path restart;
    // The resolved configuration of this run, stored in every checkpoint and compared on a
    // restart (a checkpoint of another case is refused naming the first differing key).
    std::string resolved_config;
};

struct CouplerSummary {
    std::int64_t windows = 0;
    std::int64_t fluid_substeps = 0;
    std::int64_t solid_substeps = 0;
    double fluid_wall_seconds = 0.0; // time the fluid spent advancing, summed over windows
    double solid_wall_seconds = 0.0; // same for the solid
    double wall_seconds = 0.0;       // windows 1..N as seen by the coupler (excl. handshake)
    // Compute time on the critical path: serial scheme fluid + solid per window (they
    // alternate), parallel scheme max(fluid, solid) per window (they overlap).
    double critical_compute_seconds = 0.0;
    // Largest max(work on the solid, energy created by the interface) / the fluid's available
    // energy over the windows (NaN if the fluid announced none; docs/coupling.md).
    double max_energy_ratio = std::numeric_limits<double>::quiet_NaN();
    // Largest amplification factor of the alternating interface residual (NaN if it never
    // alternated for coupling.residual_windows windows; interface_residual.hpp).
    double max_amplification = std::numeric_limits<double>::quiet_NaN();
    // Coupling overhead = wall_seconds - critical_compute_seconds: messages, data copies,
    // polling and scheduling between the windows (docs/performance.md).
    [[nodiscard]] double overhead_seconds() const {
        return wall_seconds - critical_compute_seconds;
    }
    [[nodiscard]] double overhead_fraction() const {
        return wall_seconds > 0.0 ? overhead_seconds() / wall_seconds : 0.0;
    }
    // Checkpoint and restart: archive(name, member) for every member (core checkpoint file).
    template <class Archive> void archive(Archive& a) {
        a("summary.windows", windows);
        a("summary.fluid_substeps", fluid_substeps);
        a("summary.solid_substeps", solid_substeps);
        a("summary.fluid_wall_seconds", fluid_wall_seconds);
        a("summary.solid_wall_seconds", solid_wall_seconds);
        a("summary.wall_seconds", wall_seconds);
        a("summary.critical_compute_seconds", critical_compute_seconds);
        a("summary.max_energy_ratio", max_energy_ratio);
        a("summary.max_amplification", max_amplification);
    }
};

class Coupler {
  public:
    Coupler(CouplerSettings settings, CouplerOptions options);
    ~Coupler();
    Coupler(const Coupler&) = delete;
    Coupler& operator=(const Coupler&) = delete;

    // Runs handshake, windows and shutdown. Throws CouplingError (after aborting the peers).
    CouplerSummary run();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace fsi::coupler
