#pragma once
// One end of the coupling protocol: a DEALER socket connected to the coupler's ROUTER.
// Hides ZeroMQ and protobuf (PIMPL). Solvers normally do not use this class directly but
// run_coupled() (coupled_run.hpp), which drives a SolverAdapter with it.
//
// Every receive has a deadline: if the coupler stays silent (no message, not even a
// Heartbeat) for longer than the timeout, receive() throws CouplingError naming the coupler,
// its endpoint and the window being waited for. While waiting, the participant itself sends
// a Heartbeat every heartbeat interval, so the coupler can tell "busy" from "gone".

#include "fsi/coupling/messages.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace fsi::coupling {

struct ParticipantOptions {
    std::string endpoint; // e.g. tcp://host:5555, ipc:///tmp/run/coupler.ipc
    Role role = Role::fluid;
    std::string solver_name;       // shown in the coupler's messages
    double connect_timeout = 60.0; // [s] coupler silence tolerated before the Welcome
    std::uint32_t protocol_version = kProtocolVersion; // announced in Hello (tests only)
    int dim = core::kDim;                              // announced in Hello (tests only)
    // tcp:// only: the CURVE key directory (curve_keys.hpp); empty = not encrypted.
    std::filesystem::path keys_dir = {};
    std::int64_t max_message_bytes = 0; // larger messages from the coupler are refused (0: any)
    bool can_write_checkpoint = false;  // announced in Hello (SolverAdapter::can_write_checkpoint)
};

class Participant {
  public:
    explicit Participant(ParticipantOptions options);
    ~Participant();
    Participant(const Participant&) = delete;
    Participant& operator=(const Participant&) = delete;

    // Send Hello with what the fluid needs of the solid's interface (the fluid; the solid sends
    // none) and the energy it can give (fluid; 0 = unknown), wait for Welcome. The solid then
    // sends its InterfaceDefinition (send(0, 0, ...)).
    // Throws CouplingError with the coupler's reason on Reject, or on silence.
    const Welcome& connect(const GhostRequirements& ghost_requirements, bool can_checkpoint,
                           double available_energy = 0.0);

    // Next instruction of the coupler: an AdvanceRequest, Checkpoint or Finish. Heartbeats
    // are consumed; an Abort throws CouplingError "run aborted by <origin>: <reason>".
    Envelope receive();

    // Send a message (Advanced, ...) for the given window and iteration.
    void send(std::int64_t window, std::int32_t iteration, Body body);

    // Send a Heartbeat if nothing was sent for a heartbeat interval. Cheap; call it between
    // substeps so that a long window does not look like a lost participant.
    void keep_alive();

    // Tell the coupler that this participant gives up (best effort, never throws).
    void abort(std::string_view reason) noexcept;

    // "fluid 'fluid_solver'": how the coupler and the messages name this participant.
    const std::string& name() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace fsi::coupling
