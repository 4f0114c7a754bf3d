#include "fsi/coupling/participant.hpp"

#include "fsi/core/endpoint.hpp"
#include "fsi/core/log.hpp"
#include "fsi/coupling/curve_keys.hpp"
#include "fsi/coupling/link_session.hpp"

#include <zmq.hpp>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <sstream>
#include <unistd.h>

namespace fsi::coupling {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// How long (ms) queued messages may still be delivered when the socket closes.
constexpr int kLingerMilliseconds = 1000;
// Heartbeat cadence before the Welcome told us the run's own.
constexpr double kHandshakeHeartbeatSeconds = 1.0;

// Connection events the participant follows (a lost and a re-made connection, the CURVE
// handshake).
constexpr int kMonitoredEvents =
    ZMQ_EVENT_CONNECTED | ZMQ_EVENT_DISCONNECTED | ZMQ_EVENT_HANDSHAKE_SUCCEEDED |
    ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL |
    ZMQ_EVENT_HANDSHAKE_FAILED_AUTH;

// A routing id that stays this process's across reconnections, so that the coupler knows a
// re-made connection as the same peer: role, process id and a random tag.
std::string routing_id(Role role) {
    std::random_device random;
    std::ostringstream id;
    id << to_string(role) << '-' << ::getpid() << '-' << std::hex << random();
    return id.str();
}

} // namespace

struct Participant::Impl {
    ParticipantOptions options;
    std::string name;
    zmq::context_t context{1};
    zmq::socket_t socket{context, zmq::socket_type::dealer};
    // Connection events of `socket`: a DISCONNECTED means the coupler's process is gone
    // (exited or killed), which is reported at once instead of at the deadline.
    zmq::socket_t monitor{context, zmq::socket_type::pair};
    bool coupler_gone = false;
    // tcp:// only: a connection that breaks is waited for (up to the timeout) and the messages
    // the coupler has not acknowledged are sent again when it is re-made (link_session.hpp).
    bool network = false;
    bool secure = false; // CURVE (tcp:// with a key directory)
    bool link_down = false;
    Clock::time_point down_since;
    std::string handshake_failure; // the last failed CURVE handshake, for the deadline message
    LinkSession session;
    Welcome welcome;
    bool welcomed = false;
    double timeout = 0.0;
    double heartbeat_interval = kHandshakeHeartbeatSeconds;
    Clock::time_point last_sent = Clock::now();
    std::int64_t window = 0; // last window seen, for messages

    void send_bytes(const Envelope& envelope, bool may_drop) {
        const std::string bytes = session.seal(envelope);
        const auto flags = may_drop ? zmq::send_flags::dontwait : zmq::send_flags::none;
        const auto sent = socket.send(zmq::buffer(bytes), flags);
        if (!sent && !may_drop) {
            throw CouplingError(name + ": could not send to the coupler at " + options.endpoint);
        }
        last_sent = Clock::now();
    }

    void send_raw(const std::string& bytes) {
        (void)socket.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
        last_sent = Clock::now();
    }

    // Follow one connection event: a lost connection (ipc://: final; tcp://: waited for), a
    // re-made one (send again what the coupler has not acknowledged), a refused handshake.
    void handle_monitor_event() {
        const int event = read_monitor_event();
        if (event == ZMQ_EVENT_DISCONNECTED) {
            if (!network) {
                coupler_gone = true;
            } else if (!link_down) {
                link_down = true;
                down_since = Clock::now();
                core::log_warning(std::string(to_string(options.role)),
                                  "lost the connection to the coupler at " + options.endpoint +
                                      " in window " + std::to_string(window) + "; waiting up to " +
                                      seconds(timeout) + " for it to be re-made");
            }
        } else if (event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) {
            throw CouplingError(
                name + ": the coupler at " + options.endpoint +
                " refused this participant's CURVE key (" + options.keys_dir.string() + "/" +
                std::string(to_string(options.role)) + ".public is not listed for the " +
                std::string(to_string(options.role)) + " role there)");
        } else if (event == ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL ||
                   event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) {
            handshake_failure =
                "; the CURVE handshake with it failed (is " + options.keys_dir.string() +
                "/coupler.public the key of the coupler at " + options.endpoint + "?)";
        } else if ((event == ZMQ_EVENT_HANDSHAKE_SUCCEEDED ||
                    (event == ZMQ_EVENT_CONNECTED && !secure)) &&
                   link_down) {
            const double down = seconds_since(down_since);
            link_down = false;
            const std::vector<std::string> again = session.unacknowledged();
            for (const std::string& bytes : again) {
                send_raw(bytes);
            }
            Envelope resync{kProtocolVersion, window, 0, Heartbeat{}};
            resync.resync = true;
            send_raw(session.seal(resync));
            std::ostringstream what;
            what << "the connection to the coupler was re-made after " << down << " s; sent "
                 << again.size() << " unacknowledged message(s) again";
            core::log_info(std::string(to_string(options.role)), what.str());
        }
    }

    // A tcp:// connection down for longer than the timeout ends the run.
    void check_link(std::string_view expecting) const {
        if (link_down && seconds_since(down_since) > timeout) {
            std::ostringstream what;
            what << name << ": lost the connection to the coupler at " << options.endpoint
                 << " in window " << window << " and it was not re-made within " << timeout
                 << " s (while waiting for " << expecting << ")";
            throw CouplingError(what.str());
        }
    }

    // One event of the monitor socket (two frames: event id + value, endpoint).
    int read_monitor_event() {
        zmq::message_t event;
        zmq::message_t address;
        if (!monitor.recv(event, zmq::recv_flags::dontwait)) {
            return 0;
        }
        if (event.more()) {
            (void)monitor.recv(address, zmq::recv_flags::dontwait);
        }
        std::uint16_t id = 0;
        if (event.size() >= sizeof(id)) {
            std::memcpy(&id, event.data(), sizeof(id));
        }
        return id;
    }

    void send_heartbeat_if_due() {
        if (seconds_since(last_sent) >= heartbeat_interval) {
            send_bytes(Envelope{kProtocolVersion, window, 0, Heartbeat{}}, true);
        }
    }

    // Wait for the next non-Heartbeat message. `expecting` names it for the error message.
    Envelope wait(std::string_view expecting) {
        Clock::time_point last_heard = Clock::now();
        for (;;) {
            const double silent = seconds_since(last_heard);
            check_link(expecting);
            if (silent > timeout) {
                std::ostringstream what;
                what << name << ": no message from the coupler at " << options.endpoint << " for "
                     << timeout << " s while waiting for " << expecting << " (window " << window
                     << "; deadline: " << (welcomed ? "[coupling] timeout" : "connect timeout")
                     << ")" << handshake_failure;
                throw CouplingError(what.str());
            }
            const double slice = std::min(heartbeat_interval, timeout - silent);
            zmq::pollitem_t items[] = {{static_cast<void*>(socket), 0, ZMQ_POLLIN, 0},
                                       {static_cast<void*>(monitor), 0, ZMQ_POLLIN, 0}};
            const auto slice_ms =
                std::chrono::milliseconds(std::max<long>(1, static_cast<long>(slice * 1000.0)));
            try {
                // Once the coupler is gone, only drain what it sent before (no waiting).
                zmq::poll(items, 2, coupler_gone ? std::chrono::milliseconds(0) : slice_ms);
            } catch (const zmq::error_t& error) {
                if (error.num() == EINTR) {
                    continue;
                }
                throw;
            }
            if ((items[1].revents & ZMQ_POLLIN) != 0) {
                handle_monitor_event();
            }
            if (!coupler_gone && !link_down) {
                send_heartbeat_if_due();
            }
            zmq::message_t message;
            if ((items[0].revents & ZMQ_POLLIN) == 0 ||
                !socket.recv(message, zmq::recv_flags::dontwait)) {
                if (coupler_gone && (items[0].revents & ZMQ_POLLIN) == 0) {
                    std::ostringstream what;
                    what << name << ": the connection to the coupler at " << options.endpoint
                         << " closed while waiting for " << expecting << " (window " << window
                         << "; a local ipc:// connection closes only when the coupler closes "
                            "its socket or its process ends)";
                    throw CouplingError(what.str());
                }
                continue;
            }
            last_heard = Clock::now();
            Envelope envelope = decode(message.to_string_view(), "the coupler");
            check_protocol_version(envelope, "the coupler");
            const LinkSession::Arrival arrival = session.accept(envelope);
            if (envelope.resync) {
                for (const std::string& bytes : session.unacknowledged()) {
                    send_raw(bytes);
                }
            }
            if (arrival == LinkSession::Arrival::gap) {
                // Something the coupler sent was lost: ask for everything not acknowledged.
                Envelope resync{kProtocolVersion, window, 0, Heartbeat{}};
                resync.resync = true;
                send_raw(session.seal(resync));
                continue;
            }
            if (arrival == LinkSession::Arrival::duplicate ||
                std::holds_alternative<Heartbeat>(envelope.body)) {
                continue;
            }
            if (const auto* abort = std::get_if<Abort>(&envelope.body)) {
                throw CouplingError(name + ": run aborted by " + abort->origin + ": " +
                                    abort->reason);
            }
            window = envelope.window;
            return envelope;
        }
    }
};

Participant::Participant(ParticipantOptions options) : impl_(std::make_unique<Impl>()) {
    impl_->options = std::move(options);
    impl_->name =
        std::string(to_string(impl_->options.role)) + " '" + impl_->options.solver_name + "'";
    impl_->timeout = impl_->options.connect_timeout;
    // A too long ipc:// path is said as such before any socket is touched (an outside solver
    // that links this library without the programs' command line gets the same message).
    core::check_ipc_path_length(impl_->options.endpoint, impl_->name + ": coupler endpoint");
    impl_->socket.set(zmq::sockopt::linger, kLingerMilliseconds);
    impl_->monitor.set(zmq::sockopt::linger, 0);
    const std::string monitor_endpoint = "inproc://fsi-participant-monitor-" +
                                         std::to_string(reinterpret_cast<std::uintptr_t>(this));
    impl_->network = is_network_endpoint(impl_->options.endpoint);
    impl_->socket.set(zmq::sockopt::routing_id, routing_id(impl_->options.role));
    if (impl_->network && !impl_->options.keys_dir.empty()) {
        const std::string role(to_string(impl_->options.role));
        impl_->socket.set(zmq::sockopt::curve_serverkey,
                          read_curve_key(impl_->options.keys_dir, "coupler", false));
        impl_->socket.set(zmq::sockopt::curve_publickey,
                          read_curve_key(impl_->options.keys_dir, role, false));
        impl_->socket.set(zmq::sockopt::curve_secretkey,
                          read_curve_key(impl_->options.keys_dir, role, true));
        impl_->secure = true;
    }
    if (impl_->options.max_message_bytes > 0) {
        impl_->socket.set(zmq::sockopt::maxmsgsize, impl_->options.max_message_bytes);
    }
    if (zmq_socket_monitor(impl_->socket.handle(), monitor_endpoint.c_str(), kMonitoredEvents) !=
        0) {
        throw CouplingError(
            impl_->name + ": cannot monitor the coupler connection: " + zmq_strerror(zmq_errno()));
    }
    impl_->monitor.connect(monitor_endpoint);
    try {
        impl_->socket.connect(impl_->options.endpoint);
    } catch (const zmq::error_t& error) {
        throw CouplingError(impl_->name + ": cannot connect to coupler endpoint '" +
                            impl_->options.endpoint + "': " + error.what() +
                            " (expected tcp://HOST:PORT or ipc://PATH)");
    }
}

Participant::~Participant() = default;

const Welcome& Participant::connect(const GhostRequirements& ghost_requirements,
                                    bool can_checkpoint, double available_energy) {
    Hello hello;
    hello.role = impl_->options.role;
    hello.solver_name = impl_->options.solver_name;
    hello.protocol_version = impl_->options.protocol_version;
    hello.dim = impl_->options.dim;
    hello.can_checkpoint = can_checkpoint;
    hello.can_write_checkpoint = impl_->options.can_write_checkpoint;
    hello.ghost_requirements = ghost_requirements;
    hello.available_energy = available_energy;
    impl_->send_bytes(Envelope{impl_->options.protocol_version, 0, 0, std::move(hello)}, false);
    Envelope reply = impl_->wait("the Welcome");
    if (const auto* reject = std::get_if<Reject>(&reply.body)) {
        throw CouplingError(impl_->name + ": rejected by the coupler: " + reject->reason);
    }
    auto* welcome = std::get_if<Welcome>(&reply.body);
    if (welcome == nullptr) {
        throw CouplingError(impl_->name + ": expected Welcome or Reject from the coupler, got " +
                            std::string(body_name(reply.body)));
    }
    impl_->welcome = std::move(*welcome);
    impl_->welcomed = true;
    impl_->timeout = impl_->welcome.timeout;
    impl_->heartbeat_interval = impl_->welcome.heartbeat_interval;
    return impl_->welcome;
}

Envelope Participant::receive() {
    Envelope envelope = impl_->wait("the next instruction");
    if (!std::holds_alternative<AdvanceRequest>(envelope.body) &&
        !std::holds_alternative<Checkpoint>(envelope.body) &&
        !std::holds_alternative<Finish>(envelope.body)) {
        throw CouplingError(impl_->name + ": unexpected " + std::string(body_name(envelope.body)) +
                            " from the coupler in window " + std::to_string(envelope.window));
    }
    return envelope;
}

void Participant::send(std::int64_t window, std::int32_t iteration, Body body) {
    impl_->window = window;
    impl_->send_bytes(Envelope{kProtocolVersion, window, iteration, std::move(body)}, false);
}

void Participant::keep_alive() {
    // A connection lost mid-window is noticed between substeps, not at the window end.
    zmq::pollitem_t items[] = {{static_cast<void*>(impl_->monitor), 0, ZMQ_POLLIN, 0}};
    while (!impl_->coupler_gone && zmq::poll(items, 1, std::chrono::milliseconds(0)) > 0) {
        impl_->handle_monitor_event();
    }
    impl_->check_link("the end of the window");
    if (impl_->coupler_gone) {
        // Whatever the coupler said last (an Abort with its reason) comes before the loss.
        zmq::message_t message;
        while (impl_->socket.recv(message, zmq::recv_flags::dontwait)) {
            const Envelope envelope = decode(message.to_string_view(), "the coupler");
            if (const auto* abort = std::get_if<Abort>(&envelope.body)) {
                throw CouplingError(impl_->name + ": run aborted by " + abort->origin + ": " +
                                    abort->reason);
            }
        }
        throw CouplingError(impl_->name + ": the connection to the coupler at " +
                            impl_->options.endpoint + " closed in window " +
                            std::to_string(impl_->window) +
                            " (a local ipc:// connection closes only when the coupler closes its "
                            "socket or its process ends)");
    }
    if (!impl_->link_down) {
        impl_->send_heartbeat_if_due();
    }
}

void Participant::abort(std::string_view reason) noexcept {
    try {
        impl_->send_bytes(
            Envelope{kProtocolVersion, impl_->window, 0, Abort{std::string(reason), impl_->name}},
            true);
    } catch (...) {
        // Best effort: the coupler will notice the silence anyway.
    }
}

const std::string& Participant::name() const {
    return impl_->name;
}

} // namespace fsi::coupling
