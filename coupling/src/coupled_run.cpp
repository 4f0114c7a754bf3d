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
    // The same time loop as a stand-alone run; its steps split each window evenly.
    core::TimeLoop loop(component, welcome.t_begin, welcome.t_end, welcome.output_interval,
                        welcome.probe_interval, options.quiet);
    if (welcome.restart_window > 0) {
        // Restart: the state at the end of that window; its outputs are already written.
        const LoopState state = adapter.read_checkpoint(welcome.restart_window);
        loop.restore(state);
        summary.windows = state.window;
    } else {
        loop.start(adapter);
    }

    // The data of the window just finished: the initial data (window 0) or, on a restart,
    // that of the restored window, which the coupler sends on.
    InterfaceData data;
    adapter.write_interface(data);
    participant.send(welcome.restart_window, 0, Advanced{loop.time(), data, 0, 0.0});

    LoopState saved = loop.state(0); // the window start of an implicit scheme's checkpoint
    for (;;) {
        const auto waiting = std::chrono::steady_clock::now();
        Envelope envelope = participant.receive();
        summary.wait_seconds += seconds_since(waiting);
        if (std::holds_alternative<Finish>(envelope.body)) {
            loop.finish(adapter);
            adapter.finish(loop.time());
            summary.t_end = loop.time();
            summary.substeps = loop.steps();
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
                saved = loop.state(envelope.window);
                break;
            case Checkpoint::Action::restore: {
                adapter.restore();
                // Back to the window start; the cadence keeps what was written since.
                LoopState back = loop.state(envelope.window);
                back.t = saved.t;
                back.substeps = saved.substeps;
                loop.restore(back);
                break;
            }
            case Checkpoint::Action::write: {
                if (!adapter.can_write_checkpoint()) {
                    throw CouplingError(participant.name() +
                                        ": asked to write a checkpoint, which it cannot");
                }
                const std::string path = adapter.write_checkpoint(loop.state(envelope.window));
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
        if (std::abs(request.t_begin - loop.time()) >
            kClockTolerance * request.dt_window + 1e-300) {
            std::ostringstream what;
            what << participant.name() << ": the coupler asks to advance window " << envelope.window
                 << " from t = " << request.t_begin
                 << " s, but this participant is at t = " << loop.time() << " s";
            throw CouplingError(what.str());
        }
        const auto started = std::chrono::steady_clock::now();
        loop.set_time(request.t_begin);
        adapter.read_interface(request.data, request.t_begin, request.dt_window);
        const std::int64_t substeps =
            loop.run_to(adapter, request.t_begin + request.dt_window, core::StepRule::split_evenly,
                        [&] { participant.keep_alive(); });
        summary.substeps = loop.steps();
        summary.windows = envelope.window;
        adapter.write_interface(data);
        const double wall = seconds_since(started);
        summary.compute_seconds += wall;
        participant.send(envelope.window, envelope.iteration,
                         Advanced{loop.time(), data, substeps, wall});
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
