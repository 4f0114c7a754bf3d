// Coordinated checkpoints and the restart from one (coupler_impl.hpp, docs/coupling.md
// "Checkpoint and restart").

#include "coupler_impl.hpp"

#include <filesystem>
#include <iomanip>
#include <sstream>

namespace fsi::coupler {

CouplerState Coupler::Impl::checkpoint_state(CouplerSummary& summary,
                                             std::uintmax_t& windows_csv_bytes) {
    return CouplerState{window, summary, energy, residual, windows_csv_bytes};
}

void Coupler::Impl::check_checkpoint_support() const {
    if (settings.checkpoint_interval == 0 && restart_window == 0) {
        return;
    }
    for (Role role : {Role::fluid, Role::solid}) {
        const Peer& p = peers[slot(role)];
        if (!p.hello.can_write_checkpoint) {
            throw core::ConfigError(
                "coupler: " + p.name + " cannot write checkpoints or restart from them, but " +
                (restart_window > 0 ? std::string("this run restarts")
                                    : "coupling.checkpoint_interval = " +
                                          std::to_string(settings.checkpoint_interval)) +
                " (run it with coupling.checkpoint_interval = 0)");
        }
    }
}

// After window n: both participants write their state, then the coupler its own; only
// then is the checkpoint marked complete and are the older ones deleted.
void Coupler::Impl::write_checkpoint(std::int64_t n, CouplerSummary& summary) {
    const Clock::time_point started = Clock::now();
    for (Role role : {Role::fluid, Role::solid}) {
        send(role, n, coupling::Checkpoint{coupling::Checkpoint::Action::write, {}});
    }
    std::array<std::string, 2> files;
    for (Role role : {Role::fluid, Role::solid}) {
        Envelope envelope = receive_from(role, n, "its checkpoint of window " + std::to_string(n));
        const auto* answer = std::get_if<coupling::Checkpoint>(&envelope.body);
        if (answer == nullptr || answer->action != coupling::Checkpoint::Action::written ||
            envelope.window != n) {
            throw CouplingError("coupler: protocol error: expected Checkpoint WRITTEN of "
                                "window " +
                                std::to_string(n) + " from " + peer(role).name + ", got " +
                                std::string(coupling::body_name(envelope.body)) + " of window " +
                                std::to_string(envelope.window));
        }
        files[slot(role)] = answer->path;
    }
    std::uintmax_t windows_csv_bytes = 0;
    if (windows_csv.is_open()) {
        windows_csv.flush();
        windows_csv_bytes = std::filesystem::file_size(options.output_dir / "windows.csv");
    }
    write_coupler_checkpoint(options.output_dir, checkpoint_state(summary, windows_csv_bytes),
                             options.resolved_config,
                             CheckpointIndex{n, schedule.end(n), {}, files[0], files[1]});
    for (Role role : {Role::fluid, Role::solid}) {
        send(role, n, coupling::Checkpoint{coupling::Checkpoint::Action::commit, {}});
    }
    if (!options.quiet) {
        std::ostringstream line;
        line << std::setprecision(4) << "checkpoint of window " << n << " (t = " << schedule.end(n)
             << " s) complete in " << seconds_since(started) << " s";
        log_info(line.str());
    }
}

// Restart: the coupler's state of the last complete checkpoint in options.restart.
// Throws core::ConfigError naming the file (none, another case, unreadable).
void Coupler::Impl::load_restart() {
    const CheckpointIndex index = read_coupler_checkpoint(
        options.restart, checkpoint_state(restored_summary, restored_windows_csv_bytes),
        options.resolved_config, schedule.count());
    const std::filesystem::path file = checkpoint_directory(options.restart) / index.coupler;
    restart_window = window;
    if (!options.quiet) {
        std::ostringstream line;
        line << std::setprecision(6) << "restarting after window " << window
             << " (t = " << schedule.end(window) << " s) from " << file.string();
        log_info(line.str());
    }
}

} // namespace fsi::coupler
