#pragma once
// What the two adapters share for the coordinated checkpoints (docs/coupling.md, "Checkpoint
// and restart"): the file of a window, the loop's state in it, the clean-up of older files,
// the check of the --restart flag against the coupler's Welcome, the log line.
//
//   <participant output>/checkpoint/window_<n>.h5   (core/checkpoint_file.hpp)

#include "fsi/core/checkpoint_file.hpp"
#include "fsi/core/error.hpp"
#include "fsi/core/log.hpp"
#include "fsi/core/output.hpp"
#include "fsi/coupling/solver_adapter.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <sstream>
#include <string>
#include <system_error>

namespace fsi::adapters {

inline std::filesystem::path checkpoint_file(const std::filesystem::path& output_dir,
                                             std::int64_t window) {
    return output_dir / "checkpoint" / ("window_" + std::to_string(window) + ".h5");
}

// The checkpoint of `window` is complete: delete every other file of the directory (older
// checkpoints, a newer one whose window never completed, left-over temporary files).
inline void keep_only_checkpoint(const std::filesystem::path& output_dir, std::int64_t window) {
    const std::filesystem::path keep = checkpoint_file(output_dir, window);
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(output_dir / "checkpoint", ec)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind("window_", 0) == 0 && entry.path() != keep) {
            std::filesystem::remove(entry.path(), ec);
        }
    }
}

// How far a participant's outputs had come at the checkpoint: snapshots written, probes.csv
// bytes.
inline void write_output_sizes(core::CheckpointWriter& writer,
                               const core::SnapshotWriter& snapshots,
                               const core::ProbeWriter& probes) {
    writer("output.snapshots", static_cast<std::uint64_t>(snapshots.snapshot_count()));
    writer("output.probe_bytes", static_cast<std::uint64_t>(probes.size()));
}

// After everything else of the checkpoint was read: reopen the outputs cut back to where they
// were at the checkpoint (`stem`.h5 / .xmf and probes.csv in `output_dir`) and log the restart.
inline void reopen_outputs(core::CheckpointReader& reader, const std::filesystem::path& output_dir,
                           const std::string& stem, const std::vector<std::string>& probe_columns,
                           std::int64_t window, const std::filesystem::path& file,
                           std::unique_ptr<core::SnapshotWriter>& snapshots,
                           std::unique_ptr<core::ProbeWriter>& probes) {
    std::uint64_t snapshot_count = 0;
    std::uint64_t probe_bytes = 0;
    reader("output.snapshots", snapshot_count);
    reader("output.probe_bytes", probe_bytes);
    snapshots = std::make_unique<core::SnapshotWriter>(output_dir, stem, snapshot_count);
    probes =
        std::make_unique<core::ProbeWriter>(output_dir / "probes.csv", probe_columns, probe_bytes);
    core::log_info(stem,
                   "restarted after window " + std::to_string(window) + " from " + file.string());
}

// The coupled loop's state (coupling::LoopState) in a checkpoint.
template <class Archive> void archive_loop(Archive& a, coupling::LoopState& loop) {
    a("loop.window", loop.window);
    a("loop.t", loop.t);
    a("loop.substeps", loop.substeps);
    a("loop.next_snapshot", loop.next_snapshot);
    a("loop.next_probe", loop.next_probe);
    a("loop.last_output_t", loop.last_output_t);
    a("loop.last_probe_t", loop.last_probe_t);
}

// A restart needs --restart on the participant and a restart window from the coupler, or
// neither.
inline void check_restart_flags(const std::string& component, bool restart,
                                std::int64_t restart_window) {
    if (restart_window > 0 && !restart) {
        throw core::ConfigError(component + ": the coupler restarts the run after window " +
                                std::to_string(restart_window) +
                                ", but this participant was started without --restart");
    }
    if (restart && restart_window == 0) {
        throw core::ConfigError(component + ": started with --restart, but the coupler starts a "
                                            "fresh run (start it with --restart as well)");
    }
}

// Open the checkpoint of `window` and check that it belongs to this run's configuration.
inline void check_checkpoint(core::CheckpointReader& file, const std::string& config,
                             std::int64_t window, coupling::LoopState& loop) {
    std::string stored;
    file("config", stored);
    core::check_checkpoint_config(file.file(), stored, config);
    archive_loop(file, loop);
    if (loop.window != window) {
        throw core::ConfigError("checkpoint '" + file.file().string() + "' holds window " +
                                std::to_string(loop.window) + ", not " + std::to_string(window));
    }
}

inline void log_checkpoint(const std::string& component, const std::filesystem::path& file,
                           std::chrono::steady_clock::time_point started, std::int64_t particles) {
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(file, ec);
    std::ostringstream line;
    line << std::setprecision(4) << "checkpoint " << file.filename().string() << ": "
         << static_cast<double>(bytes) / 1e6 << " MB ("
         << static_cast<double>(bytes) / static_cast<double>(std::max<std::int64_t>(particles, 1))
         << " B per particle) in " << seconds << " s";
    core::log_info(component, line.str());
}

} // namespace fsi::adapters
