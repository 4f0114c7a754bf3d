#include "fsi/fem/fem_adapter.hpp"

#include "fsi/core/error.hpp"

namespace fsi::fem {

void run_coupled_fem(const core::RunOptions&) {
    throw core::ConfigError("fem_solid: --coupler is not supported yet");
}

} // namespace fsi::fem
