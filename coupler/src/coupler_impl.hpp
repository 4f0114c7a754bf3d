#pragma once
// Private to coupler/src: the state of one coupler run (Coupler::Impl). Its member functions
// are defined by concept:
//   coupler_transport.cpp  the ROUTER socket and the link to each participant: bind, send,
//                          poll, admit (sessions, message size), deadlines, heartbeats, Abort
//   coupler_handshake.cpp  Hello -> Welcome / Reject, the solid's InterfaceDefinition
//   coupler_windows.cpp    the window loop of the explicit schemes, the checks of Advanced,
//                          the stops of the interface-energy and interface-residual monitors
//   coupler_restart.cpp    coordinated checkpoints and the restart from one
//   coupler_output.cpp     windows.csv and the --record file
// and coupler.cpp runs them in order (Coupler::run).

#include "fsi/coupler/coupler.hpp"
#include "fsi/coupler/coupler_checkpoint.hpp"
#include "fsi/coupler/interface_residual.hpp"
#include "fsi/coupler/zap_handler.hpp"

#include "fsi/core/output.hpp"
#include "fsi/coupling/interface_energy.hpp"
#include "fsi/coupling/link_session.hpp"
#include "fsi/coupling/time_windows.hpp"

#include <zmq.hpp>

#include <array>
#include <chrono>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <utility>

namespace fsi::coupler {

using coupling::Advanced;
using coupling::AdvanceRequest;
using coupling::Body;
using coupling::CouplingError;
using coupling::Envelope;
using coupling::Role;
using Clock = std::chrono::steady_clock;

inline constexpr int kLingerMilliseconds = 1000;
// Longest poll slice [s]: bounds the reaction time to a stop request.
inline constexpr double kPollSliceSeconds = 0.2;

inline double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

inline std::size_t slot(Role role) {
    return role == Role::fluid ? 0 : 1;
}

struct Peer {
    bool connected = false;
    std::string identity; // ROUTER routing id
    std::string name;     // "fluid 'fluid_solver'"
    coupling::Hello hello;
    Clock::time_point last_heard;
    Clock::time_point last_sent;
    std::optional<Envelope> pending; // arrived while waiting for the other peer
    // Delivery across a re-made tcp:// connection (link_session.hpp): what it has not
    // acknowledged is sent again when its connection is back.
    coupling::LinkSession session;
    bool link_down = false;
    Clock::time_point down_since;
};

// A failure that has already been reported by a peer: do not send it an Abort back.
struct PeerAborted : CouplingError {
    PeerAborted(const std::string& what, Role origin) : CouplingError(what), origin(origin) {}
    Role origin;
};

struct Coupler::Impl {
    CouplerSettings settings;
    CouplerOptions options;
    coupling::WindowSchedule schedule;
    zmq::context_t context{1};
    zmq::socket_t socket{context, zmq::socket_type::router};
    std::unique_ptr<ZapHandler> zap; // CURVE: accepts the listed keys only
    bool network = false;            // tcp://: lost connections are waited for
    bool secure = false;             // CURVE on
    std::string last_user_id;        // User-Id (the key's role) of the last message polled
    std::ofstream recording;         // --record: the solid's side of the exchange
    std::array<Peer, 2> peers;
    std::int64_t window = 0;
    std::ofstream windows_csv;
    coupling::InterfaceEnergyMonitor energy;
    InterfaceResidualMonitor residual;
    double energy_bound = 0.0; // the fluid's available energy (Hello) [J; 2D: J/m]
    coupling::InterfaceDescription solid_interface; // the solid's InterfaceDefinition
    // Restart (options.restart): the window restored (0: a fresh run), the summary up to it and
    // the size of windows.csv then.
    std::int64_t restart_window = 0;
    CouplerSummary restored_summary;
    std::uintmax_t restored_windows_csv_bytes = 0;

    Impl(CouplerSettings s, CouplerOptions o)
        : settings(std::move(s)), options(std::move(o)),
          schedule(settings.t_begin, settings.t_end, settings.window), energy(settings.scheme),
          residual(settings.residual_windows) {}

    static constexpr const char* kEnergyUnit = core::kDim == 2 ? "J/m" : "J";

    Peer& peer(Role role) { return peers[slot(role)]; }

    void log_info(const std::string& message) const { core::log_info("coupler", message); }
    void log_warning(const std::string& message) const { core::log_warning("coupler", message); }

    // ---- transport (coupler_transport.cpp) ----------------------------------------------

    void bind();

    void send_to(Peer& target, const Envelope& envelope);

    void send(Role role, std::int64_t window_index, Body body) {
        send_to(peer(role), Envelope{coupling::kProtocolVersion, window_index, 0, std::move(body)});
    }

    // Send bytes to a peer. Over tcp:// a peer without a connection is waited for (what it
    // has not acknowledged is sent again when it is back, see admit()); over ipc:// a closed
    // connection is final.
    void send_bytes(Peer& target, const std::string& bytes, std::int64_t window_index);

    // Largest message a peer may send once the solid's interface is known: every array of
    // InterfaceData full (4 vectors and a scalar per point, 8 bytes each, twice for the
    // encoding's tags and lengths) plus the fixed fields. Before that: no limit but ZeroMQ's.
    std::size_t message_limit() const;

    // A peer whose tcp:// connection stays down for longer than the timeout ends the run.
    void check_link(const Peer& target) const;

    // Decode a message of a known peer and keep its session: its ack, a duplicate or a gap
    // (sent again after a re-made connection), a request to send again. Returns the envelope
    // to act on, or nothing (a Heartbeat, a duplicate).
    std::optional<Envelope> admit(Peer& from, const std::string& bytes);

    void check_stop() const;

    void send_heartbeats();

    // Poll once for up to `seconds`; returns (identity, bytes) if a message arrived.
    std::optional<std::pair<std::string, std::string>> poll_once(double seconds);

    Peer* find_peer(const std::string& identity);

    // The next message of `role` other than a Heartbeat (`awaited`: what it should be, for
    // messages); messages of the other peer are kept for later. Deadlines apply to every
    // connected peer; an Abort throws.
    Envelope receive_from(Role role, std::int64_t window_index, const std::string& awaited);

    void abort_all(const std::string& reason, std::optional<Role> skip) noexcept;

    // ---- handshake (coupler_handshake.cpp) ----------------------------------------------

    std::string missing_name(Role role) const;

    // Reason to refuse a Hello, or empty.
    std::string check_hello(const Envelope& envelope, const coupling::Hello& hello,
                            const std::string& name);

    // Reason to refuse the solid's interface sample points, or empty.
    static std::string check_interface(const coupling::InterfaceDescription& points,
                                       const std::string& name);

    coupling::Welcome make_welcome() const;

    // The solid's InterfaceDefinition, which answers its Welcome.
    void receive_interface();

    void handshake();

    // ---- windows (coupler_windows.cpp) --------------------------------------------------

    // Interface measure / bound (NaN when the fluid announced no bound).
    double energy_ratio() const;

    // After window n: stop the run if the interface created more energy than the case holds.
    void check_energy(std::int64_t n) const;

    // After window n: stop the run if the interface residual has grown while alternating
    // for coupling.residual_windows windows (the added-mass mode).
    void check_residual(std::int64_t n) const;

    // Wait for `role`'s Advanced of window `window_index`.
    Advanced receive_advanced(Role role, std::int64_t window_index);

    Advanced check_advanced(Role role, Envelope envelope, std::int64_t window_index);

    CouplerSummary run_windows();

    // ---- checkpoint and restart (coupler_restart.cpp, docs/coupling.md "Checkpoint and
    // restart") -------------------------------------------------------------------------

    CouplerState checkpoint_state(CouplerSummary& summary, std::uintmax_t& windows_csv_bytes);

    void check_checkpoint_support() const;

    // After window n: both participants write their state, then the coupler its own; only
    // then is the checkpoint marked complete and are the older ones deleted.
    void write_checkpoint(std::int64_t n, CouplerSummary& summary);

    // Restart: the coupler's state of the last complete checkpoint in options.restart.
    // Throws core::ConfigError naming the file (none, another case, unreadable).
    void load_restart();

    // ---- output (coupler_output.cpp) ----------------------------------------------------

    void open_windows_csv();

    void log_window(std::int64_t n, const Advanced& fluid, const Advanced& solid,
                    double window_wall_seconds);

    // Restart: windows.csv continues after the rows of the restored windows.
    void continue_windows_csv();

    void open_recording();

    // --record FILE: every message to and from the solid but Heartbeats, as the conformance
    // kit replays them (conformance/README.md, "Record format": "FSIREC1\n", then per message
    // direction 'S' (to the solid) / 'R' (from it), int64 window, uint32 length, the bytes).
    void record_message(const Peer& peer_of, char direction, const Envelope& envelope,
                        const std::string& bytes);
};

} // namespace fsi::coupler
