#pragma once
// Files of the coordinated checkpoints on the coupler's side (docs/coupling.md, "Checkpoint
// and restart"):
//
//   <coupler output>/checkpoint/coupler_window_<n>.h5   the coupler's state after window n
//   <coupler output>/checkpoint/complete.toml           the index: the last complete checkpoint
//
// A checkpoint of window n is complete when both participants have answered that their files
// are written and the coupler's own file is written: only then is the index replaced (written
// to a temporary name and renamed), and only then are the older files deleted. A kill at any
// moment therefore leaves the index pointing at a checkpoint whose three files all exist.

#include "fsi/coupler/coupler.hpp"
#include "fsi/coupler/interface_residual.hpp"
#include "fsi/coupling/interface_energy.hpp"

#include <cstdint>
#include <filesystem>
#include <string>

namespace fsi::coupler {

// The members of the coupler a checkpoint holds (everything its outputs depend on after a
// window): the window, the run summary, the energy and residual monitors (with their
// window-start states), the size of windows.csv.
struct CouplerState {
    std::int64_t& window;
    CouplerSummary& summary;
    coupling::InterfaceEnergyMonitor& energy;
    InterfaceResidualMonitor& residual;
    std::uintmax_t& windows_csv_bytes;
};

struct CheckpointIndex {
    std::int64_t window = 0; // the window whose end the checkpoint holds
    double t = 0.0;          // [s] its end
    std::string coupler;     // file names, as written (coupler: in the same directory)
    std::string fluid;
    std::string solid;
};

// <coupler output>/checkpoint
std::filesystem::path checkpoint_directory(const std::filesystem::path& coupler_output);
// <coupler output>/checkpoint/coupler_window_<n>.h5
std::filesystem::path coupler_checkpoint_file(const std::filesystem::path& coupler_output,
                                              std::int64_t window);

// Replace the index by `index` (temporary file + rename), then delete the coupler files of
// other windows.
void mark_checkpoint_complete(const std::filesystem::path& coupler_output,
                              const CheckpointIndex& index);

// The last complete checkpoint of the run whose coupler output is `coupler_output`. Throws
// core::ConfigError naming the index file if there is none (or it is unreadable).
CheckpointIndex read_checkpoint_index(const std::filesystem::path& coupler_output);

// After both participants answered WRITTEN for window state.window (their files in `index`):
// the coupler's file with `config` (the resolved configuration), then the index, then the
// older coupler files deleted.
void write_coupler_checkpoint(const std::filesystem::path& coupler_output,
                              const CouplerState& state, const std::string& config,
                              CheckpointIndex index);

// Restart: the index and the coupler's file of the run in `coupler_output`, into `state`.
// Throws core::ConfigError naming the file: no complete checkpoint, another configuration than
// `config`, an unreadable file, a window outside 1 .. window_count - 1.
CheckpointIndex read_coupler_checkpoint(const std::filesystem::path& coupler_output,
                                        const CouplerState& state, const std::string& config,
                                        std::int64_t window_count);

} // namespace fsi::coupler
