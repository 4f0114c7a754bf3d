#include "fsi/coupling/messages.hpp"

#include "fsi/v2/fsi.pb.h"

#include <sstream>
#include <type_traits>

namespace fsi::coupling {
namespace {

using RepeatedDouble = google::protobuf::RepeatedField<double>;

std::string describe(std::string_view sender, std::string_view what) {
    std::ostringstream out;
    out << "malformed message from " << sender << ": " << what;
    return out.str();
}

// Vec array -> packed doubles, particle-major.
void pack(const std::vector<core::Vec>& values, RepeatedDouble* out) {
    out->Reserve(static_cast<int>(values.size()) * core::kDim);
    for (const core::Vec& v : values) {
        for (int d = 0; d < core::kDim; ++d) {
            out->Add(v[d]);
        }
    }
}

void pack(const std::vector<double>& values, RepeatedDouble* out) {
    out->Reserve(static_cast<int>(values.size()));
    for (double v : values) {
        out->Add(v);
    }
}

// Packed doubles -> Vec array; the length must be count * dim (count < 0: any multiple).
std::vector<core::Vec> unpack_vectors(const RepeatedDouble& in, std::int64_t count,
                                      std::string_view field, std::string_view sender) {
    const auto size = static_cast<std::int64_t>(in.size());
    if (size % core::kDim != 0 || (count >= 0 && size != 0 && size != count * core::kDim)) {
        std::ostringstream what;
        what << field << " has " << size << " values, expected " << count << " x " << core::kDim;
        throw CouplingError(describe(sender, what.str()));
    }
    std::vector<core::Vec> out(static_cast<std::size_t>(size / core::kDim));
    for (std::size_t i = 0; i < out.size(); ++i) {
        for (int d = 0; d < core::kDim; ++d) {
            out[i][d] = in[static_cast<int>(i) * core::kDim + d];
        }
    }
    return out;
}

std::vector<double> unpack_scalars(const RepeatedDouble& in, std::int64_t count,
                                   std::string_view field, std::string_view sender) {
    const auto size = static_cast<std::int64_t>(in.size());
    if (count >= 0 && size != 0 && size != count) {
        std::ostringstream what;
        what << field << " has " << size << " values, expected " << count;
        throw CouplingError(describe(sender, what.str()));
    }
    return {in.begin(), in.end()};
}

void check_size(std::size_t size, std::size_t expected, std::string_view field) {
    if (size != 0 && size != expected) {
        std::ostringstream what;
        what << "cannot send interface data: " << field << " has " << size
             << " entries, the interface has " << expected;
        throw CouplingError(what.str());
    }
}

void to_proto(const InterfaceDescription& in, v2::InterfaceDescription* out) {
    const std::size_t n = in.ids.size();
    if (in.reference_positions.size() != n || in.volumes.size() != n) {
        std::ostringstream what;
        what << "cannot send interface description: " << n << " ids, "
             << in.reference_positions.size() << " reference positions, " << in.volumes.size()
             << " volumes";
        throw CouplingError(what.str());
    }
    out->mutable_ids()->Reserve(static_cast<int>(n));
    for (core::ParticleId id : in.ids) {
        out->add_ids(id);
    }
    pack(in.reference_positions, out->mutable_reference_positions());
    pack(in.volumes, out->mutable_volumes());
}

InterfaceDescription from_proto(const v2::InterfaceDescription& in, std::string_view sender) {
    InterfaceDescription out;
    out.ids.assign(in.ids().begin(), in.ids().end());
    const auto n = static_cast<std::int64_t>(out.ids.size());
    out.reference_positions =
        unpack_vectors(in.reference_positions(), n, "interface.reference_positions", sender);
    out.volumes = unpack_scalars(in.volumes(), n, "interface.volumes", sender);
    if (static_cast<std::int64_t>(out.reference_positions.size()) != n ||
        static_cast<std::int64_t>(out.volumes.size()) != n) {
        throw CouplingError(describe(
            sender, "interface description needs reference_positions and volumes for every id"));
    }
    return out;
}

void to_proto(const GhostRequirements& in, v2::GhostRequirements* out) {
    out->set_spacing(in.spacing);
    out->set_band_depth(in.band_depth);
    out->set_dim(in.dim);
    for (int d = 0; d < core::kDim; ++d) {
        out->add_lattice_origin(in.lattice_origin[d]);
    }
}

GhostRequirements from_proto(const v2::GhostRequirements& in, std::string_view sender) {
    GhostRequirements out;
    out.spacing = in.spacing();
    out.band_depth = in.band_depth();
    out.dim = in.dim();
    if (in.lattice_origin_size() == core::kDim) {
        for (int d = 0; d < core::kDim; ++d) {
            out.lattice_origin[d] = in.lattice_origin(d);
        }
    } else if (in.lattice_origin_size() != 0 && out.dim == core::kDim) {
        throw CouplingError(describe(sender, "ghost_requirements.lattice_origin has " +
                                                 std::to_string(in.lattice_origin_size()) +
                                                 " values, expected " +
                                                 std::to_string(core::kDim)));
    }
    return out;
}

void to_proto(const InterfaceData& in, v2::InterfaceData* out) {
    // All non-empty arrays must describe the same number of particles.
    std::size_t n = 0;
    for (std::size_t size : {in.positions.size(), in.velocities.size(), in.accelerations.size(),
                             in.forces.size(), in.pressures.size()}) {
        n = std::max(n, size);
    }
    check_size(in.positions.size(), n, "positions");
    check_size(in.velocities.size(), n, "velocities");
    check_size(in.accelerations.size(), n, "accelerations");
    check_size(in.forces.size(), n, "forces");
    check_size(in.pressures.size(), n, "pressures");
    pack(in.positions, out->mutable_positions());
    pack(in.velocities, out->mutable_velocities());
    pack(in.accelerations, out->mutable_accelerations());
    pack(in.forces, out->mutable_forces());
    pack(in.pressures, out->mutable_pressures());
}

InterfaceData from_proto(const v2::InterfaceData& in, std::string_view sender) {
    // The particle count is that of the longest array; every other non-empty one must match.
    std::int64_t n = 0;
    for (int size : {in.positions_size() / core::kDim, in.velocities_size() / core::kDim,
                     in.accelerations_size() / core::kDim, in.forces_size() / core::kDim,
                     in.pressures_size()}) {
        n = std::max<std::int64_t>(n, size);
    }
    InterfaceData out;
    out.positions = unpack_vectors(in.positions(), n, "data.positions", sender);
    out.velocities = unpack_vectors(in.velocities(), n, "data.velocities", sender);
    out.accelerations = unpack_vectors(in.accelerations(), n, "data.accelerations", sender);
    out.forces = unpack_vectors(in.forces(), n, "data.forces", sender);
    out.pressures = unpack_scalars(in.pressures(), n, "data.pressures", sender);
    return out;
}

v2::Role to_proto(Role role) {
    return role == Role::fluid ? v2::ROLE_FLUID : v2::ROLE_SOLID;
}

v2::Scheme to_proto(Scheme scheme) {
    return scheme == Scheme::serial_explicit ? v2::SCHEME_SERIAL_EXPLICIT
                                             : v2::SCHEME_PARALLEL_EXPLICIT;
}

v2::Checkpoint::Action to_proto(Checkpoint::Action action) {
    switch (action) {
    case Checkpoint::Action::save:
        return v2::Checkpoint::ACTION_SAVE;
    case Checkpoint::Action::restore:
        return v2::Checkpoint::ACTION_RESTORE;
    case Checkpoint::Action::write:
        return v2::Checkpoint::ACTION_WRITE;
    case Checkpoint::Action::written:
        return v2::Checkpoint::ACTION_WRITTEN;
    case Checkpoint::Action::commit:
        return v2::Checkpoint::ACTION_COMMIT;
    }
    return v2::Checkpoint::ACTION_UNSPECIFIED;
}

Checkpoint::Action from_proto(v2::Checkpoint::Action action, std::string_view sender) {
    switch (action) {
    case v2::Checkpoint::ACTION_SAVE:
        return Checkpoint::Action::save;
    case v2::Checkpoint::ACTION_RESTORE:
        return Checkpoint::Action::restore;
    case v2::Checkpoint::ACTION_WRITE:
        return Checkpoint::Action::write;
    case v2::Checkpoint::ACTION_WRITTEN:
        return Checkpoint::Action::written;
    case v2::Checkpoint::ACTION_COMMIT:
        return Checkpoint::Action::commit;
    default:
        throw CouplingError(describe(sender, "Checkpoint without a known action (" +
                                                 std::to_string(static_cast<int>(action)) + ")"));
    }
}

} // namespace

std::string protocol_name(std::uint32_t version) {
    return "fsi.v" + std::to_string(version);
}

std::string_view to_string(Role role) {
    return role == Role::fluid ? "fluid" : "solid";
}

std::string_view to_string(Scheme scheme) {
    return scheme == Scheme::serial_explicit ? "serial" : "parallel";
}

std::string_view body_name(const Body& body) {
    static constexpr std::string_view names[] = {
        "Hello",      "Welcome", "Reject",    "AdvanceRequest", "Advanced",
        "Checkpoint", "Abort",   "Heartbeat", "Finish",         "InterfaceDefinition"};
    static_assert(std::variant_size_v<Body> == std::size(names));
    return names[body.index()];
}

std::string encode(const Envelope& envelope) {
    v2::Envelope out;
    out.set_protocol_version(envelope.protocol_version);
    out.set_window(envelope.window);
    out.set_iteration(envelope.iteration);
    out.set_sequence(envelope.sequence);
    out.set_ack(envelope.ack);
    out.set_resync(envelope.resync);
    std::visit(
        [&out](const auto& body) {
            using T = std::decay_t<decltype(body)>;
            if constexpr (std::is_same_v<T, Hello>) {
                auto* m = out.mutable_hello();
                m->set_role(to_proto(body.role));
                m->set_solver_name(body.solver_name);
                m->set_protocol_version(body.protocol_version);
                m->set_dim(body.dim);
                m->set_can_checkpoint(body.can_checkpoint);
                m->set_can_write_checkpoint(body.can_write_checkpoint);
                m->set_available_energy(body.available_energy);
                if (body.ghost_requirements.stated()) {
                    to_proto(body.ghost_requirements, m->mutable_ghost_requirements());
                }
            } else if constexpr (std::is_same_v<T, Welcome>) {
                auto* m = out.mutable_welcome();
                m->set_t_begin(body.t_begin);
                m->set_t_end(body.t_end);
                m->set_window_size(body.window_size);
                m->set_window_count(body.window_count);
                m->set_scheme(to_proto(body.scheme));
                m->set_output_interval(body.output_interval);
                m->set_probe_interval(body.probe_interval);
                m->set_timeout(body.timeout);
                m->set_heartbeat_interval(body.heartbeat_interval);
                to_proto(body.solid_interface, m->mutable_solid_interface());
                m->set_case_name(body.case_name);
                m->set_restart_window(body.restart_window);
                if (body.ghost_requirements.stated()) {
                    to_proto(body.ghost_requirements, m->mutable_ghost_requirements());
                }
            } else if constexpr (std::is_same_v<T, InterfaceDefinition>) {
                to_proto(body.points, out.mutable_interface_definition()->mutable_points());
            } else if constexpr (std::is_same_v<T, Reject>) {
                out.mutable_reject()->set_reason(body.reason);
            } else if constexpr (std::is_same_v<T, AdvanceRequest>) {
                auto* m = out.mutable_advance_request();
                m->set_t_begin(body.t_begin);
                m->set_dt_window(body.dt_window);
                to_proto(body.data, m->mutable_data());
            } else if constexpr (std::is_same_v<T, Advanced>) {
                auto* m = out.mutable_advanced();
                m->set_t(body.t);
                to_proto(body.data, m->mutable_data());
                m->set_substeps(body.substeps);
                m->set_wall_seconds(body.wall_seconds);
            } else if constexpr (std::is_same_v<T, Checkpoint>) {
                out.mutable_checkpoint()->set_action(to_proto(body.action));
                out.mutable_checkpoint()->set_path(body.path);
            } else if constexpr (std::is_same_v<T, Abort>) {
                out.mutable_abort()->set_reason(body.reason);
                out.mutable_abort()->set_origin(body.origin);
            } else if constexpr (std::is_same_v<T, Heartbeat>) {
                out.mutable_heartbeat();
            } else if constexpr (std::is_same_v<T, Finish>) {
                out.mutable_finish()->set_t(body.t);
            }
        },
        envelope.body);
    std::string bytes;
    out.SerializeToString(&bytes);
    return bytes;
}

Envelope decode(std::string_view bytes, std::string_view sender, int dim) {
    v2::Envelope in;
    if (!in.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
        throw CouplingError(describe(sender, "not a " + protocol_name(kProtocolVersion) +
                                                 ".Envelope (" + std::to_string(bytes.size()) +
                                                 " bytes)"));
    }
    Envelope out;
    out.protocol_version = in.protocol_version();
    out.window = in.window();
    out.iteration = in.iteration();
    out.sequence = in.sequence();
    out.ack = in.ack();
    out.resync = in.resync();
    switch (in.body_case()) {
    case v2::Envelope::kHello: {
        const auto& m = in.hello();
        Hello hello;
        if (m.role() == v2::ROLE_FLUID) {
            hello.role = Role::fluid;
        } else if (m.role() == v2::ROLE_SOLID) {
            hello.role = Role::solid;
        } else {
            throw CouplingError(describe(sender, "Hello without a role (fluid or solid)"));
        }
        hello.solver_name = m.solver_name();
        hello.protocol_version = m.protocol_version();
        hello.dim = m.dim();
        hello.can_checkpoint = m.can_checkpoint();
        hello.can_write_checkpoint = m.can_write_checkpoint();
        hello.available_energy = m.available_energy();
        // A peer of another dimension is rejected by the receiver; its arrays cannot be laid
        // out in our Vec type, so they are left empty.
        if (hello.dim == dim && m.has_ghost_requirements()) {
            hello.ghost_requirements = from_proto(m.ghost_requirements(), sender);
        }
        out.body = std::move(hello);
        break;
    }
    case v2::Envelope::kWelcome: {
        const auto& m = in.welcome();
        Welcome welcome;
        welcome.t_begin = m.t_begin();
        welcome.t_end = m.t_end();
        welcome.window_size = m.window_size();
        welcome.window_count = m.window_count();
        if (m.scheme() == v2::SCHEME_SERIAL_EXPLICIT) {
            welcome.scheme = Scheme::serial_explicit;
        } else if (m.scheme() == v2::SCHEME_PARALLEL_EXPLICIT) {
            welcome.scheme = Scheme::parallel_explicit;
        } else {
            throw CouplingError(describe(sender, "Welcome with an unknown coupling scheme " +
                                                     std::to_string(m.scheme())));
        }
        welcome.output_interval = m.output_interval();
        welcome.probe_interval = m.probe_interval();
        welcome.timeout = m.timeout();
        welcome.heartbeat_interval = m.heartbeat_interval();
        welcome.solid_interface = from_proto(m.solid_interface(), sender);
        welcome.case_name = m.case_name();
        welcome.restart_window = m.restart_window();
        if (m.has_ghost_requirements()) {
            welcome.ghost_requirements = from_proto(m.ghost_requirements(), sender);
        }
        out.body = std::move(welcome);
        break;
    }
    case v2::Envelope::kInterfaceDefinition:
        out.body = InterfaceDefinition{from_proto(in.interface_definition().points(), sender)};
        break;
    case v2::Envelope::kReject:
        out.body = Reject{in.reject().reason()};
        break;
    case v2::Envelope::kAdvanceRequest: {
        const auto& m = in.advance_request();
        out.body = AdvanceRequest{m.t_begin(), m.dt_window(), from_proto(m.data(), sender)};
        break;
    }
    case v2::Envelope::kAdvanced: {
        const auto& m = in.advanced();
        out.body = Advanced{m.t(), from_proto(m.data(), sender), m.substeps(), m.wall_seconds()};
        break;
    }
    case v2::Envelope::kCheckpoint:
        out.body = Checkpoint{from_proto(in.checkpoint().action(), sender), in.checkpoint().path()};
        break;
    case v2::Envelope::kAbort:
        out.body = Abort{in.abort().reason(), in.abort().origin()};
        break;
    case v2::Envelope::kHeartbeat:
        out.body = Heartbeat{};
        break;
    case v2::Envelope::kFinish:
        out.body = Finish{in.finish().t()};
        break;
    case v2::Envelope::BODY_NOT_SET:
    default:
        throw CouplingError(describe(sender, "envelope without a body"));
    }
    return out;
}

void check_protocol_version(const Envelope& envelope, std::string_view sender) {
    if (envelope.protocol_version != kProtocolVersion) {
        std::ostringstream what;
        what << "protocol version mismatch: " << sender << " speaks protocol version "
             << envelope.protocol_version << " (" << protocol_name(envelope.protocol_version)
             << "), this program speaks version " << kProtocolVersion << " ("
             << protocol_name(kProtocolVersion) << ")";
        throw CouplingError(what.str());
    }
}

} // namespace fsi::coupling
