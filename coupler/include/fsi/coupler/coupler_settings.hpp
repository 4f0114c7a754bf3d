#pragma once
// What the coupler reads from a case file: [case] (times, cadences) and the whole
// [coupling] table, which belongs to the coupler alone (docs/coupling.md):
//
//   [coupling]
//   window = 1e-3             # [s] coupling window (both solvers subcycle inside it)
//   scheme = "serial"         # "serial" (staggered) | "parallel" (explicit, lagged data)
//   timeout = 30.0            # [s] silence after which a peer counts as lost
//   heartbeat_interval = 1.0  # [s] a silent side sends a Heartbeat this often (< timeout)
//   energy_check = true       # stop a run whose interface creates energy (docs/coupling.md)
//   energy_factor = 1.0       # [-] ... beyond this multiple of the energy the fluid holds
//   residual_check = false    # stop a run whose interface residual grows while alternating
//   residual_windows = 8      # [-] ... sustained over this many consecutive windows
//   residual_growth = 1.5     # [-] ... by more than this factor per window (geometric mean)
//   checkpoint_interval = 0   # [windows] coordinated checkpoint every N windows (0 = none;
//                             # docs/coupling.md "Checkpoint and restart")

#include "fsi/core/config.hpp"
#include "fsi/coupling/messages.hpp"

#include <cstdint>
#include <string>

namespace fsi::coupler {

// Default of [coupling] energy_factor (docs/coupling.md, "Interface-energy check").
inline constexpr double kDefaultEnergyFactor = 1.0;
// Defaults of [coupling] residual_check, residual_windows, residual_growth (docs/coupling.md,
// "Interface-residual check"; docs/stability.md section 4 for why it is off by default).
inline constexpr bool kDefaultResidualCheck = false;
inline constexpr std::int64_t kDefaultResidualWindows = 8;
inline constexpr double kDefaultResidualGrowth = 1.5;

struct CouplerSettings {
    std::string case_name;
    double t_begin = 0.0;
    double t_end = 0.0;
    double output_interval = 0.0;
    double probe_interval = 0.0;
    double window = 0.0;
    coupling::Scheme scheme = coupling::Scheme::serial_explicit;
    double timeout = 30.0;
    double heartbeat_interval = 1.0;
    // [MiB] ZeroMQ refuses a larger message before allocating it (a hostile or broken peer);
    // once the solid's interface is known, a message larger than that interface needs is
    // refused by name (docs/coupling.md §5).
    double max_message_mb = 512.0;
    bool energy_check = true;
    double energy_factor = kDefaultEnergyFactor;
    bool residual_check = kDefaultResidualCheck;
    std::int64_t residual_windows = kDefaultResidualWindows;
    double residual_growth = kDefaultResidualGrowth;
    std::int64_t checkpoint_interval = 0; // [windows] 0 = no checkpoints
};

// Reads [case] and [coupling]; throws ConfigError naming file, key and value. The case kind
// must be "fsi". Does not check for unused keys (the caller does, ignoring fluid/solid).
CouplerSettings read_coupler_settings(const core::CaseConfig& config);

} // namespace fsi::coupler
