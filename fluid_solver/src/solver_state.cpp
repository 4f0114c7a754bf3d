// FluidSolver checkpoint and restart: the state that outlives a step, as named datasets
// (core/include/fsi/core/checkpoint_file.hpp). Kept apart from solver.cpp, the physics.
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
#include "fsi/fluid/solver.hpp"

#include <string>

namespace fsi::fluid {

template <class Archive> void FluidSolver::archive_state(Archive& a) {
    a("fluid.time", time_);
    a("fluid.step", step_);
    a("fluid.fallbacks", fallbacks_);
    a("fluid.total_fallbacks", total_fallbacks_);
    a("fluid.wall_shape_ready", wall_shape_ready_);
    a("fluid.candidates_valid", candidates_valid_);
    a("fluid.neighbour_searches", neighbour_searches_);
    a("fluid.guard_events", guard_events_);
    a("fluid.guard_depth", guard_depth_);
    a("fluid.solid_guard_events", solid_guard_events_);
    a("fluid.solid_guard_max_depth", solid_guard_max_depth_);
    a("fluid.sorts", sorts_);
    a("fluid.external_time", external_time_);
    a("fluid.blocked_pairs", blocked_pairs_);
    // Fluid particles, in storage order.
    a("fluid.x", x_);
    a("fluid.v", v_);
    a("fluid.dvdt", dvdt_);
    a("fluid.rho", rho_);
    a("fluid.p", p_);
    a("fluid.m", m_);
    a("fluid.drhodt", drhodt_);
    a("fluid.tau", tau_);
    a("fluid.id", id_);
    // Ghosts: prescribed state, the fields of the last evaluation, the impulse of the window.
    a("fluid.ghost.x", gx_);
    a("fluid.ghost.v", gv_);
    a("fluid.ghost.a", ga_);
    a("fluid.ghost.x_ref", gx_ref_);
    a("fluid.ghost.v_ref", gv_ref_);
    a("fluid.ghost.a_ref", ga_ref_);
    a("fluid.ghost.visc", gvisc_);
    a("fluid.ghost.reaction", greaction_);
    a("fluid.ghost.impulse", gimpulse_);
    a("fluid.ghost.p", gp_);
    a("fluid.ghost.rho", grho_);
    a("fluid.ghost.m", gm_);
    a("fluid.ghost.axis", gaxis_);
    a("fluid.ghost.p_plus", gp_plus_);
    a("fluid.ghost.p_minus", gp_minus_);
    a("fluid.ghost.sigma_plus", gsigma_plus_);
    a("fluid.ghost.sigma_minus", gsigma_minus_);
    a("fluid.ghost.p_over_rho2_plus", gp_over_rho2_plus_);
    a("fluid.ghost.p_over_rho2_minus", gp_over_rho2_minus_);
    a("fluid.pair_blocked", pair_blocked_);
    // All points of the last evaluation.
    a("fluid.all.x", all_x_);
    a("fluid.all.origin", origin_);
    a("fluid.all.visc_v", visc_v_);
    a("fluid.all.cont_v", cont_v_);
    a("fluid.all.volume", vol_);
    a("fluid.all.mass", mass_all_);
    a("fluid.all.p_over_rho2", p_over_rho2_);
    a("fluid.all.minv", minv_);
    a("fluid.all.sigma_minv", sigma_minv_);
    a("fluid.all.artificial_stress", artificial_stress_);
    // Verlet candidates and the neighbour list of the last evaluation.
    a("fluid.candidates.offsets", candidates_.offsets);
    a("fluid.candidates.indices", candidates_.indices);
    a("fluid.candidates.x", candidate_x_);
    a("fluid.neighbours.offsets", neighbours_.offsets);
    a("fluid.neighbours.indices", neighbours_.indices);
    a("fluid.neighbours.weights", pair_w_);
}

void FluidSolver::write_state(core::CheckpointWriter& file) const {
    file("fluid.fluid_count", nf_);
    file("fluid.ghost_count", ng_);
    file("fluid.wall_count", n_wall_);
    // The archive only reads the members when writing.
    const_cast<FluidSolver*>(this)->archive_state(file);
}

void FluidSolver::read_state(core::CheckpointReader& file) {
    Index fluid_count = 0;
    Index ghost_count = 0;
    Index wall_count = 0;
    file("fluid.fluid_count", fluid_count);
    file("fluid.ghost_count", ghost_count);
    file("fluid.wall_count", wall_count);
    if (fluid_count != nf_ || ghost_count != ng_ || wall_count != n_wall_) {
        throw core::ConfigError("checkpoint '" + file.file().string() + "' holds " +
                                std::to_string(fluid_count) + " fluid particles and " +
                                std::to_string(ghost_count) + " ghosts (" +
                                std::to_string(wall_count) + " wall), this run has " +
                                std::to_string(nf_) + " and " + std::to_string(ng_) + " (" +
                                std::to_string(n_wall_) + "): a checkpoint of another case");
    }
    archive_state(file);
    const auto n = static_cast<std::size_t>(nf_);
    const auto g = static_cast<std::size_t>(ng_);
    if (x_.size() != n || v_.size() != n || rho_.size() != n || id_.size() != n ||
        gx_.size() != g || gimpulse_.size() != g ||
        candidates_.offsets.size() > candidate_x_.size() + 1) {
        throw core::ConfigError("checkpoint '" + file.file().string() +
                                "': inconsistent fluid array sizes (damaged file?)");
    }
    // Step-start copies and per-step scratch, sized as the constructor sizes them.
    x_start_ = x_;
    v_start_ = v_;
    rho_start_ = rho_;
}

} // namespace fsi::fluid
