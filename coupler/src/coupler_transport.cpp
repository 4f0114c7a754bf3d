// The link to each participant: the ROUTER socket, sends and polls, the delivery sessions
// across a re-made tcp:// connection, deadlines, heartbeats, Abort (coupler_impl.hpp).

#include "coupler_impl.hpp"

#include "fsi/coupling/curve_keys.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <limits>
#include <map>
#include <sstream>

namespace fsi::coupler {

void Coupler::Impl::bind() {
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
            throw CouplingError("coupler: the fluid and the solid have the same public key in " +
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

void Coupler::Impl::send_to(Peer& target, const Envelope& envelope) {
    const std::string bytes = target.session.seal(envelope);
    record_message(target, 'S', envelope, bytes);
    send_bytes(target, bytes, envelope.window);
}

// Send bytes to a peer. Over tcp:// a peer without a connection is waited for (what it
// has not acknowledged is sent again when it is back, see admit()); over ipc:// a closed
// connection is final.
void Coupler::Impl::send_bytes(Peer& target, const std::string& bytes, std::int64_t window_index) {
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
std::size_t Coupler::Impl::message_limit() const {
    if (solid_interface.size() == 0) {
        return std::numeric_limits<std::size_t>::max();
    }
    return 4096 + 2 * solid_interface.size() * (4 * core::kDim + 1) * sizeof(double);
}

// A peer whose tcp:// connection stays down for longer than the timeout ends the run.
void Coupler::Impl::check_link(const Peer& target) const {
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
std::optional<Envelope> Coupler::Impl::admit(Peer& from, const std::string& bytes) {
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

void Coupler::Impl::check_stop() const {
    if (options.stop_requested != nullptr && *options.stop_requested != 0) {
        throw CouplingError("coupler: interrupted by a signal in window " + std::to_string(window) +
                            "; stopping the participants");
    }
}

void Coupler::Impl::send_heartbeats() {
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
std::optional<std::pair<std::string, std::string>> Coupler::Impl::poll_once(double seconds) {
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

Peer* Coupler::Impl::find_peer(const std::string& identity) {
    for (Peer& p : peers) {
        if (p.connected && p.identity == identity) {
            return &p;
        }
    }
    return nullptr;
}

// The next message of `role` other than a Heartbeat (`awaited`: what it should be, for
// messages); messages of the other peer are kept for later. Deadlines apply to every
// connected peer; an Abort throws.
Envelope Coupler::Impl::receive_from(Role role, std::int64_t window_index,
                                     const std::string& awaited) {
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

void Coupler::Impl::abort_all(const std::string& reason, std::optional<Role> skip) noexcept {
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

} // namespace fsi::coupler
