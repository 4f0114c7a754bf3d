#include "fsi/coupling/coupled_run.hpp"

#include "fsi/core/log.hpp"
#include "fsi/coupling/participant.hpp"
#include "fsi/coupling/time_windows.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace fsi::coupling {
namespace {

// A window start sent by the coupler may differ from our clock by accumulated round-off of
// the window sums, never by more than this fraction of a window.
constexpr double kClockTolerance = 1e-9;

double seconds_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

CoupledRunSummary run_loop(SolverAdapter& adapter, Participant& participant,
                           const CoupledRunOptions& options) {
    const std::string component(to_string(options.role));
    const Welcome& welcome = participant.connect(
        adapter.ghost_requirements(), adapter.can_checkpoint(), adapter.available_energy());
    if (options.role == Role::solid && welcome.ghost_requirements.stated() &&
        welcome.ghost_requirements.dim != options.dim) {
        std::ostringstream what;
        what << participant.name() << ": the fluid asks for interface points in "
             << welcome.ghost_requirements.dim << "D, this solid is " << options.dim << "D";
        throw CouplingError(what.str());
    }
    adapter.initialize(welcome);
    if (options.role == Role::solid) {
        // The sample points, placed by the fluid's needs the Welcome forwarded.
        participant.send(0, 0, InterfaceDefinition{adapter.describe()});
    }
    if (!options.quiet) {
        std::ostringstream line;
        line << "connected to the coupler at " << options.endpoint << ": "
             << to_string(welcome.scheme) << " scheme, " << welcome.window_count << " windows of "
             << welcome.window_size << " s";
        core::log_info(component, line.str());
    }

    CoupledRunSummary summary;
    double t = welcome.t_begin;
    Cadence snapshots(welcome.t_begin, welcome.output_interval);
    Cadence probes(welcome.t_begin, welcome.probe_interval);
    double last_output_t = t;
    double last_probe_t = t;
    if (welcome.restart_window > 0) {
        // Restart: the state at the end of that window; its outputs are already written.
        const LoopState loop = adapter.read_checkpoint(welcome.restart_window);
        t = loop.t;
        summary.windows = loop.window;
        summary.substeps = loop.substeps;
        snapshots.set_next_index(loop.next_snapshot);
        probes.set_next_index(loop.next_probe);
        last_output_t = loop.last_output_t;
        last_probe_t = loop.last_probe_t;
    } else {
        adapter.write_output(t);
        snapshots.mark_done(t);
        adapter.write_probes(t);
        probes.mark_done(t);
    }

    // The data of the window just finished: the initial data (window 0) or, on a restart,
    // that of the restored window, which the coupler sends on.
    InterfaceData data;
    adapter.write_interface(data);
    participant.send(welcome.restart_window, 0, Advanced{t, data, 0, 0.0});

    core::Progress progress(component, welcome.t_end, options.quiet);
    double checkpoint_time = t;
    std::int64_t checkpoint_substeps = 0;
    for (;;) {
        const auto waiting = std::chrono::steady_clock::now();
        Envelope envelope = participant.receive();
        summary.wait_seconds += seconds_since(waiting);
        if (std::holds_alternative<Finish>(envelope.body)) {
            if (t > last_probe_t) {
                adapter.write_probes(t);
            }
            if (t > last_output_t) {
                adapter.write_output(t);
            }
            adapter.finish(t);
            progress.finish(t, summary.substeps);
            summary.t_end = t;
            std::ostringstream timing;
            timing << std::setprecision(4) << "timing: " << summary.compute_seconds
                   << " s computing windows, " << summary.wait_seconds
                   << " s waiting for the coupler (the other participant, messages)";
            core::log_info(component, timing.str());
            return summary;
        }
        if (const auto* checkpoint = std::get_if<Checkpoint>(&envelope.body)) {
            switch (checkpoint->action) {
            case Checkpoint::Action::save:
                adapter.checkpoint();
                checkpoint_time = t;
                checkpoint_substeps = summary.substeps;
                break;
            case Checkpoint::Action::restore:
                adapter.restore();
                t = checkpoint_time;
                summary.substeps = checkpoint_substeps;
                break;
            case Checkpoint::Action::write: {
                if (!adapter.can_write_checkpoint()) {
                    throw CouplingError(participant.name() +
                                        ": asked to write a checkpoint, which it cannot");
                }
                const LoopState loop{envelope.window,     t,
                                     summary.substeps,    snapshots.next_index(),
                                     probes.next_index(), last_output_t,
                                     last_probe_t};
                const std::string path = adapter.write_checkpoint(loop);
                participant.send(envelope.window, 0, Checkpoint{Checkpoint::Action::written, path});
                break;
            }
            case Checkpoint::Action::commit:
                adapter.keep_checkpoint(envelope.window);
                break;
            case Checkpoint::Action::written:
                throw CouplingError(participant.name() +
                                    ": protocol error: the coupler sent Checkpoint WRITTEN");
            }
            continue;
        }
        const auto& request = std::get<AdvanceRequest>(envelope.body);
        if (std::abs(request.t_begin - t) > kClockTolerance * request.dt_window + 1e-300) {
            std::ostringstream what;
            what << participant.name() << ": the coupler asks to advance window " << envelope.window
                 << " from t = " << request.t_begin << " s, but this participant is at t = " << t
                 << " s";
            throw CouplingError(what.str());
        }
        const auto started = std::chrono::steady_clock::now();
        t = request.t_begin;
        const double t_window_end = request.t_begin + request.dt_window;
        adapter.read_interface(request.data, request.t_begin, request.dt_window);
        std::int64_t substeps = 0;
        while (t < t_window_end) {
            const double dt = next_substep(t_window_end - t, adapter.stable_time_step());
            adapter.advance(t, dt);
            ++substeps;
            t = (t_window_end - t <= dt) ? t_window_end : t + dt;
            if (snapshots.due(t)) {
                adapter.write_output(t);
                snapshots.mark_done(t);
                last_output_t = t;
            }
            if (probes.due(t)) {
                adapter.write_probes(t);
                probes.mark_done(t);
                last_probe_t = t;
            }
            progress.update(t, summary.substeps + substeps);
            participant.keep_alive();
        }
        summary.substeps += substeps;
        summary.windows = envelope.window;
        adapter.write_interface(data);
        const double wall = seconds_since(started);
        summary.compute_seconds += wall;
        participant.send(envelope.window, envelope.iteration, Advanced{t, data, substeps, wall});
    }
}

} // namespace

CoupledRunSummary run_coupled(SolverAdapter& adapter, const CoupledRunOptions& options) {
    ParticipantOptions participant_options;
    participant_options.endpoint = options.endpoint;
    participant_options.role = options.role;
    participant_options.solver_name = options.solver_name;
    participant_options.connect_timeout = options.connect_timeout;
    participant_options.protocol_version = options.protocol_version;
    participant_options.dim = options.dim;
    participant_options.keys_dir = options.keys_dir;
    participant_options.can_write_checkpoint = adapter.can_write_checkpoint();
    Participant participant(participant_options);
    try {
        return run_loop(adapter, participant, options);
    } catch (const std::exception& error) {
        participant.abort(error.what());
        throw;
    }
}

} // namespace fsi::coupling
