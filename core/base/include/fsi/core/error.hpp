#pragma once
// Two error channels (STYLE.md rule 9):
//  - fsi::core::Error and its subclasses for user-facing errors (bad input, lost peer,
//    unstable run): always on, with a message that names the file/key/peer/particle.
//  - FSI_ASSERT for internal invariants (debug builds only).

#include <cassert>
#include <stdexcept>
#include <string>

namespace fsi::core {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A case file (or --set override) that is malformed or non-physical.
class ConfigError : public Error {
public:
    using Error::Error;
};

// The simulation itself failed: NaN, particle outside the domain, density collapse...
class SimulationError : public Error {
public:
    using Error::Error;
};

} // namespace fsi::core

#define FSI_ASSERT(cond) assert(cond)
