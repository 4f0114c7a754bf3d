#pragma once
// The finite-element solid as a coupling participant (docs/fem_solid.md, docs/coupling.md).
#include "fsi/core/config.hpp"

namespace fsi::fem {

// The coupled run of `fem_solid --coupler ENDPOINT`: throws on failure (after the Abort).
void run_coupled_fem(const core::RunOptions& options);

} // namespace fsi::fem
