#include "fsi/coupling/participant.hpp"

#include <zmq.hpp>

#include <chrono>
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
            zmq::pollitem_t items[] = {{static_cast<void*>(socket), 0, ZMQ_POLLIN, 0}};
            const auto slice_ms =
                std::chrono::milliseconds(std::max<long>(1, static_cast<long>(slice * 1000.0)));
            try {
                zmq::poll(items, 1, slice_ms);
            } catch (const zmq::error_t& error) {
                if (error.num() == EINTR) {
                    continue;
                }
                throw;
            }
            send_heartbeat_if_due();
            if ((items[0].revents & ZMQ_POLLIN) == 0) {
                continue;
            }
            zmq::message_t message;
            if (!socket.recv(message, zmq::recv_flags::dontwait)) {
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
    try {
        impl_->socket.connect(impl_->options.endpoint);
    } catch (const zmq::error_t& error) {
        throw CouplingError(impl_->name + ": cannot connect to coupler endpoint '" +
                            impl_->options.endpoint + "': " + error.what() +
                            " (expected tcp://HOST:PORT or ipc://PATH)");
    }
}

Participant::~Participant() = default;

const Welcome& Participant::connect(const InterfaceDescription& interface, bool can_checkpoint) {
    Hello hello;
    hello.role = impl_->options.role;
    hello.solver_name = impl_->options.solver_name;
    hello.protocol_version = impl_->options.protocol_version;
    hello.dim = impl_->options.dim;
    hello.can_checkpoint = can_checkpoint;
    hello.interface = interface;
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
