#pragma once
// ULPH fluid model (paper §2.1, §2.3, §2.4): weakly compressible Navier-Stokes with the
// nonlocal operators (2-12..2-15) in the current configuration, fixed/moving wall ghosts and
// external moving ghosts (the solid's interface band in a coupled run), predictor-corrector
// time integration (2-47).
//
// The model is state plus passes (docs/architecture.md):
//   state   - FluidParticles (fluid_particles.hpp), GhostSet (ghost_set.hpp), the points and
//             neighbour lists of an evaluation (NeighbourCache, neighbour_cache.hpp) and the
//             per-point fields of the pair loops (PointFields, point_fields.hpp);
//   scheme  - the rates: UlphScheme (ulph_scheme.hpp; pair forces in src/pair_forces.hpp);
//   steps   - the integrator (step(), predictor_corrector.cpp), the equation of state, the
//             periodic wrap and the spatial sort (fluid_particles.hpp), the thin-structure
//             pair blocking (thin_structures.hpp), the density filter (density_filter.hpp),
//             and the nets a case switches on: WallGuard (wall_guard.hpp), SolidGuard
//             (solid_guard.hpp).
// This class owns them and keeps their order; its public interface is what the case runner,
// the coupling adapter, the probes, the snapshots and the tests use.
//
// Ghost particles: pressure by (2-42) (with the wall acceleration), density by the exact
// inverse of the Tait EOS, mass rho V0 (2-45). Ghost shape tensors are computed from ghosts
// of the same group only (DESIGN.md §4). External ghosts: positions/velocities/accelerations/
// volumes supplied from outside each step (set_external_state); the model returns the exact
// pairwise reaction of the fluid-ghost pair forces on each of them (external_reactions()).
//
// Deterministic: every loop is a per-particle gather over a neighbour list in a fixed order
// (that of the cells visited by the search; it depends on the positions only).

#include "fsi/core/kernel.hpp"
#include "fsi/core/neighbour_search.hpp"
#include "fsi/core/types.hpp"
#include "fsi/fluid/fluid_parameters.hpp"
#include "fsi/fluid/fluid_particles.hpp"
#include "fsi/fluid/ghost_set.hpp"
#include "fsi/fluid/neighbour_cache.hpp"
#include "fsi/fluid/particle_shifting.hpp"
#include "fsi/fluid/point_fields.hpp"
#include "fsi/fluid/solid_guard.hpp"
#include "fsi/fluid/thin_structures.hpp"
#include "fsi/fluid/ulph_scheme.hpp"
#include "fsi/fluid/wall_guard.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace fsi::core {
class CheckpointWriter;
class CheckpointReader;
} // namespace fsi::core

namespace fsi::fluid {

class FluidModel {
  public:
    FluidModel(const FluidParameters& parameters, const FluidInit& fluid, const WallInit& walls,
               const WallMotion& motion);

    // External ghosts (the solid's interface band): declared once before the first step.
    // Returns the index of the first one among external ghosts (0 for the first call).
    void add_external_ghosts(std::span<const Vec> positions, std::span<const double> volumes,
                             bool no_slip);
    // Their state at `time`; inside a step they move kinematically from it:
    // x(t) = x + v (t - time) + a (t - time)^2 / 2, v(t) = v + a (t - time).
    void set_external_state(double time, std::span<const Vec> positions,
                            std::span<const Vec> velocities, std::span<const Vec> accelerations);
    // Force on each external ghost from the fluid [N/m in 2D] at the last rate evaluation
    // (minus the sum of the pair forces f_Is it exerts on its fluid neighbours).
    std::span<const Vec> external_reactions() const;
    // Impulse delivered to each external ghost since the last reset [N s/m]: the sum over
    // steps of dt times the reaction of the corrector stage (Verlet: the mean of the reactions
    // at the two ends of the step), which is exactly what the fluid momentum update used; so fluid
    // momentum change + impulse = time integral of gravity.
    std::span<const Vec> external_impulses() const;
    void reset_external_impulses();
    std::span<const double> external_pressures() const;

    // One step of size dt with the case's integrator: predictor-corrector (2-47, two rate
    // evaluations) or velocity Verlet (one). On NaN/Inf, a particle leaving the
    // domain or a density collapse the state of the step start is restored and a
    // SimulationError naming the time, the particle and the cause is thrown. With an open top
    // (FluidParameters::open_top) a particle above it at the end of a successful step is
    // removed instead (remove_escaped) and counted; one above it at the predictor's half step
    // is carried to the end of the step.
    void step(double dt);
    // Evaluate rates (drho/dt, dv/dt) and ghost fields at the current state and time.
    void evaluate_rates();
    // Stable time step for the current state (see stable_time_step in physics.hpp).
    TimeStepLimits stable_time_step() const;
    // Apply the density filter (2-24) now (done automatically every N steps).
    void apply_density_filter();

    double time() const { return time_; }
    std::int64_t step_count() const { return step_; }
    const FluidParameters& parameters() const { return params_; }
    const core::GaussianKernel& kernel() const { return kernel_; }

    // Fluid particles, in storage order: the arrays below are permuted together by the
    // periodic spatial sort (sort_interval); fluid_ids()[i] is the persistent id of the
    // particle stored at i (its index in FluidInit), which outputs and messages report.
    Index fluid_count() const { return particles_.count(); }
    std::span<const ParticleId> fluid_ids() const { return particles_.id; }
    // Fluid particles removed through the open top since the start, their mass [kg/m in 2D],
    // and those removed by the last step (empty when it removed none).
    std::int64_t removed_count() const { return removed_; }
    double removed_mass() const { return removed_mass_; }
    std::span<const RemovedParticle> last_removed() const { return last_removed_; }
    // Spatial sorts since the start (those that changed the order).
    std::int64_t sort_count() const { return sort_.sorts; }
    // Reorder the fluid arrays now (done automatically every sort_interval steps); the
    // storage index of a particle changes, its id does not.
    void sort_particles();
    std::span<const Vec> positions() const { return particles_.x; }
    std::span<const Vec> velocities() const { return particles_.v; }
    std::span<const double> densities() const { return particles_.rho; }
    std::span<const double> pressures() const { return particles_.p; }
    std::span<const double> masses() const { return particles_.m; }
    std::span<const Vec> accelerations() const { return particles_.dvdt; }
    std::span<const double> density_rates() const { return particles_.drhodt; }
    // Ghosts (walls first, then external).
    Index ghost_count() const { return ghosts_.count(); }
    Index wall_count() const { return ghosts_.wall_count; }
    std::span<const Vec> ghost_positions() const { return ghosts_.x; }
    std::span<const Vec> ghost_velocities() const { return ghosts_.v; }
    std::span<const double> ghost_pressures() const { return ghosts_.p; }
    std::span<const double> ghost_densities() const { return ghosts_.rho; }
    std::span<const GhostKind> ghost_kinds() const { return ghosts_.kind; }
    // Force of the fluid on every ghost at the last evaluation [N/m in 2D].
    std::span<const Vec> ghost_reactions() const { return ghosts_.reaction; }
    // Shape-tensor fallbacks among the fluid particles at the last evaluation / in total.
    Index fallback_count() const { return fallbacks_; }
    std::int64_t total_fallbacks() const { return total_fallbacks_; }
    // Rate evaluations since the start (two per predictor-corrector step, one per Verlet step).
    std::int64_t evaluation_count() const { return evaluations_; }
    // Cell-list searches since the start (the other evaluations reuse the Verlet candidates).
    std::int64_t neighbour_search_count() const { return points_.searches; }
    // Wall-guard events since the start.
    std::int64_t guard_events() const { return wall_guard_.events; }
    // Deepest position beyond a tank face that the wall guard found since the start [m].
    double guard_depth() const { return wall_guard_.depth; }
    // Particle shifting: the largest shift of one particle in one step since the start [m].
    double largest_shift() const { return largest_shift_; }
    // Solid-guard events since the start (fluid particles put back out of the solid) and the
    // deepest penetration into the solid corrected so far [m] (first-order estimate).
    std::int64_t solid_guard_events() const { return solid_guard_.events; }
    double solid_guard_max_depth() const { return solid_guard_.max_depth; }
    // Neighbour list and kernel weights of the last evaluation (points: fluid, then ghosts,
    // then periodic images; point_origin maps a point to its particle). Without periodic
    // images the lists are the Verlet candidates: an entry beyond the support has weight 0,
    // support_counts() gives each row's entries within it. A pair blocked across a thin solid
    // (one_sided_external) is listed with weight 0.
    const core::NeighbourList& neighbour_list() const { return points_.list; }
    std::span<const double> pair_weights() const { return points_.weight; }
    std::span<const Index> support_counts() const { return points_.support_count; }
    std::span<const Index> point_origin() const { return points_.origin; }
    // Fluid-fluid pairs (counted once) blocked across a solid at the last search.
    Index blocked_pair_count() const { return thin_.blocked_pairs; }
    // Side axis n_s and the two one-sided pressures of each ghost (walls: zero axis).
    std::span<const Vec> ghost_side_axes() const { return ghosts_.axis; }
    std::span<const double> ghost_pressures_plus() const { return ghosts_.p_plus; }
    std::span<const double> ghost_pressures_minus() const { return ghosts_.p_minus; }

    // Isotropic lattice value m0 of the shape tensor (used by the fallback).
    double isotropic_shape_value() const { return m0_; }

    // Checkpoint and restart (fluid_state.cpp): every member that carries state from one step
    // to the next -- particles in storage order with their ids, ghosts, the Verlet candidate
    // lists and the positions they were searched at, the last evaluation, the counters (step,
    // density filter and sort cadence, searches, guard events, particles removed) -- under
    // the prefix "fluid.", so that a restored solver continues bit for bit. The fluid count of
    // a checkpoint plus the particles removed before it must equal the count this model
    // started with (its count plus those it removed). read_state throws core::ConfigError
    // naming the file for a checkpoint of another set-up (particle or ghost counts).
    void write_state(core::CheckpointWriter& file) const;
    void read_state(core::CheckpointReader& file);

    // Test access: overwrite the fluid state (positions, velocities, densities).
    void set_fluid_state(std::span<const Vec> positions, std::span<const Vec> velocities,
                         std::span<const double> densities);
    // Nonlocal gradient (2-13) of a per-particle field f (fluid values f_fluid, ghost values
    // f_ghost) at every fluid particle, using the shape tensors of the last evaluation.
    std::vector<Vec> gradient(std::span<const double> f_fluid,
                              std::span<const double> f_ghost) const;
    // Nonlocal divergence (2-12) of a vector field, same conventions.
    std::vector<double> divergence(std::span<const Vec> f_fluid,
                                   std::span<const Vec> f_ghost) const;

  private:
    template <class Archive> void archive_state(Archive& archive);
    // The rates at time t; shifting_gradient: also the gradient of the kernel fill that the
    // particle shifting after this evaluation uses.
    void evaluate_at(double t, bool shifting_gradient = false);
    void update_points(double t);
    void predictor(double dt);
    void corrector(double dt);
    void predictor_corrector_stages(double dt);
    void verlet_stages(double dt);
    void check_stage(double t) const;
    bool apply_guards(double t);
    void apply_shifting(double dt);
    // Takes the particles that left through the open top out of every per-fluid array (the
    // point fields' fluid rows, the guard's scratch) and rebuilds the points and lists at t.
    void remove_escaped(double t);

    FluidParameters params_;
    core::GaussianKernel kernel_;
    WallMotion motion_;
    double h_ = 0.0;
    double v0_ = 0.0; // initial particle volume dx^d
    double m0_ = 0.0; // isotropic lattice value of the shape tensor
    double time_ = 0.0;
    std::int64_t step_ = 0;
    Index fallbacks_ = 0;
    std::int64_t total_fallbacks_ = 0;
    bool parallel_ = false; // OpenMP loops on (enough points)
    // Velocity Verlet: the rates in particles_ are those of the current state (the last
    // evaluation ended the previous step and nothing changed the state since), and the rates
    // and ghost reactions of the step start (scratch).
    bool rates_current_ = false;
    std::int64_t evaluations_ = 0;
    std::vector<Vec> dvdt_start_;
    std::vector<double> drhodt_start_;
    std::vector<Vec> reaction_start_;
    std::int64_t removed_ = 0;  // fluid particles removed through the open top
    double removed_mass_ = 0.0; // their mass
    std::vector<RemovedParticle> last_removed_;
    std::vector<std::uint8_t> escaped_;   // per fluid particle: leaves at the end of this step
    std::vector<Vec> shift_gradient_;     // particle shifting: grad C (scratch)
    bool shift_gradient_current_ = false; // shift_gradient_ is that of the current lists
    double largest_shift_ = 0.0;          // the largest shift of one particle in one step [m]

    FluidParticles particles_;
    SpatialSort sort_;
    GhostSet ghosts_;
    NeighbourCache points_;
    ThinStructures thin_;
    PointFields fields_;
    UlphScheme scheme_;
    WallGuard wall_guard_;
    SolidGuard solid_guard_;
};

} // namespace fsi::fluid
