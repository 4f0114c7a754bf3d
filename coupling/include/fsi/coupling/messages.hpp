#pragma once
// The coupling messages as plain C++ values, and their wire encoding (proto/fsi/v1/fsi.proto).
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

// Version of the message protocol spoken by this build (package fsi.v1). Bumped on any
// change a peer of the previous version would misread.
inline constexpr std::uint32_t kProtocolVersion = 1;

// A lost or misbehaving peer, a rejected handshake, an aborted run.
class CouplingError : public core::Error {
  public:
    using core::Error::Error;
};

enum class Role { fluid, solid };
enum class Scheme { serial_explicit, parallel_explicit };

std::string_view to_string(Role role);
std::string_view to_string(Scheme scheme); // "serial" | "parallel" (case-file spelling)

// The solid's interface particles in the reference configuration (sent once).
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

struct Hello {
    Role role = Role::fluid;
    std::string solver_name;
    std::uint32_t protocol_version = kProtocolVersion;
    int dim = core::kDim;
    bool can_checkpoint = false;
    InterfaceDescription interface; // empty for the fluid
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
    double timeout = 0.0;            // [s] silence after which a peer counts as lost
    double heartbeat_interval = 0.0; // [s]
    InterfaceDescription solid_interface;
    std::string case_name;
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

struct Checkpoint {
    enum class Action { save, restore };
    Action action = Action::save;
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
                          Heartbeat, Finish>;

// Name of the body type, for messages: "Hello", "AdvanceRequest", ...
std::string_view body_name(const Body& body);

struct Envelope {
    std::uint32_t protocol_version = kProtocolVersion;
    std::int64_t window = 0;    // n >= 1 covers [t_{n-1}, t_n]; 0 = initial data
    std::int32_t iteration = 0; // coupling iteration inside the window
    Body body;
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
