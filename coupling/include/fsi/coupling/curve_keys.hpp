#pragma once
// CURVE key pairs for coupled runs over tcp:// (ZeroMQ's CurveZMQ: authenticated, encrypted).
//
// A key directory holds one key pair per program, as Z85 text (40 characters, one line):
//   coupler.public  coupler.secret   the coupler's (the participants need coupler.public)
//   fluid.public    fluid.secret     the fluid participant's
//   solid.public    solid.secret     the solid participant's
// Secret files are written with mode 0600. The coupler accepts a connection only from a listed
// public key and only for the role it belongs to; a participant accepts only the coupler whose
// key is coupler.public. Each host needs only its own secret and the public keys it checks:
//   coupler host: coupler.secret, coupler.public, fluid.public, solid.public
//   fluid host:   fluid.secret, fluid.public, coupler.public     (solid host likewise)
// ipc:// runs (one machine, file permissions) are not encrypted. docs/coupling.md §5.

#include <filesystem>
#include <string>
#include <string_view>

namespace fsi::coupling {

struct CurveKeyPair {
    std::string public_key; // Z85, 40 characters
    std::string secret_key; // Z85, 40 characters
};

// Whether this libzmq was built with CURVE.
bool curve_available();

// A fresh key pair. Throws CouplingError if CURVE is not available.
CurveKeyPair generate_curve_key_pair();

// Write `name`.public and `name`.secret (0600) in `directory` (created if needed). Refuses to
// overwrite existing keys unless `force`.
void write_curve_key_pair(const std::filesystem::path& directory, std::string_view name,
                          const CurveKeyPair& pair, bool force);

// Read one key (`name`.public or `name`.secret): a clear CouplingError naming the file when it
// is missing or not a 40-character Z85 key; a secret readable by others is refused.
std::string read_curve_key(const std::filesystem::path& directory, std::string_view name,
                           bool secret);

// "tcp://..." endpoints are secured when a key directory is given; ipc:// and inproc:// never.
bool is_network_endpoint(std::string_view endpoint);

} // namespace fsi::coupling
