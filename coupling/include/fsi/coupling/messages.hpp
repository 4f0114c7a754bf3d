#pragma once
// The coupling messages as plain C++ values, and their wire encoding (proto/fsi/v2/fsi.proto).
//
// Solvers and the coupler work with these structs; only coupling/src knows protobuf. Vector
// arrays travel particle-major (x0, y0, x1, y1, ...) with the dimension announced in Hello;
// decode() checks every array length against the particle count and names the sender when
// a message is malformed.

#include "fsi/core/error.hpp"
#include "fsi/core/types.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace fsi::coupling {

// Version of the message protocol spoken by this build (package fsi.v2). Bumped on any
// change a peer of the previous version would misread. Version 1 (fsi.v1) sent the solid's
// interface in its Hello; version 2 has the fluid state its GhostRequirements and the solid
// answer with an InterfaceDefinition after its Welcome.
inline constexpr std::uint32_t kProtocolVersion = 2;

// "fsi.v2" for 2, "fsi.v1" for 1: the package name of a protocol version, for messages.
std::string protocol_name(std::uint32_t version);

// A lost or misbehaving peer, a rejected handshake, an aborted run.
class CouplingError : public core::Error {
  public:
    using core::Error::Error;
};

enum class Role { fluid, solid };
enum class Scheme { serial_explicit, parallel_explicit };

std::string_view to_string(Role role);
std::string_view to_string(Scheme scheme); // "serial" | "parallel" (case-file spelling)

// The solid's interface sample points in the reference configuration (sent once). A particle
// solid may send its own particles; a mesh-based solid places points by GhostRequirements.
struct InterfaceDescription {
    std::vector<core::ParticleId> ids;
    std::vector<core::Vec> reference_positions; // [m]
    std::vector<double> volumes;                // [m^3] (2D: m^2 per unit depth)
    std::size_t size() const { return ids.size(); }
};

// Data of one window in one direction. Solid -> fluid: positions, velocities, accelerations
// at the window end. Fluid -> solid: window-averaged forces and pressures. Unused arrays
// stay empty; used ones have one entry per interface particle.
struct InterfaceData {
    std::vector<core::Vec> positions;     // [m]
    std::vector<core::Vec> velocities;    // [m/s]
    std::vector<core::Vec> accelerations; // [m/s^2]
    std::vector<core::Vec> forces;        // [N] (2D: N per unit depth)
    std::vector<double> pressures;        // [Pa]
};

// What the fluid needs of the solid's interface (docs/coupling.md §7): it takes the solid's
// sample points as its own ghost particles. The fluid states it in Hello; the coupler forwards
// it to the solid in Welcome, so that no solid reads the fluid's settings.
struct GhostRequirements {
    double spacing = 0.0;    // [m] fluid particle spacing: sample points at most this far apart
    double band_depth = 0.0; // [m] fluid kernel support: points down to this depth below the
                             //     wetted surface
    int dim = core::kDim;    // spatial dimension of the fluid
    core::Vec lattice_origin = core::Vec::Zero(); // [m] a site of the fluid's particle lattice
    bool stated() const { return spacing > 0.0 && band_depth > 0.0; }
};

struct Hello {
    Role role = Role::fluid;
    std::string solver_name;
    std::uint32_t protocol_version = kProtocolVersion;
    int dim = core::kDim;
    bool can_checkpoint = false;
    // Writes coordinated checkpoints and restarts from them (SolverAdapter::
    // can_write_checkpoint; docs/coupling.md "Checkpoint and restart").
    bool can_write_checkpoint = false;
    GhostRequirements ghost_requirements; // fluid: what it needs; solid: unused
    // Fluid: energy it can give the solid at t_begin [J; 2D: J/m] (SolverAdapter::
    // available_energy); 0 = unknown (the coupler's energy check is then off).
    double available_energy = 0.0;
};

struct Welcome {
    double t_begin = 0.0;
    double t_end = 0.0;
    double window_size = 0.0;
    std::int64_t window_count = 0;
    Scheme scheme = Scheme::serial_explicit;
    double output_interval = 0.0;
    double probe_interval = 0.0;
    double timeout = 0.0;                 // [s] silence after which a peer counts as lost
    double heartbeat_interval = 0.0;      // [s]
    InterfaceDescription solid_interface; // to the fluid: the solid's sample points
    std::string case_name;
    GhostRequirements ghost_requirements; // to the solid: what the fluid needs
    // Restart: > 0 = restore the checkpoint of this window and continue with the next one.
    std::int64_t restart_window = 0;
};

// The solid's interface sample points, sent right after its Welcome (window 0).
struct InterfaceDefinition {
    InterfaceDescription points;
};

struct Reject {
    std::string reason;
};

struct AdvanceRequest {
    double t_begin = 0.0;
    double dt_window = 0.0;
    InterfaceData data;
};

struct Advanced {
    double t = 0.0;
    InterfaceData data;
    std::int64_t substeps = 0;
    double wall_seconds = 0.0;
};

// save / restore: implicit schemes (in memory). write / written / commit: coordinated
// checkpoint files at the end of the envelope's window (docs/coupling.md "Checkpoint and
// restart"): the coupler asks (write), each participant answers when its file is complete
// (written, with its path), the coupler marks the checkpoint complete and says so (commit).
struct Checkpoint {
    enum class Action { save, restore, write, written, commit };
    Action action = Action::save;
    std::string path = {}; // written: the participant's checkpoint file
};

struct Abort {
    std::string reason;
    std::string origin;
};

struct Heartbeat {};

struct Finish {
    double t = 0.0;
};

using Body = std::variant<Hello, Welcome, Reject, AdvanceRequest, Advanced, Checkpoint, Abort,
                          Heartbeat, Finish, InterfaceDefinition>;

// Name of the body type, for messages: "Hello", "AdvanceRequest", ...
std::string_view body_name(const Body& body);

struct Envelope {
    std::uint32_t protocol_version = kProtocolVersion;
    std::int64_t window = 0;    // n >= 1 covers [t_{n-1}, t_n]; 0 = initial data
    std::int32_t iteration = 0; // coupling iteration inside the window
    Body body;
    // Delivery across a re-made connection (link_session.hpp): the sender's sequence number
    // (0 = unsequenced, a Heartbeat), the highest one it received, and "send again" on a
    // re-made connection.
    std::uint64_t sequence = 0;
    std::uint64_t ack = 0;
    bool resync = false;
};

// Serialise to the wire format. Throws CouplingError if an array length does not match the
// interface size (an internal error of the sender, reported before anything is sent).
std::string encode(const Envelope& envelope);

// Parse bytes received from `sender` (named in every error). `dim` is the spatial dimension
// the vector arrays are laid out in. Throws CouplingError for unparsable bytes, a missing
// body, unknown enum values or inconsistent array lengths.
Envelope decode(std::string_view bytes, std::string_view sender, int dim = core::kDim);

// Throws CouplingError naming `sender` if the envelope's protocol version is not ours.
void check_protocol_version(const Envelope& envelope, std::string_view sender);

} // namespace fsi::coupling
