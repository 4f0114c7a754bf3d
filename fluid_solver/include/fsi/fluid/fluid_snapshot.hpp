#pragma once
// Snapshot output of a fluid run, shared by the standalone run and the coupling adapter.

#include "fsi/core/output.hpp"
#include "fsi/fluid/fluid_model.hpp"

#include <vector>

namespace fsi::fluid {

// Per-particle output of fluid and ghosts in one snapshot: ids 0..nf-1 are the fluid, then
// the ghosts; kind 0 = fluid, 1 = fixed wall, 2 = moving wall, 3 = external ghost. Row k of
// every snapshot is particle id k: the fluid is written in id order (the solver stores it in
// its spatially sorted order, FluidModel::fluid_ids()).
class FluidSnapshot {
  public:
    explicit FluidSnapshot(const FluidModel& solver) {
        const std::size_t n = static_cast<std::size_t>(solver.fluid_count() + solver.ghost_count());
        ids_.resize(n);
        for (std::size_t k = 0; k < n; ++k) {
            ids_[k] = static_cast<core::ParticleId>(k);
        }
        positions_.resize(n);
        velocity_.resize(n * core::kDim);
        pressure_.resize(n);
        density_.resize(n);
        kind_.resize(n);
    }
    void write(core::SnapshotWriter& writer, const FluidModel& solver) {
        const Index nf = solver.fluid_count();
        const Index n = nf + solver.ghost_count();
        const auto ids = solver.fluid_ids();
        for (Index j = 0; j < n; ++j) {
            const bool fluid = j < nf;
            const Index s = j - nf;
            const Index k = fluid ? static_cast<Index>(ids[j]) : j; // output row
            positions_[k] = fluid ? solver.positions()[j] : solver.ghost_positions()[s];
            const Vec v = fluid ? solver.velocities()[j] : solver.ghost_velocities()[s];
            for (int d = 0; d < core::kDim; ++d) {
                velocity_[k * core::kDim + d] = v(d);
            }
            pressure_[k] = fluid ? solver.pressures()[j] : solver.ghost_pressures()[s];
            density_[k] = fluid ? solver.densities()[j] : solver.ghost_densities()[s];
            kind_[k] = fluid ? 0.0 : 1.0 + static_cast<double>(solver.ghost_kinds()[s]);
        }
        const core::FieldView fields[] = {{"velocity", velocity_, core::kDim},
                                          {"pressure", pressure_, 1},
                                          {"density", density_, 1},
                                          {"kind", kind_, 1}};
        writer.write(solver.time(), solver.step_count(), ids_, positions_, fields);
    }

  private:
    std::vector<core::ParticleId> ids_;
    std::vector<Vec> positions_;
    std::vector<double> velocity_, pressure_, density_, kind_;
};

} // namespace fsi::fluid
