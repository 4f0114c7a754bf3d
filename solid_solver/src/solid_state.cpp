// SolidModel checkpoint and restart: the in-memory State (checkpoint/restore, also used by the
// implicit schemes and to undo a failed step) and its file form with the members outside it
// that carry over from one step to the next (core/checkpoint_file.hpp). The derived fields
// (current positions, shape tensors, F, stresses) are recomputed by restore() from the stored
// displacements and intact bonds, exactly as a step computes them.

#include "fsi/core/checkpoint_file.hpp"
#include "fsi/solid/solid_model.hpp"

#include <string>

namespace fsi::solid {

namespace {

template <class Archive, class S> void archive_state(Archive& a, S& state) {
    a("solid.time", state.time);
    a("solid.step", state.step);
    a("solid.displacement", state.displacement);
    a("solid.velocity", state.velocity);
    a("solid.acceleration", state.acceleration);
    a("solid.internal_force", state.internal_force);
    a("solid.intact", state.intact);
    a("solid.released", state.released);
    a("solid.plastic_strain", state.plastic_strain);
    a("solid.energies.strain", state.energies.strain);
    a("solid.energies.stabilisation", state.energies.stabilisation);
    a("solid.energies.kinetic", state.energies.kinetic);
    a("solid.energies.external_work", state.energies.external_work);
    a("solid.energies.dissipated", state.energies.dissipated);
    a("solid.released_count", state.released_count);
}

} // namespace

SolidModel::State SolidModel::checkpoint() const {
    State s;
    checkpoint(s);
    return s;
}

void SolidModel::checkpoint(State& s) const {
    s.time = time_;
    s.step = step_;
    s.displacement = displacement_;
    s.velocity = velocity_;
    s.acceleration = acceleration_;
    s.internal_force = internal_force_;
    s.intact = bonds_.intact;
    s.released = released_;
    s.plastic_strain = plastic_strain_;
    s.energies = work_;
    s.released_count = released_count_;
}

void SolidModel::restore(const State& s) {
    FSI_ASSERT(s.displacement.size() == displacement_.size());
    time_ = s.time;
    step_ = s.step;
    displacement_ = s.displacement;
    velocity_ = s.velocity;
    acceleration_ = s.acceleration;
    bonds_.intact = s.intact;
    released_ = s.released;
    plastic_strain_ = s.plastic_strain;
    work_ = s.energies;
    released_count_ = s.released_count;
    for (Index i = 0; i < size(); ++i) {
        current_[i] = reference_[i] + displacement_[i];
        if (released_[i]) {
            // As when it was released (update_shape_tensors): no fit, no stress. The derived
            // fields of a released point are not recomputed, so they must not be left from
            // the state before the restore.
            order_[i] = 0;
            fit_[i] = Coefficients::Zero();
            deformation_gradient_[i] = Mat::Identity();
            piola_[i] = Mat::Zero();
            cauchy_[i] = Mat::Zero();
            energy_density_[i] = 0.0;
            for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
                dual_[b] = Basis::Zero();
            }
        }
    }
    update_shape_tensors();
    compute_stress();
    compute_forces();
    internal_force_ = s.internal_force;
}

void SolidModel::write_state(core::CheckpointWriter& file) const {
    const State state = checkpoint();
    file("solid.particle_count", size());
    file("solid.bond_count", static_cast<std::int64_t>(bonds_.intact.size()));
    archive_state(file, state);
    file("solid.coupling_force", coupling_force_);
    file("solid.damping_now", damping_now_);
    file("solid.relaxation_acceleration", relaxation_acceleration_);
    file("solid.relaxation_started", relaxation_started_);
}

void SolidModel::read_state(core::CheckpointReader& file) {
    Index particles = 0;
    std::int64_t bonds = 0;
    file("solid.particle_count", particles);
    file("solid.bond_count", bonds);
    if (particles != size() || bonds != static_cast<std::int64_t>(bonds_.intact.size())) {
        throw core::ConfigError(
            "checkpoint '" + file.file().string() + "' holds " + std::to_string(particles) +
            " solid particles and " + std::to_string(bonds) + " bonds, this run has " +
            std::to_string(size()) + " and " + std::to_string(bonds_.intact.size()) +
            ": a checkpoint of another case");
    }
    State state;
    archive_state(file, state);
    std::vector<Vec> coupling_force;
    std::vector<Vec> relaxation_acceleration;
    file("solid.coupling_force", coupling_force);
    file("solid.relaxation_acceleration", relaxation_acceleration);
    const auto n = static_cast<std::size_t>(size());
    if (state.displacement.size() != n || state.velocity.size() != n ||
        state.acceleration.size() != n || state.internal_force.size() != n ||
        state.released.size() != n || state.intact.size() != bonds_.intact.size() ||
        state.plastic_strain.size() != plastic_strain_.size() || coupling_force.size() != n ||
        relaxation_acceleration.size() != relaxation_acceleration_.size()) {
        throw core::ConfigError("checkpoint '" + file.file().string() +
                                "': inconsistent solid array sizes (damaged file?)");
    }
    file("solid.damping_now", damping_now_);
    file("solid.relaxation_started", relaxation_started_);
    coupling_force_ = std::move(coupling_force);
    relaxation_acceleration_ = std::move(relaxation_acceleration);
    restore(state);
}

} // namespace fsi::solid
