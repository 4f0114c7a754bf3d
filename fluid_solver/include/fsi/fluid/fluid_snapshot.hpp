#pragma once
// Snapshot output of a fluid run, shared by the standalone run and the coupling adapter.

#include "fsi/core/output.hpp"
#include "fsi/fluid/fluid_model.hpp"

#include <vector>

namespace fsi::fluid {

// Per-particle output of fluid and ghosts in one snapshot: ids 0..n0-1 are the fluid (n0 the
// fluid count at the start), then the ghosts (ids n0 + s); kind 0 = fluid, 1 = fixed wall,
// 2 = moving wall, 3 = external ghost. The fluid rows come first, in id order (the solver stores
// them in its spatially sorted order, FluidModel::fluid_ids()), then the ghosts. While no
// particle has been removed through the open top, row k of every snapshot is particle id k;
// after a removal the snapshot has fewer rows and its "id" dataset names each.
class FluidSnapshot {
  public:
    explicit FluidSnapshot(const FluidModel& solver)
        : initial_fluid_(solver.fluid_count() + static_cast<Index>(solver.removed_count())) {}
    void write(core::SnapshotWriter& writer, const FluidModel& solver) {
        const Index nf = solver.fluid_count();
        const Index n = nf + solver.ghost_count();
        const auto ids = solver.fluid_ids();
        // Storage index of each fluid row, in id order (a counting sort over the ids).
        slot_.assign(static_cast<std::size_t>(initial_fluid_), -1);
        for (Index j = 0; j < nf; ++j) {
            slot_[static_cast<std::size_t>(ids[j])] = j;
        }
        order_.clear();
        for (const Index j : slot_) {
            if (j >= 0) {
                order_.push_back(j);
            }
        }
        ids_.resize(n);
        positions_.resize(n);
        velocity_.resize(n * core::kDim);
        pressure_.resize(n);
        density_.resize(n);
        kind_.resize(n);
        for (Index k = 0; k < n; ++k) { // output row k
            const bool fluid = k < nf;
            const Index j = fluid ? order_[k] : k - nf; // storage index (fluid) or ghost index
            ids_[k] = fluid ? ids[j] : static_cast<core::ParticleId>(initial_fluid_ + j);
            positions_[k] = fluid ? solver.positions()[j] : solver.ghost_positions()[j];
            const Vec v = fluid ? solver.velocities()[j] : solver.ghost_velocities()[j];
            for (int d = 0; d < core::kDim; ++d) {
                velocity_[k * core::kDim + d] = v(d);
            }
            pressure_[k] = fluid ? solver.pressures()[j] : solver.ghost_pressures()[j];
            density_[k] = fluid ? solver.densities()[j] : solver.ghost_densities()[j];
            kind_[k] = fluid ? 0.0 : 1.0 + static_cast<double>(solver.ghost_kinds()[j]);
        }
        const core::FieldView fields[] = {{"velocity", velocity_, core::kDim},
                                          {"pressure", pressure_, 1},
                                          {"density", density_, 1},
                                          {"kind", kind_, 1}};
        writer.write(solver.time(), solver.step_count(), ids_, positions_, fields);
    }

  private:
    Index initial_fluid_ = 0;
    std::vector<Index> slot_, order_;
    std::vector<core::ParticleId> ids_;
    std::vector<Vec> positions_;
    std::vector<double> velocity_, pressure_, density_, kind_;
};

} // namespace fsi::fluid
