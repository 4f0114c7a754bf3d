// The start of a run: Hello -> Welcome / Reject, the solid's InterfaceDefinition
// (coupler_impl.hpp, docs/coupling.md "Sequence").

#include "coupler_impl.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace fsi::coupler {

std::string Coupler::Impl::missing_name(Role role) const {
    return std::string("the ") + std::string(coupling::to_string(role)) + " participant";
}

// Reason to refuse a Hello, or empty.
std::string Coupler::Impl::check_hello(const Envelope& envelope, const coupling::Hello& hello,
                                       const std::string& name) {
    std::ostringstream reason;
    if (envelope.protocol_version != coupling::kProtocolVersion ||
        hello.protocol_version != coupling::kProtocolVersion) {
        reason << "protocol version mismatch: " << name << " speaks protocol version "
               << hello.protocol_version << " (" << coupling::protocol_name(hello.protocol_version)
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
        if (!needs.stated() || !std::isfinite(needs.spacing) || !std::isfinite(needs.band_depth) ||
            !needs.lattice_origin.allFinite()) {
            reason << name << " stated no usable ghost requirements (spacing " << needs.spacing
                   << " m, band depth " << needs.band_depth
                   << " m; both must be finite and > 0): the solid cannot place its "
                   << "interface points";
        } else if (needs.dim != core::kDim) {
            reason << name << " asks for ghosts in " << needs.dim << "D, the run is " << core::kDim
                   << "D";
        }
    }
    return reason.str();
}

// Reason to refuse the solid's interface sample points, or empty.
std::string Coupler::Impl::check_interface(const coupling::InterfaceDescription& points,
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

coupling::Welcome Coupler::Impl::make_welcome() const {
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
void Coupler::Impl::receive_interface() {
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

void Coupler::Impl::handshake() {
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
        const std::string reason = refusal.empty() ? check_hello(envelope, *hello, name) : refusal;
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

} // namespace fsi::coupler
