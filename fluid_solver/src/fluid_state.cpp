// FluidModel checkpoint and restart: the state that outlives a step, as named datasets
// (core/include/fsi/core/checkpoint_file.hpp). Kept apart from the physics.
//
// What must be stored for a bit-identical continuation, beyond the particles:
//  - the Verlet candidates and the positions they were searched at: a fresh search lists the
//    pairs in another order (cell-visit order of other positions), and the pair order fixes
//    the summation order of every rate;
//  - the step counter, which sets the cadence of the density filter and of the spatial sort;
//  - the shape tensors of the wall ghosts, computed once at the first evaluation;
//  - the last evaluation (rates, ghost fields, neighbour lists, weights), which outputs and
//    the reactions of the coupling read before the next step.
// Scratch arrays rebuilt before they are read (step-start copies, sort buffers, guard
// corrections) are not stored.

#include "fsi/core/checkpoint_file.hpp"
#include "fsi/fluid/fluid_model.hpp"

#include <string>

namespace fsi::fluid {

template <class Archive> void FluidModel::archive_state(Archive& a) {
    a("fluid.time", time_);
    a("fluid.step", step_);
    a("fluid.fallbacks", fallbacks_);
    a("fluid.total_fallbacks", total_fallbacks_);
    a("fluid.wall_shape_ready", scheme_.wall_shape_ready);
    a("fluid.candidates_valid", points_.candidates_valid);
    a("fluid.neighbour_searches", points_.searches);
    a("fluid.guard_events", wall_guard_.events);
    a("fluid.guard_depth", wall_guard_.depth);
    a("fluid.solid_guard_events", solid_guard_.events);
    a("fluid.solid_guard_max_depth", solid_guard_.max_depth);
    a("fluid.sorts", sort_.sorts);
    a("fluid.removed_mass", removed_mass_);
    a("fluid.external_time", ghosts_.external_time);
    a("fluid.blocked_pairs", thin_.blocked_pairs);
    a("fluid.rates_current", rates_current_);
    a("fluid.evaluations", evaluations_);
    // Fluid particles, in storage order.
    a("fluid.x", particles_.x);
    a("fluid.v", particles_.v);
    a("fluid.dvdt", particles_.dvdt);
    a("fluid.rho", particles_.rho);
    a("fluid.p", particles_.p);
    a("fluid.m", particles_.m);
    a("fluid.drhodt", particles_.drhodt);
    a("fluid.tau", particles_.tau);
    a("fluid.fill", particles_.fill); // the next EOS reads it (Tension::free_surface)
    a("fluid.id", particles_.id);
    // Ghosts: prescribed state, the fields of the last evaluation, the impulse of the window.
    a("fluid.ghost.x", ghosts_.x);
    a("fluid.ghost.v", ghosts_.v);
    a("fluid.ghost.a", ghosts_.a);
    a("fluid.ghost.x_ref", ghosts_.x_ref);
    a("fluid.ghost.v_ref", ghosts_.v_ref);
    a("fluid.ghost.a_ref", ghosts_.a_ref);
    a("fluid.ghost.visc", ghosts_.visc);
    a("fluid.ghost.reaction", ghosts_.reaction);
    a("fluid.ghost.impulse", ghosts_.impulse);
    a("fluid.ghost.p", ghosts_.p);
    a("fluid.ghost.rho", ghosts_.rho);
    a("fluid.ghost.m", ghosts_.m);
    a("fluid.ghost.axis", ghosts_.axis);
    a("fluid.ghost.p_plus", ghosts_.p_plus);
    a("fluid.ghost.p_minus", ghosts_.p_minus);
    a("fluid.ghost.sigma_plus", ghosts_.sigma_plus);
    a("fluid.ghost.sigma_minus", ghosts_.sigma_minus);
    a("fluid.ghost.p_over_rho2_plus", ghosts_.p_over_rho2_plus);
    a("fluid.ghost.p_over_rho2_minus", ghosts_.p_over_rho2_minus);
    a("fluid.pair_blocked", thin_.pair_blocked);
    // All points of the last evaluation.
    a("fluid.all.x", points_.x);
    a("fluid.all.origin", points_.origin);
    a("fluid.all.visc_v", fields_.visc_v);
    a("fluid.all.cont_v", fields_.cont_v);
    a("fluid.all.volume", fields_.volume);
    a("fluid.all.mass", fields_.mass);
    a("fluid.all.p_over_rho2", fields_.p_over_rho2);
    a("fluid.all.minv", fields_.minv);
    a("fluid.all.sigma_minv", fields_.sigma_minv);
    a("fluid.all.artificial_stress", fields_.artificial_stress);
    // Verlet candidates and the neighbour list of the last evaluation.
    a("fluid.candidates.offsets", points_.candidates.offsets);
    a("fluid.candidates.indices", points_.candidates.indices);
    a("fluid.candidates.x", points_.candidate_x);
    a("fluid.neighbours.offsets", points_.list.offsets);
    a("fluid.neighbours.indices", points_.list.indices);
    a("fluid.neighbours.weights", points_.weight);
}

void FluidModel::write_state(core::CheckpointWriter& file) const {
    file("fluid.fluid_count", particles_.count());
    file("fluid.ghost_count", ghosts_.count());
    file("fluid.wall_count", ghosts_.wall_count);
    file("fluid.removed", removed_);
    // The archive only reads the members when writing.
    const_cast<FluidModel*>(this)->archive_state(file);
}

void FluidModel::read_state(core::CheckpointReader& file) {
    Index fluid_count = 0;
    Index ghost_count = 0;
    Index wall_count = 0;
    std::int64_t removed = 0;
    file("fluid.fluid_count", fluid_count);
    file("fluid.ghost_count", ghost_count);
    file("fluid.wall_count", wall_count);
    file("fluid.removed", removed);
    // Particles removed through the open top before the checkpoint are missing from it: the
    // counts that must agree are those the two runs started with.
    const std::int64_t started_with = particles_.count() + removed_;
    if (removed < 0 || fluid_count + removed != started_with || ghost_count != ghosts_.count() ||
        wall_count != ghosts_.wall_count) {
        throw core::ConfigError(
            "checkpoint '" + file.file().string() + "' holds " + std::to_string(fluid_count) +
            " fluid particles (" + std::to_string(removed) + " removed before it) and " +
            std::to_string(ghost_count) + " ghosts (" + std::to_string(wall_count) +
            " wall), this run started with " + std::to_string(started_with) + " and has " +
            std::to_string(ghosts_.count()) + " (" + std::to_string(ghosts_.wall_count) +
            "): a checkpoint of another case");
    }
    archive_state(file);
    removed_ = removed;
    last_removed_.clear();
    const auto n = static_cast<std::size_t>(particles_.count());
    const auto g = static_cast<std::size_t>(ghosts_.count());
    if (particles_.x.size() != n || particles_.v.size() != n || particles_.rho.size() != n ||
        particles_.id.size() != n || ghosts_.x.size() != g || ghosts_.impulse.size() != g ||
        fields_.minv.size() != n + g ||
        points_.candidates.offsets.size() > points_.candidate_x.size() + 1) {
        throw core::ConfigError("checkpoint '" + file.file().string() +
                                "': inconsistent fluid array sizes (damaged file?)");
    }
    points_.candidates_restored();
    // Step-start copies and per-step scratch, sized as the constructor sizes them.
    particles_.x_start = particles_.x;
    particles_.v_start = particles_.v;
    particles_.rho_start = particles_.rho;
    solid_guard_.resize_fluid(particles_.count());
}

} // namespace fsi::fluid
