#include "fsi/solid/solid_snapshot.hpp"

namespace fsi::solid {

SolidSnapshot::SolidSnapshot(const SolidModel& model, std::span<const Index> band)
    : band_(band.begin(), band.end()) {
    const std::size_t n = static_cast<std::size_t>(model.size());
    ids_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        ids_[k] = static_cast<core::ParticleId>(k);
    }
    displacement_.resize(n * kDim);
    velocity_.resize(n * kDim);
    stress_.resize(n * kStressComponents);
    damage_.resize(n);
    reference_.resize(n * kDim);
    released_.resize(n);
    interface_.assign(n, 0.0);
    force_.assign(n * kDim, 0.0);
    pressure_.assign(n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
        for (int d = 0; d < kDim; ++d) {
            reference_[k * kDim + d] = model.reference_positions()[k][d];
        }
    }
    for (Index i : band_) {
        interface_[static_cast<std::size_t>(i)] = 1.0;
    }
}

void SolidSnapshot::write(core::SnapshotWriter& writer, const SolidModel& model,
                          std::span<const Vec> forces, std::span<const double> pressures) {
    const std::size_t n = static_cast<std::size_t>(model.size());
    model.damage(damage_);
    for (std::size_t k = 0; k < n; ++k) {
        for (int d = 0; d < kDim; ++d) {
            displacement_[k * kDim + d] = model.displacements()[k][d];
            velocity_[k * kDim + d] = model.velocities()[k][d];
        }
        const Mat& s = model.cauchy_stresses()[k];
        double* out = &stress_[k * kStressComponents];
        if constexpr (kDim == 2) {
            out[0] = s(0, 0);
            out[1] = s(1, 1);
            out[2] = s(0, 1);
        } else {
            out[0] = s(0, 0);
            out[1] = s(1, 1);
            out[2] = s(kDim - 1, kDim - 1);
            out[3] = s(0, 1);
            out[4] = s(1, kDim - 1);
            out[5] = s(0, kDim - 1);
        }
        released_[k] = model.released()[k];
    }
    for (std::size_t b = 0; b < band_.size() && b < forces.size(); ++b) {
        const std::size_t k = static_cast<std::size_t>(band_[b]);
        for (int d = 0; d < kDim; ++d) {
            force_[k * kDim + d] = forces[b][d];
        }
    }
    for (std::size_t b = 0; b < band_.size() && b < pressures.size(); ++b) {
        pressure_[static_cast<std::size_t>(band_[b])] = pressures[b];
    }
    const core::FieldView fields[] = {{"displacement", displacement_, kDim},
                                      {"velocity", velocity_, kDim},
                                      {"stress", stress_, kStressComponents},
                                      {"damage", damage_, 1},
                                      {"reference_position", reference_, kDim},
                                      {"released", released_, 1},
                                      {"interface", interface_, 1},
                                      {"fluid_force", force_, kDim},
                                      {"fluid_pressure", pressure_, 1}};
    writer.write(model.time(), model.step_count(), ids_, model.positions(), fields);
}

} // namespace fsi::solid
