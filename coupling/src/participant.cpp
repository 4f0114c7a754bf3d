#include "fsi/coupling/participant.hpp"

#include <zmq.hpp>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <sstream>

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
    Welcome welcome;
    bool welcomed = false;
    double timeout = 0.0;
    double heartbeat_interval = kHandshakeHeartbeatSeconds;
    Clock::time_point last_sent = Clock::now();
    std::int64_t window = 0; // last window seen, for messages

    void send_bytes(const Envelope& envelope, bool may_drop) {
        const std::string bytes = encode(envelope);
        const auto flags = may_drop ? zmq::send_flags::dontwait : zmq::send_flags::none;
        const auto sent = socket.send(zmq::buffer(bytes), flags);
        if (!sent && !may_drop) {
            throw CouplingError(name + ": could not send to the coupler at " + options.endpoint);
        }
        last_sent = Clock::now();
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
            if (silent > timeout) {
                std::ostringstream what;
                what << name << ": no message from the coupler at " << options.endpoint << " for "
                     << timeout << " s while waiting for " << expecting << " (window " << window
                     << "); is the coupler running and reachable? (deadline: "
                     << (welcomed ? "[coupling] timeout" : "connect timeout") << ")";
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
                coupler_gone = coupler_gone || read_monitor_event() == ZMQ_EVENT_DISCONNECTED;
            }
            if (!coupler_gone) {
                send_heartbeat_if_due();
            }
            zmq::message_t message;
            if ((items[0].revents & ZMQ_POLLIN) == 0 ||
                !socket.recv(message, zmq::recv_flags::dontwait)) {
                if (coupler_gone && (items[0].revents & ZMQ_POLLIN) == 0) {
                    std::ostringstream what;
                    what << name << ": lost the connection to the coupler at " << options.endpoint
                         << " while waiting for " << expecting << " (window " << window
                         << "): the coupler exited or was killed";
                    throw CouplingError(what.str());
                }
                continue;
            }
            last_heard = Clock::now();
            Envelope envelope = decode(message.to_string_view(), "the coupler");
            check_protocol_version(envelope, "the coupler");
            if (std::holds_alternative<Heartbeat>(envelope.body)) {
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
    impl_->socket.set(zmq::sockopt::linger, kLingerMilliseconds);
    impl_->monitor.set(zmq::sockopt::linger, 0);
    const std::string monitor_endpoint = "inproc://fsi-participant-monitor-" +
                                         std::to_string(reinterpret_cast<std::uintptr_t>(this));
    if (zmq_socket_monitor(impl_->socket.handle(), monitor_endpoint.c_str(),
                           ZMQ_EVENT_DISCONNECTED) != 0) {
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
    // A coupler that vanished mid-window is noticed between substeps, not at the window end.
    if (!impl_->coupler_gone && impl_->read_monitor_event() == ZMQ_EVENT_DISCONNECTED) {
        impl_->coupler_gone = true;
    }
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
        throw CouplingError(impl_->name + ": lost the connection to the coupler at " +
                            impl_->options.endpoint + " in window " +
                            std::to_string(impl_->window) + ": the coupler exited or was killed");
    }
    impl_->send_heartbeat_if_due();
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
