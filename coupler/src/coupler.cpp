#include "fsi/coupler/coupler.hpp"

#include "fsi/coupler/coupler_checkpoint.hpp"
#include "fsi/coupler/interface_residual.hpp"

#include "fsi/core/output.hpp"
#include "fsi/coupler/zap_handler.hpp"
#include "fsi/coupling/curve_keys.hpp"
#include "fsi/coupling/interface_energy.hpp"
#include "fsi/coupling/link_session.hpp"
#include "fsi/coupling/time_windows.hpp"

#include <zmq.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>

namespace fsi::coupler {
namespace {

using coupling::Advanced;
using coupling::AdvanceRequest;
using coupling::Body;
using coupling::CouplingError;
using coupling::Envelope;
using coupling::Role;
using Clock = std::chrono::steady_clock;

constexpr int kLingerMilliseconds = 1000;
// Longest poll slice [s]: bounds the reaction time to a stop request.
constexpr double kPollSliceSeconds = 0.2;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

std::size_t slot(Role role) {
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

} // namespace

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

    // Interface measure / bound (NaN when the fluid announced no bound).
    double energy_ratio() const {
        return energy_bound > 0.0 ? energy.measure() / energy_bound
                                  : std::numeric_limits<double>::quiet_NaN();
    }

    // After window n: stop the run if the interface created more energy than the case holds.
    void check_energy(std::int64_t n) const {
        if (!settings.energy_check || !coupling::interface_energy_exceeded(
                                          energy.measure(), energy_bound, settings.energy_factor)) {
            return;
        }
        std::ostringstream what;
        what << std::setprecision(4) << "coupler: interface energy in window " << n
             << " (t = " << schedule.end(n) << " s): work on the solid " << energy.solid_work()
             << " " << kEnergyUnit << ", of the fluid " << energy.fluid_work() << " " << kEnergyUnit
             << ", created by the interface " << energy.created() << " " << kEnergyUnit
             << "; max(work on the solid, created) = " << energy_ratio()
             << " x the energy the fluid can supply (" << energy_bound << " " << kEnergyUnit
             << ") exceeds coupling.energy_factor = " << settings.energy_factor
             << ": explicit coupling unstable - reduce coupling.window"
             << (settings.scheme == coupling::Scheme::parallel_explicit
                     ? " or use scheme = \"serial\""
                     : " (below the added-mass limit no window is stable: a heavier solid or an "
                       "implicit scheme is needed)")
             << "; coupling.energy_check = false runs on regardless";
        throw CouplingError(what.str());
    }

    // After window n: stop the run if the interface residual has grown while alternating
    // for coupling.residual_windows windows (the added-mass mode).
    void check_residual(std::int64_t n) const {
        const double factor = residual.amplification();
        if (!settings.residual_check || !(factor > settings.residual_growth)) {
            return;
        }
        std::ostringstream what;
        what << std::setprecision(4) << "coupler: interface residual in window " << n
             << " (t = " << schedule.end(n) << " s): the residual between the solid's motion and "
             << "the fluid's prediction of it (" << residual.residual()
             << " m) has flipped direction in each of the last " << residual.estimate().windows()
             << " windows and grown by a factor of " << factor
             << " per window (geometric mean), above coupling.residual_growth = "
             << settings.residual_growth
             << ": added-mass instability of the explicit coupling - reduce coupling.window"
             << (settings.scheme == coupling::Scheme::parallel_explicit
                     ? " or use scheme = \"serial\""
                     : " (below the added-mass limit no window is stable: a heavier solid or an "
                       "implicit scheme is needed)")
             << "; coupling.residual_check = false runs on regardless";
        throw CouplingError(what.str());
    }

    Peer& peer(Role role) { return peers[slot(role)]; }

    std::string missing_name(Role role) const {
        return std::string("the ") + std::string(coupling::to_string(role)) + " participant";
    }

    void bind() {
        socket.set(zmq::sockopt::linger, kLingerMilliseconds);
        socket.set(zmq::sockopt::router_mandatory, 1);
        // A participant whose connection was re-made keeps its routing id: the new connection
        // takes it over from the old one, which may not have been seen to close yet.
        socket.set(zmq::sockopt::router_handover, 1);
        network = coupling::is_network_endpoint(options.bind_endpoint);
        if (options.max_message_bytes > 0) {
            socket.set(zmq::sockopt::maxmsgsize, options.max_message_bytes);
        }
        if (network && !options.keys_dir.empty()) {
            std::map<std::string, std::string> keys;
            for (const char* role : {"fluid", "solid"}) {
                keys[coupling::read_curve_key(options.keys_dir, role, false)] = role;
            }
            if (keys.size() != 2) {
                throw CouplingError(
                    "coupler: the fluid and the solid have the same public key in " +
                    options.keys_dir.string() + ": make keys with ./fsi keys DIR");
            }
            const std::string secret = coupling::read_curve_key(options.keys_dir, "coupler", true);
            zap = std::make_unique<ZapHandler>(context, std::move(keys));
            socket.set(zmq::sockopt::zap_domain, "fsi");
            socket.set(zmq::sockopt::curve_server, 1);
            socket.set(zmq::sockopt::curve_secretkey, secret);
            secure = true;
        } else if (!options.keys_dir.empty() && !options.quiet) {
            log_info("not encrypting " + options.bind_endpoint +
                     ": CURVE keys apply to tcp:// endpoints only");
        }
        try {
            socket.bind(options.bind_endpoint);
        } catch (const zmq::error_t& error) {
            throw CouplingError("coupler: cannot bind '" + options.bind_endpoint +
                                "': " + error.what() +
                                " (expected tcp://*:PORT, tcp://HOST:PORT or ipc://PATH; is "
                                "another coupler using it?)");
        }
    }

    void send_to(Peer& target, const Envelope& envelope) {
        const std::string bytes = target.session.seal(envelope);
        record_message(target, 'S', envelope, bytes);
        send_bytes(target, bytes, envelope.window);
    }

    // --record FILE: every message to and from the solid but Heartbeats, as the conformance
    // kit replays them (conformance/README.md, "Record format": "FSIREC1\n", then per message
    // direction 'S' (to the solid) / 'R' (from it), int64 window, uint32 length, the bytes).
    void record_message(const Peer& peer_of, char direction, const Envelope& envelope,
                        const std::string& bytes) {
        if (!recording.is_open() || &peer_of != &peer(Role::solid) ||
            std::holds_alternative<coupling::Heartbeat>(envelope.body)) {
            return;
        }
        const std::int64_t window_index = envelope.window;
        const auto length = static_cast<std::uint32_t>(bytes.size());
        recording.put(direction);
        recording.write(reinterpret_cast<const char*>(&window_index), sizeof(window_index));
        recording.write(reinterpret_cast<const char*>(&length), sizeof(length));
        recording.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        recording.flush();
        if (!recording) {
            throw core::Error("coupler: cannot write the recording " +
                              options.record_file.string() + " (disk full?)");
        }
    }

    void open_recording() {
        if (options.record_file.empty()) {
            return;
        }
        recording.open(options.record_file, std::ios::binary | std::ios::trunc);
        recording << "FSIREC1\n";
        if (!recording) {
            throw core::Error("coupler: cannot write the recording " +
                              options.record_file.string());
        }
    }

    // Send bytes to a peer. Over tcp:// a peer without a connection is waited for (what it
    // has not acknowledged is sent again when it is back, see admit()); over ipc:// a closed
    // connection is final.
    void send_bytes(Peer& target, const std::string& bytes, std::int64_t window_index) {
        if (target.link_down) {
            check_link(target);
            return; // kept in its session, sent again when its connection is back
        }
        try {
            socket.send(zmq::buffer(target.identity), zmq::send_flags::sndmore);
            socket.send(zmq::buffer(bytes), zmq::send_flags::none);
        } catch (const zmq::error_t& error) {
            if (error.num() == EHOSTUNREACH && network && target.connected) {
                target.link_down = true;
                target.down_since = Clock::now();
                log_warning("lost the connection to " + target.name + " in window " +
                            std::to_string(window_index) + "; waiting up to " +
                            coupling::seconds(settings.timeout) + " for it to be re-made");
                return;
            }
            const std::string reason =
                error.num() == EHOSTUNREACH
                    ? "its connection is closed (a local ipc:// connection closes only when the "
                      "participant closes its socket or its process ends)"
                    : std::string(error.what());
            throw CouplingError("coupler: cannot reach " + target.name + " (window " +
                                std::to_string(window_index) + "): " + reason);
        }
        target.last_sent = Clock::now();
    }

    // Largest message a peer may send once the solid's interface is known: every array of
    // InterfaceData full (4 vectors and a scalar per point, 8 bytes each, twice for the
    // encoding's tags and lengths) plus the fixed fields. Before that: no limit but ZeroMQ's.
    std::size_t message_limit() const {
        if (solid_interface.size() == 0) {
            return std::numeric_limits<std::size_t>::max();
        }
        return 4096 + 2 * solid_interface.size() * (4 * core::kDim + 1) * sizeof(double);
    }

    // A peer whose tcp:// connection stays down for longer than the timeout ends the run.
    void check_link(const Peer& target) const {
        if (target.link_down && seconds_since(target.down_since) > settings.timeout) {
            std::ostringstream what;
            what << "coupler: lost the connection to " << target.name << " in window " << window
                 << " and it was not re-made within " << settings.timeout << " s";
            throw CouplingError(what.str());
        }
    }

    // Decode a message of a known peer and keep its session: its ack, a duplicate or a gap
    // (sent again after a re-made connection), a request to send again. Returns the envelope
    // to act on, or nothing (a Heartbeat, a duplicate).
    std::optional<Envelope> admit(Peer& from, const std::string& bytes) {
        if (const std::size_t limit = message_limit(); bytes.size() > limit) {
            std::ostringstream what;
            what << "coupler: refused a message of " << bytes.size() << " bytes from " << from.name
                 << " in window " << window << ": an interface of " << solid_interface.size()
                 << " points needs at most " << limit << " bytes per message";
            throw CouplingError(what.str());
        }
        Envelope envelope = coupling::decode(bytes, from.name);
        coupling::check_protocol_version(envelope, from.name);
        from.last_heard = Clock::now();
        const coupling::LinkSession::Arrival arrival = from.session.accept(envelope);
        if (arrival == coupling::LinkSession::Arrival::deliver) {
            record_message(from, 'R', envelope, bytes);
        }
        if (from.link_down || envelope.resync) {
            if (from.link_down && !options.quiet) {
                log_info("the connection to " + from.name + " was re-made after " +
                         coupling::seconds(seconds_since(from.down_since)));
            }
            from.link_down = false;
            for (const std::string& again : from.session.unacknowledged()) {
                send_bytes(from, again, envelope.window);
            }
        }
        if (arrival == coupling::LinkSession::Arrival::gap) {
            Envelope resync{coupling::kProtocolVersion, window, 0, coupling::Heartbeat{}};
            resync.resync = true;
            send_to(from, resync);
            return std::nullopt;
        }
        if (arrival == coupling::LinkSession::Arrival::duplicate ||
            std::holds_alternative<coupling::Heartbeat>(envelope.body)) {
            return std::nullopt;
        }
        return envelope;
    }

    void send(Role role, std::int64_t window_index, Body body) {
        send_to(peer(role), Envelope{coupling::kProtocolVersion, window_index, 0, std::move(body)});
    }

    void check_stop() const {
        if (options.stop_requested != nullptr && *options.stop_requested != 0) {
            throw CouplingError("coupler: interrupted by a signal in window " +
                                std::to_string(window) + "; stopping the participants");
        }
    }

    void send_heartbeats() {
        for (Peer& p : peers) {
            // A peer whose connection is gone (process killed) fails here, within one
            // heartbeat interval, instead of at its deadline.
            check_link(p);
            if (p.connected && !p.link_down &&
                seconds_since(p.last_sent) >= settings.heartbeat_interval) {
                send_to(p, Envelope{coupling::kProtocolVersion, window, 0, coupling::Heartbeat{}});
            }
        }
    }

    // Poll once for up to `seconds`; returns (identity, bytes) if a message arrived.
    std::optional<std::pair<std::string, std::string>> poll_once(double seconds) {
        zmq::pollitem_t items[] = {{static_cast<void*>(socket), 0, ZMQ_POLLIN, 0}};
        const auto ms = std::chrono::milliseconds(
            std::max<long>(1, static_cast<long>(std::min(seconds, kPollSliceSeconds) * 1e3)));
        try {
            zmq::poll(items, 1, ms);
        } catch (const zmq::error_t& error) {
            if (error.num() == EINTR) {
                return std::nullopt;
            }
            throw;
        }
        if ((items[0].revents & ZMQ_POLLIN) == 0) {
            return std::nullopt;
        }
        zmq::message_t identity;
        zmq::message_t payload;
        if (!socket.recv(identity, zmq::recv_flags::dontwait)) {
            return std::nullopt;
        }
        while (identity.more()) {
            (void)socket.recv(payload, zmq::recv_flags::none);
            if (!payload.more()) {
                break;
            }
        }
        last_user_id.clear();
        if (secure) {
            // The role of the key this connection authenticated with (ZapHandler).
            const char* user = zmq_msg_gets(payload.handle(), "User-Id");
            last_user_id = user != nullptr ? user : "";
        }
        return std::make_pair(identity.to_string(), payload.to_string());
    }

    Peer* find_peer(const std::string& identity) {
        for (Peer& p : peers) {
            if (p.connected && p.identity == identity) {
                return &p;
            }
        }
        return nullptr;
    }

    // ---- handshake ------------------------------------------------------------------

    // Reason to refuse a Hello, or empty.
    std::string check_hello(const Envelope& envelope, const coupling::Hello& hello,
                            const std::string& name) {
        std::ostringstream reason;
        if (envelope.protocol_version != coupling::kProtocolVersion ||
            hello.protocol_version != coupling::kProtocolVersion) {
            reason << "protocol version mismatch: " << name << " speaks protocol version "
                   << hello.protocol_version << " ("
                   << coupling::protocol_name(hello.protocol_version)
                   << "), the coupler speaks version " << coupling::kProtocolVersion << " ("
                   << coupling::protocol_name(coupling::kProtocolVersion)
                   << "; rebuild both from the same sources)";
        } else if (hello.dim != core::kDim) {
            reason << "dimension mismatch: " << name << " was built for " << hello.dim
                   << "D, the coupler for " << core::kDim << "D (FSI_DIM)";
        } else if (peer(hello.role).connected) {
            reason << "a " << coupling::to_string(hello.role) << " participant ("
                   << peer(hello.role).name << ") is already connected";
        } else if (hello.role == Role::fluid) {
            const coupling::GhostRequirements& needs = hello.ghost_requirements;
            if (!needs.stated() || !std::isfinite(needs.spacing) ||
                !std::isfinite(needs.band_depth) || !needs.lattice_origin.allFinite()) {
                reason << name << " stated no usable ghost requirements (spacing " << needs.spacing
                       << " m, band depth " << needs.band_depth
                       << " m; both must be finite and > 0): the solid cannot place its "
                       << "interface points";
            } else if (needs.dim != core::kDim) {
                reason << name << " asks for ghosts in " << needs.dim << "D, the run is "
                       << core::kDim << "D";
            }
        }
        return reason.str();
    }

    // Reason to refuse the solid's interface sample points, or empty.
    static std::string check_interface(const coupling::InterfaceDescription& points,
                                       const std::string& name) {
        std::ostringstream reason;
        if (points.size() == 0) {
            reason << name << " defined no interface points (nothing to couple)";
            return reason.str();
        }
        std::vector<core::ParticleId> ids = points.ids;
        std::sort(ids.begin(), ids.end());
        if (const auto twin = std::adjacent_find(ids.begin(), ids.end()); twin != ids.end()) {
            reason << name << " defined interface point id " << *twin << " twice";
            return reason.str();
        }
        for (std::size_t i = 0; i < points.size(); ++i) {
            if (!(points.volumes[i] > 0.0) || !std::isfinite(points.volumes[i]) ||
                !points.reference_positions[i].allFinite()) {
                reason << name << " defined interface point " << points.ids[i] << " with volume "
                       << points.volumes[i] << " at (" << points.reference_positions[i].transpose()
                       << "): volumes must be finite and > 0, positions finite";
                return reason.str();
            }
        }
        return reason.str();
    }

    coupling::Welcome make_welcome() const {
        coupling::Welcome welcome;
        welcome.t_begin = settings.t_begin;
        welcome.t_end = settings.t_end;
        welcome.window_size = settings.window;
        welcome.window_count = schedule.count();
        welcome.scheme = settings.scheme;
        welcome.output_interval = settings.output_interval;
        welcome.probe_interval = settings.probe_interval;
        welcome.timeout = settings.timeout;
        welcome.heartbeat_interval = settings.heartbeat_interval;
        welcome.case_name = settings.case_name;
        welcome.restart_window = restart_window;
        return welcome;
    }

    // The solid's InterfaceDefinition, which answers its Welcome.
    void receive_interface() {
        Peer& solid = peer(Role::solid);
        Envelope envelope = receive_from(Role::solid, 0, "its InterfaceDefinition");
        auto* definition = std::get_if<coupling::InterfaceDefinition>(&envelope.body);
        if (definition == nullptr || envelope.window != 0) {
            throw CouplingError(
                "coupler: protocol error: expected the InterfaceDefinition of " + solid.name +
                " after its Welcome, got " + std::string(coupling::body_name(envelope.body)) +
                " of window " + std::to_string(envelope.window) + " (a solid of " +
                coupling::protocol_name(1) + " sends its interface in Hello; rebuild it for " +
                coupling::protocol_name(coupling::kProtocolVersion) + ")");
        }
        const std::string reason = check_interface(definition->points, solid.name);
        if (!reason.empty()) {
            throw CouplingError("coupler: " + reason);
        }
        solid_interface = std::move(definition->points);
        if (!options.quiet) {
            log_info(solid.name + " defined " + std::to_string(solid_interface.size()) +
                     " interface points");
        }
    }

    void handshake() {
        const Clock::time_point started = Clock::now();
        while (!peer(Role::fluid).connected || !peer(Role::solid).connected) {
            check_stop();
            if (seconds_since(started) > settings.timeout) {
                std::ostringstream what;
                what << "coupler: no Hello from ";
                if (!peer(Role::fluid).connected && !peer(Role::solid).connected) {
                    what << "either participant";
                } else {
                    what << missing_name(peer(Role::fluid).connected ? Role::solid : Role::fluid);
                }
                what << " within " << settings.timeout << " s on " << options.bind_endpoint
                     << " (were the solvers started with --coupler pointing here?)";
                throw CouplingError(what.str());
            }
            send_heartbeats();
            auto message = poll_once(settings.heartbeat_interval);
            if (!message) {
                continue;
            }
            const auto& [identity, bytes] = *message;
            if (Peer* known = find_peer(identity)) {
                std::optional<Envelope> admitted = admit(*known, bytes);
                if (!admitted) {
                    continue;
                }
                Envelope& envelope = *admitted;
                if (auto* abort = std::get_if<coupling::Abort>(&envelope.body)) {
                    throw PeerAborted("coupler: " + known->name +
                                          " gave up during the handshake: " + abort->reason,
                                      known->hello.role);
                }
                continue; // heartbeats while the other one connects
            }
            Envelope envelope;
            try {
                envelope = coupling::decode(bytes, "a new peer");
            } catch (const CouplingError& error) {
                // Not one of ours (e.g. a port scanner on a tcp:// endpoint): not fatal.
                log_warning(std::string("ignored: ") + error.what());
                continue;
            }
            auto* hello = std::get_if<coupling::Hello>(&envelope.body);
            if (hello == nullptr) {
                log_warning("ignoring a " + std::string(coupling::body_name(envelope.body)) +
                            " from an unknown peer (not a Hello)");
                continue;
            }
            const std::string name =
                std::string(coupling::to_string(hello->role)) + " '" + hello->solver_name + "'";
            // A connection may claim only the role of the key it authenticated with, and a role
            // only once: a refusal is logged and changes nothing in the run.
            std::string refusal;
            if (secure && last_user_id != coupling::to_string(hello->role)) {
                refusal = name + " connected with the " + last_user_id + "'s key: a key is " +
                          "accepted only for its own role";
            } else if (peer(hello->role).connected) {
                refusal = "a " + std::string(coupling::to_string(hello->role)) + " participant (" +
                          peer(hello->role).name + ") is already connected";
            }
            const std::string reason =
                refusal.empty() ? check_hello(envelope, *hello, name) : refusal;
            if (!reason.empty()) {
                Peer rejected;
                rejected.identity = identity;
                rejected.name = name;
                rejected.connected = false;
                try {
                    send_to(rejected,
                            Envelope{coupling::kProtocolVersion, 0, 0, coupling::Reject{reason}});
                } catch (const CouplingError&) {
                    // It left already.
                }
                // Whoever can reach the endpoint must not be able to end the run: a refused
                // Hello is logged and the coupler waits on for the real participant (within
                // coupling.timeout); a misconfigured participant stops by its Reject.
                log_warning("rejected " + name + ": " + reason + "; waiting on for a " +
                            std::string(coupling::to_string(hello->role)) + " participant");
                continue;
            }
            Peer& p = peer(hello->role);
            p.connected = true;
            p.identity = identity;
            p.name = name;
            p.hello = std::move(*hello);
            p.session = coupling::LinkSession{};
            (void)p.session.accept(envelope); // the Hello opens its sequence
            record_message(p, 'R', envelope, bytes);
            p.last_heard = Clock::now();
            p.last_sent = Clock::now() - std::chrono::hours(1);
            if (!options.quiet) {
                log_info(name + " connected");
            }
        }
        energy_bound = peer(Role::fluid).hello.available_energy;
        if (settings.energy_check && !(energy_bound > 0.0)) {
            log_warning(peer(Role::fluid).name +
                        " announced no available energy: the interface-energy check is off");
        }
        // The solid first: it places its interface points by the fluid's needs, which the
        // fluid then receives in its own Welcome.
        coupling::Welcome welcome = make_welcome();
        welcome.ghost_requirements = peer(Role::fluid).hello.ghost_requirements;
        send(Role::solid, 0, std::move(welcome));
        receive_interface();
        welcome = make_welcome();
        welcome.solid_interface = solid_interface;
        send(Role::fluid, 0, std::move(welcome));
    }

    // ---- windows --------------------------------------------------------------------

    // Wait for `role`'s Advanced of window `window_index`.
    Advanced receive_advanced(Role role, std::int64_t window_index) {
        return check_advanced(role, receive_from(role, window_index, "its Advanced"), window_index);
    }

    // The next message of `role` other than a Heartbeat (`awaited`: what it should be, for
    // messages); messages of the other peer are kept for later. Deadlines apply to every
    // connected peer; an Abort throws.
    Envelope receive_from(Role role, std::int64_t window_index, const std::string& awaited) {
        Peer& expected = peer(role);
        for (;;) {
            if (expected.pending) {
                Envelope envelope = std::move(*expected.pending);
                expected.pending.reset();
                return envelope;
            }
            check_stop();
            for (Peer& p : peers) {
                if (seconds_since(p.last_heard) > settings.timeout) {
                    std::ostringstream what;
                    what << "coupler: no message from " << p.name << " for " << settings.timeout
                         << " s (" << (&p == &expected ? "waiting for " + awaited : "idle")
                         << " in window " << window_index
                         << ", t = " << schedule.begin(std::max<std::int64_t>(window_index, 1))
                         << " s): "
                         << (p.link_down ? "its connection was lost and not re-made"
                                         : "its connection is open, but nothing arrives on it");
                    throw CouplingError(what.str());
                }
            }
            send_heartbeats();
            auto message = poll_once(settings.heartbeat_interval);
            if (!message) {
                continue;
            }
            const auto& [identity, bytes] = *message;
            Peer* from = find_peer(identity);
            if (from == nullptr) {
                // A late participant: refuse its Hello (once), the run is in progress; any
                // other message from a stranger is dropped.
                bool is_hello = false;
                try {
                    is_hello = std::holds_alternative<coupling::Hello>(
                        coupling::decode(bytes, "a new peer").body);
                } catch (const CouplingError&) {
                }
                if (!is_hello) {
                    continue;
                }
                log_warning("refused a participant that connected during the run");
                Peer stranger;
                stranger.identity = identity;
                stranger.name = "a new participant";
                try {
                    send_to(stranger, Envelope{coupling::kProtocolVersion, 0, 0,
                                               coupling::Reject{"a coupled run is already in "
                                                                "progress on this endpoint"}});
                } catch (const CouplingError&) {
                }
                continue;
            }
            std::optional<Envelope> admitted = admit(*from, bytes);
            if (!admitted) {
                continue;
            }
            Envelope envelope = std::move(*admitted);
            if (auto* abort = std::get_if<coupling::Abort>(&envelope.body)) {
                throw PeerAborted("coupler: " + from->name + " failed in window " +
                                      std::to_string(envelope.window) + ": " + abort->reason,
                                  from->hello.role);
            }
            if (from != &expected) {
                if (from->pending) {
                    throw CouplingError("coupler: protocol error: " + from->name + " sent " +
                                        std::string(coupling::body_name(envelope.body)) +
                                        " for window " + std::to_string(envelope.window) +
                                        " before its previous message was used");
                }
                from->pending = std::move(envelope);
                continue;
            }
            return envelope;
        }
    }

    Advanced check_advanced(Role role, Envelope envelope, std::int64_t window_index) {
        Peer& p = peer(role);
        auto* advanced = std::get_if<Advanced>(&envelope.body);
        if (advanced == nullptr || envelope.window != window_index) {
            throw CouplingError("coupler: protocol error: expected Advanced of window " +
                                std::to_string(window_index) + " from " + p.name + ", got " +
                                std::string(coupling::body_name(envelope.body)) + " of window " +
                                std::to_string(envelope.window));
        }
        if (window_index > 0) {
            // Both sides land on the window end exactly (equal substeps); allow round-off.
            const double t_expected = schedule.end(window_index);
            if (std::abs(advanced->t - t_expected) > 1e-9 * schedule.size(window_index)) {
                std::ostringstream what;
                what << std::setprecision(17) << "coupler: " << p.name
                     << " reports t = " << advanced->t << " s at the end of window " << window_index
                     << ", expected t = " << t_expected << " s";
                throw CouplingError(what.str());
            }
        }
        const std::size_t n = solid_interface.size();
        const coupling::InterfaceData& data = advanced->data;
        auto require = [&](std::size_t size, std::string_view field) {
            if (size != n) {
                throw CouplingError("coupler: " + p.name + " sent " + std::to_string(size) + " " +
                                    std::string(field) + " in window " +
                                    std::to_string(window_index) + ", the interface has " +
                                    std::to_string(n) + " particles");
            }
        };
        if (role == Role::solid) {
            require(data.positions.size(), "positions");
            require(data.velocities.size(), "velocities");
            require(data.accelerations.size(), "accelerations");
        } else {
            require(data.forces.size(), "forces");
            if (!data.pressures.empty()) {
                require(data.pressures.size(), "pressures");
            }
        }
        return std::move(*advanced);
    }

    void open_windows_csv() {
        if (options.output_dir.empty()) {
            return;
        }
        const auto file = options.output_dir / "windows.csv";
        windows_csv.open(file);
        if (!windows_csv) {
            throw core::Error("coupler: cannot write " + file.string());
        }
        windows_csv << "window,t_begin,t_end,fluid_substeps,solid_substeps,fluid_wall_s,"
                       "solid_wall_s";
        for (int d = 0; d < core::kDim; ++d) {
            windows_csv << ",force_sum_"
                        << "xyz"[d];
        }
        // window_wall_s: the coupler's wall time from the first request of the window to the
        // last answer (compute of both participants + communication + waiting). Then the
        // interface energy up to the window end (coupling/include/fsi/coupling/
        // interface_energy.hpp): work on the solid, of the fluid, created, and
        // max(work on the solid, created) / the fluid's available energy.
        // Then the interface residual (interface_residual.hpp): |r_n|, |x_n - x_{n-1}|,
        // cos(r_n, r_{n-1}) and the amplification factor (NaN while the residual has not
        // alternated for coupling.residual_windows consecutive windows).
        windows_csv << ",window_wall_s,work_solid,work_fluid,energy_created,energy_ratio,"
                       "residual,residual_step,residual_cosine,residual_amplification\n"
                    << std::setprecision(17);
    }

    void log_window(std::int64_t n, const Advanced& fluid, const Advanced& solid,
                    double window_wall_seconds) {
        if (!windows_csv.is_open()) {
            return;
        }
        core::Vec sum = core::Vec::Zero();
        for (const core::Vec& f : fluid.data.forces) { // fixed order: deterministic
            sum += f;
        }
        windows_csv << n << "," << schedule.begin(n) << "," << schedule.end(n) << ","
                    << fluid.substeps << "," << solid.substeps << "," << fluid.wall_seconds << ","
                    << solid.wall_seconds;
        for (int d = 0; d < core::kDim; ++d) {
            windows_csv << "," << sum[d];
        }
        windows_csv << "," << window_wall_seconds << "," << energy.solid_work() << ","
                    << energy.fluid_work() << "," << energy.created() << "," << energy_ratio()
                    << "," << residual.residual() << "," << residual.step() << ","
                    << residual.cosine() << "," << residual.amplification() << "\n";
        windows_csv.flush();
    }

    CouplerSummary run_windows() {
        CouplerSummary summary = restored_summary;
        check_checkpoint_support();
        // Initial data (window 0): solid state and fluid forces at t_begin; on a restart the
        // data of the restored window, the monitors coming from the checkpoint.
        Advanced fluid = receive_advanced(Role::fluid, restart_window);
        Advanced solid = receive_advanced(Role::solid, restart_window);
        if (restart_window == 0) {
            energy.start(solid.data, fluid.data);
            residual.start(solid.data);
        } else {
            continue_windows_csv();
        }
        core::Progress progress("coupler", settings.t_end, options.quiet);
        const Clock::time_point started = Clock::now();
        const bool serial = settings.scheme == coupling::Scheme::serial_explicit;
        for (std::int64_t n = restart_window + 1; n <= schedule.count(); ++n) {
            window = n;
            const Clock::time_point window_started = Clock::now();
            const double t_begin = schedule.begin(n);
            const double dt = schedule.size(n);
            if (serial) {
                send(Role::fluid, n, AdvanceRequest{t_begin, dt, std::move(solid.data)});
                fluid = receive_advanced(Role::fluid, n);
                send(Role::solid, n, AdvanceRequest{t_begin, dt, fluid.data});
                solid = receive_advanced(Role::solid, n);
            } else {
                send(Role::fluid, n, AdvanceRequest{t_begin, dt, std::move(solid.data)});
                send(Role::solid, n, AdvanceRequest{t_begin, dt, std::move(fluid.data)});
                fluid = receive_advanced(Role::fluid, n);
                solid = receive_advanced(Role::solid, n);
            }
            energy.end_window(fluid.data, solid.data, dt);
            residual.end_window(solid.data, dt);
            log_window(n, fluid, solid, seconds_since(window_started));
            check_energy(n);
            check_residual(n);
            summary.max_amplification =
                std::fmax(summary.max_amplification, residual.amplification());
            summary.max_energy_ratio = std::fmax(summary.max_energy_ratio, energy_ratio());
            summary.windows = n;
            summary.fluid_substeps += fluid.substeps;
            summary.solid_substeps += solid.substeps;
            summary.fluid_wall_seconds += fluid.wall_seconds;
            summary.solid_wall_seconds += solid.wall_seconds;
            summary.critical_compute_seconds +=
                serial ? fluid.wall_seconds + solid.wall_seconds
                       : std::max(fluid.wall_seconds, solid.wall_seconds);
            progress.update(schedule.end(n), n);
            if (settings.checkpoint_interval > 0 && n % settings.checkpoint_interval == 0 &&
                n < schedule.count()) {
                summary.wall_seconds = restored_summary.wall_seconds + seconds_since(started);
                write_checkpoint(n, summary);
            }
        }
        for (Role role : {Role::fluid, Role::solid}) {
            send(role, schedule.count(), coupling::Finish{settings.t_end});
        }
        summary.wall_seconds = restored_summary.wall_seconds + seconds_since(started);
        progress.finish(settings.t_end, schedule.count());
        return summary;
    }

    // ---- checkpoint and restart (docs/coupling.md "Checkpoint and restart") -----------

    CouplerState checkpoint_state(CouplerSummary& summary, std::uintmax_t& windows_csv_bytes) {
        return CouplerState{window, summary, energy, residual, windows_csv_bytes};
    }

    void check_checkpoint_support() const {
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
    void write_checkpoint(std::int64_t n, CouplerSummary& summary) {
        const Clock::time_point started = Clock::now();
        for (Role role : {Role::fluid, Role::solid}) {
            send(role, n, coupling::Checkpoint{coupling::Checkpoint::Action::write, {}});
        }
        std::array<std::string, 2> files;
        for (Role role : {Role::fluid, Role::solid}) {
            Envelope envelope =
                receive_from(role, n, "its checkpoint of window " + std::to_string(n));
            const auto* answer = std::get_if<coupling::Checkpoint>(&envelope.body);
            if (answer == nullptr || answer->action != coupling::Checkpoint::Action::written ||
                envelope.window != n) {
                throw CouplingError("coupler: protocol error: expected Checkpoint WRITTEN of "
                                    "window " +
                                    std::to_string(n) + " from " + peer(role).name + ", got " +
                                    std::string(coupling::body_name(envelope.body)) +
                                    " of window " + std::to_string(envelope.window));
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
            line << std::setprecision(4) << "checkpoint of window " << n
                 << " (t = " << schedule.end(n) << " s) complete in " << seconds_since(started)
                 << " s";
            log_info(line.str());
        }
    }

    // Restart: the coupler's state of the last complete checkpoint in options.restart.
    // Throws core::ConfigError naming the file (none, another case, unreadable).
    void load_restart() {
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

    // Restart: windows.csv continues after the rows of the restored windows.
    void continue_windows_csv() {
        if (options.output_dir.empty()) {
            return;
        }
        const auto file = options.output_dir / "windows.csv";
        core::truncate_output_file(file, restored_windows_csv_bytes);
        windows_csv.open(file, std::ios::binary | std::ios::app);
        if (!windows_csv) {
            throw core::Error("coupler: cannot append to " + file.string());
        }
        windows_csv << std::setprecision(17);
    }

    void abort_all(const std::string& reason, std::optional<Role> skip) noexcept {
        for (Role role : {Role::fluid, Role::solid}) {
            Peer& p = peer(role);
            if (!p.connected || (skip && *skip == role)) {
                continue;
            }
            try {
                send(role, window, coupling::Abort{reason, "the coupler"});
            } catch (...) {
                // The peer is gone already.
            }
        }
    }

    void log_info(const std::string& message) const { core::log_info("coupler", message); }
    void log_warning(const std::string& message) const { core::log_warning("coupler", message); }
};

Coupler::Coupler(CouplerSettings settings, CouplerOptions options)
    : impl_(std::make_unique<Impl>(std::move(settings), std::move(options))) {}

Coupler::~Coupler() = default;

CouplerSummary Coupler::run() {
    try {
        if (impl_->settings.checkpoint_interval > 0 && impl_->options.output_dir.empty()) {
            throw core::ConfigError("coupler: coupling.checkpoint_interval needs an output "
                                    "directory for the checkpoints");
        }
        if (!impl_->options.restart.empty()) {
            impl_->load_restart(); // before anything is bound or written
        }
        impl_->bind();
        if (impl_->options.restart.empty()) {
            impl_->open_windows_csv();
            impl_->open_recording();
        }
        if (!impl_->options.quiet) {
            impl_->log_info("listening on " + impl_->options.bind_endpoint + ": " +
                            std::to_string(impl_->schedule.count()) + " windows of " +
                            std::to_string(impl_->settings.window) + " s, " +
                            std::string(coupling::to_string(impl_->settings.scheme)) + " scheme");
        }
        impl_->handshake();
        return impl_->run_windows();
    } catch (const PeerAborted& error) {
        impl_->abort_all(error.what(), error.origin);
        throw;
    } catch (const std::exception& error) {
        impl_->abort_all(error.what(), std::nullopt);
        throw;
    }
}

} // namespace fsi::coupler
