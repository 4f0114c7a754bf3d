#pragma once
// ULPH fluid solver (paper §2.1, §2.3, §2.4): weakly compressible Navier-Stokes with the
// nonlocal operators (2-12..2-15) in the current configuration, fixed/moving wall ghosts and
// external moving ghosts (the solid's interface band in a coupled run), predictor-corrector
// time integration (2-47).
//
// Particles are stored as structure-of-arrays. Ghosts of the three kinds share one code path:
//   fixed_wall  - tank walls at rest,
//   moving_wall - tank walls in rigid prescribed motion (sloshing, 2-51),
//   external    - positions/velocities/accelerations/volumes supplied from outside each step
//                 (set_external_state); the solver returns the exact pairwise reaction of the
//                 fluid-ghost pair forces on each of them (external_reactions()).
//
// Pair force on fluid particle I from neighbour J (fluid or ghost), x_IJ = x_J - x_I:
//   f_IJ = V_I V_J w_IJ [ (sigma_I M_I^-1 + sigma_J M_J^-1) x_IJ
//                         + alpha h c0 rho0 pi_IJ 1/2 (M_I^-1 + M_J^-1) x_IJ ]
// which is antisymmetric (f_JI = -f_IJ) and so conserves linear momentum exactly. The
// artificial viscosity (2-26) as printed uses only M_I^-1 and is not antisymmetric; it is
// symmetrised here with 1/2 (M_I^-1 + M_J^-1). m_I dv_I/dt = sum_J f_IJ + m_I g (2-28).
// Optionally (artificial_stress > 0) f_IJ gains the antisymmetric artificial-stress term of
// particles in tension (ulph_artificial_stress_force / sph_artificial_stress_force).
//
// Ghost particles: pressure by (2-42) (with the wall acceleration), density by the exact
// inverse of the Tait EOS, mass rho V0 (2-45). The fluid strain rate near a wall uses the
// ghost velocity v_s = 2 v_wall - v_tilde (no-slip, 2-40/2-41) or v_s = v_tilde (free-slip:
// no shear from the wall); the continuity equation uses the prescribed wall velocity.
// Ghost stress: free-slip sigma_s = -p_s I; no-slip sigma_s = -p_s I + Shepard average of
// the neighbouring fluid viscous stress (the wall shear stress).
// Ghost shape tensors are computed from ghosts of the same group only (DESIGN.md §4).
//
// The artificial viscosity uses the prescribed wall velocity of a ghost (as the continuity
// equation does), so that it resists fluid approaching a wall for either slip condition.
//
// Deterministic: every loop is a per-particle gather over a neighbour list in a fixed order
// (that of the cells visited by the search; it depends on the positions only).

#include "fsi/core/kernel.hpp"
#include "fsi/core/neighbour_search.hpp"
#include "fsi/core/types.hpp"
#include "fsi/fluid/density_filter.hpp"
#include "fsi/fluid/physics.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace fsi::core {
class CheckpointWriter;
class CheckpointReader;
} // namespace fsi::core

namespace fsi::fluid {

using core::Box;
using core::Index;
using core::ParticleId;

enum class GhostKind : std::uint8_t { fixed_wall = 0, moving_wall = 1, external = 2 };

// Shape tensor of the ghost particles: own_kind = from the ghosts of the same group in the
// current configuration (paper §3, DESIGN.md §4; truncated at the wall's faces), lattice =
// the isotropic value m0 I of a complete lattice of the ghost's own kind (the untruncated
// wall; see docs/fluid.md for why this is the default).
enum class GhostShape : std::uint8_t { own_kind = 0, lattice = 1 };

// Viscous term: stress_divergence = the paper's (2-28) with sigma = -p I + 2 mu eps_dot, the
// strain rate from (2-25) (a two-pass operator with an odd-even null mode, which fails the
// Poiseuille test at walls, see docs/fluid.md); laplacian = sigma = -p I in (2-28) plus the
// pairwise viscous force mu V_I V_J w_IJ tr(M_I^-1 + M_J^-1)/d (v_J - v_I) (Morris-type
// nonlocal Laplacian, antisymmetric, exact for quadratic fields on a full lattice).
enum class ViscousOperator : std::uint8_t { laplacian = 0, stress_divergence = 1 };
// Pressure part of the momentum equation: the ULPH operator (2-23) (default), or the textbook
// symmetric SPH form -sum_J m_J (p_I/rho_I^2 + p_J/rho_J^2) grad W_IJ (Monaghan 1992), kept
// as the reference of the tensile-instability test (docs/stability.md: under tension both
// clump; FluidParameters::artificial_stress keeps either regular).
enum class PressureGradient : std::uint8_t { ulph = 0, sph = 1 };

struct FluidParameters {
    double dx = 0.01;                  // initial particle spacing [m]
    double rest_density = 1000.0;      // rho0 [kg/m^3]
    double sound_speed = 40.0;         // c0 [m/s]
    double gamma = 7.0;                // Tait exponent
    double viscosity = 0.0;            // mu [Pa s]
    double artificial_viscosity = 0.0; // alpha of (2-26)
    int density_filter_interval = 20;  // steps between density filters (2-24); 0 = off
    DensityFilter density_filter = DensityFilter::shepard; // the filter's law (density_filter.hpp)
    double h_over_dx = 1.2;
    double support_over_h = 3.0;
    Vec gravity = Vec::Zero();     // [m/s^2]
    double cfl = 0.25;             // C_cfl
    double viscous_number = 0.125; // C_visc
    double force_number = 0.25;    // C_f
    // Shape tensor guard (see invert_shape_tensor).
    int min_neighbours = 5;
    double rcond_min = 0.05;
    // Density collapse bounds (ratio to rho0) that stop the run.
    double min_density_ratio = 0.5;
    double max_density_ratio = 1.5;
    GhostShape ghost_shape = GhostShape::lattice;
    ViscousOperator viscous_operator = ViscousOperator::laplacian;
    PressureGradient pressure_gradient = PressureGradient::ulph;
    // Artificial stress against the tensile instability (Monaghan 2000; physics.hpp): every
    // point in tension (p < 0) adds epsilon |p| (w / w(dx))^n to the pressure of its pair
    // forces, in the form of the pressure gradient in use. 0 = off.
    double artificial_stress = 0.0;
    int artificial_stress_exponent = 4;
    // Ghost pressures below zero (tension at a wetted wall near the free surface) would pull
    // fluid into the wall; clamp them to 0 (default) or keep (2-42) as it is.
    bool clamp_negative_wall_pressure = true;
    // No tension in the fluid: densities below rho0 are reset to rho0 (so p >= 0) after every
    // update (free-surface flows, where a surface particle would otherwise stick to a wall or
    // stretch in a jet until the density collapses).
    bool clamp_negative_pressure = false;
    Box domain; // particles leaving it stop the run
    // Wall guard: a fluid particle found beyond a face of this box (the tank's inner faces,
    // moving with the tank) after a step is mirrored back and its normal velocity set to the
    // wall's. A last line of defence against penetration in violent impacts; every event is
    // counted (guard_events()) and reported. Off when guard_walls is false.
    bool guard_walls = false;
    Box guard_box;
    bool guard_top = false;
    // Optional periodicity along x: positions are wrapped into [periodic_lower,
    // periodic_lower + periodic_length) and neighbours are found across the period.
    bool periodic_x = false;
    double periodic_lower = 0.0;
    double periodic_length = 0.0;
    // Thin structures (DESIGN.md §4, docs/fsi.md): external ghosts get a side axis n_s (the
    // thin direction of their external-ghost neighbourhood) and two pressures (2-42), each
    // from the fluid on one side of it; a fluid particle feels the pressure of its own side.
    // Fluid-fluid pairs whose segment passes a ghost closer than 0.71 of its spacing with the
    // two particles on opposite sides of it are removed (weight 0). Off: plain Shepard.
    bool one_sided_external = false;
    // Solid guard (external ghosts): after every step a fluid particle whose centre lies inside
    // the solid, i.e. where the solid volume fraction c(x) (solid_volume_fraction) exceeds 1/2,
    // is mirrored back across the surface c = 1/2 and its velocity towards the solid relative
    // to the solid's is removed; the momentum it loses goes to the ghosts it was inside as an
    // impulse (so the window forces still balance the fluid's momentum change exactly). Every
    // event is counted (solid_guard_events()). Off when guard_solid is false.
    bool guard_solid = true;
    // Verlet skin of the neighbour search as a fraction of the support: candidate pairs within
    // (1 + skin) support are searched again only when a point has moved by 0.45 skin; every
    // evaluation keeps the pairs within the support (the same lists as a fresh search).
    // 0 = search at every evaluation.
    double neighbour_skin = 0.1;
    // Spatial sorting: every sort_interval steps the fluid particle arrays are reordered along
    // a Z-order curve (core::morton_order over cells of h), so that particles close in space
    // stay close in memory as the flow mixes them; 0 = never. Identity: fluid_ids().
    int sort_interval = 100;

    double smoothing_length() const { return h_over_dx * dx; }
    double support_radius() const { return support_over_h * smoothing_length(); }
};

// Solid volume fraction at a point from the external ghosts (the solid's particles) around it:
//   c(x) = sum_s V_s W(|x - x_s|),  grad c = sum_s V_s W'(r) (x - x_s) / r          [1, 1/m]
// W the Gaussian kernel (2-17) with h = 1.2 dx_s (dx_s = V_s^(1/d), the solid's spacing), so
// c -> 1 deep in a body, 0 away from it, and c = 1/2 on a flat face half a spacing outside its
// last row of particles: {c > 1/2} is the solid, a smoothed union of its particles' cells.
// Also the fraction-weighted solid velocity sum_s V_s W v_s (divide by c).
struct SolidFraction {
    double fraction = 0.0;
    Vec gradient = Vec::Zero();
    Vec velocity_sum = Vec::Zero();
};
inline void add_solid_particle(SolidFraction& c, const core::GaussianKernel& kernel, const Vec& x,
                               const Vec& solid_position, double solid_volume,
                               const Vec& solid_velocity) {
    const Vec d = x - solid_position;
    const double r = d.norm();
    const double w = kernel.value(r);
    if (w <= 0.0) {
        return;
    }
    c.fraction += solid_volume * w;
    c.velocity_sum += (solid_volume * w) * solid_velocity;
    if (r > 0.0) {
        c.gradient += (solid_volume * kernel.derivative(r) / r) * d;
    }
}

// Correction of a fluid particle found inside the solid (c > 1/2), the solid analogue of the
// tank's wall guard. n = -grad c / |grad c| is the outward normal; the particle is mirrored
// across the surface c = 1/2 to first order, x' = x + (2 (c - 1/2) / |grad c| + dx_s / 20) n
// (the depth counted at most half a solid spacing, so a particle is never thrown across a
// thin structure; the clearance dx_s / 20 keeps it outside the surface by more than the
// ghosts' kinematic extrapolation error inside a coupling window, microns), and the normal
// component of its velocity relative to the solid's v_s (= velocity_sum / c) is removed if it
// points inwards: v' = v - min((v - v_s) . n, 0) n (an inelastic stop, as at the tank walls).
struct SolidGuardCorrection {
    Vec position = Vec::Zero();
    Vec velocity = Vec::Zero();
    Vec normal = Vec::Zero();
};
inline SolidGuardCorrection solid_guard_correction(const Vec& x, const Vec& v,
                                                   const SolidFraction& c, double solid_spacing) {
    SolidGuardCorrection out{x, v, Vec::Zero()};
    const double slope = c.gradient.norm();
    if (!(c.fraction > 0.5) || !(slope > 0.0)) {
        return out;
    }
    out.normal = -c.gradient / slope;
    const double depth = std::min((c.fraction - 0.5) / slope, 0.5 * solid_spacing);
    out.position = x + (2.0 * depth + 0.05 * solid_spacing) * out.normal;
    const Vec solid_velocity = c.velocity_sum / c.fraction;
    const double approach = (v - solid_velocity).dot(out.normal);
    if (approach < 0.0) {
        out.velocity = v - approach * out.normal;
    }
    return out;
}

// Rigid motion of the moving-wall ghosts (all moving walls share one motion).
struct WallMotion {
    bool moving = false;
    SinusoidalMotion sinusoid;
    Vec displacement(double t) const { return moving ? sinusoid.displacement(t) : Vec::Zero(); }
    Vec velocity(double t) const { return moving ? sinusoid.velocity(t) : Vec::Zero(); }
    Vec acceleration(double t) const { return moving ? sinusoid.acceleration(t) : Vec::Zero(); }
};

// Initial fluid particles.
struct FluidInit {
    std::vector<Vec> position;
    std::vector<Vec> velocity;   // empty: at rest
    std::vector<double> density; // empty: rest density; mass = density * dx^d
};

// Wall ghosts (fixed or moving with the WallMotion).
struct WallInit {
    std::vector<Vec> position; // at t = 0
    std::vector<std::uint8_t> no_slip;
    bool moving = false;
};

class FluidSolver {
  public:
    FluidSolver(const FluidParameters& parameters, const FluidInit& fluid, const WallInit& walls,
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
    // steps of dt times the reaction of the corrector stage, which is exactly what the fluid
    // momentum update used; so fluid momentum change + impulse = time integral of gravity.
    std::span<const Vec> external_impulses() const;
    void reset_external_impulses();
    std::span<const double> external_pressures() const;

    // One predictor-corrector step (2-47) of size dt. On NaN/Inf, a particle leaving the
    // domain or a density collapse the state of the step start is restored and a
    // SimulationError naming the time, the particle and the cause is thrown.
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
    Index fluid_count() const { return nf_; }
    std::span<const ParticleId> fluid_ids() const { return id_; }
    // Spatial sorts since the start (those that changed the order).
    std::int64_t sort_count() const { return sorts_; }
    // Reorder the fluid arrays now (done automatically every sort_interval steps); the
    // storage index of a particle changes, its id does not.
    void sort_particles();
    std::span<const Vec> positions() const { return x_; }
    std::span<const Vec> velocities() const { return v_; }
    std::span<const double> densities() const { return rho_; }
    std::span<const double> pressures() const { return p_; }
    std::span<const double> masses() const { return m_; }
    std::span<const Vec> accelerations() const { return dvdt_; }
    std::span<const double> density_rates() const { return drhodt_; }
    // Ghosts (walls first, then external).
    Index ghost_count() const { return ng_; }
    Index wall_count() const { return n_wall_; }
    std::span<const Vec> ghost_positions() const { return gx_; }
    std::span<const Vec> ghost_velocities() const { return gv_; }
    std::span<const double> ghost_pressures() const { return gp_; }
    std::span<const double> ghost_densities() const { return grho_; }
    std::span<const GhostKind> ghost_kinds() const { return gkind_; }
    // Force of the fluid on every ghost at the last evaluation [N/m in 2D].
    std::span<const Vec> ghost_reactions() const { return greaction_; }
    // Shape-tensor fallbacks among the fluid particles at the last evaluation / in total.
    Index fallback_count() const { return fallbacks_; }
    std::int64_t total_fallbacks() const { return total_fallbacks_; }
    // Cell-list searches since the start (the other evaluations reuse the Verlet candidates).
    std::int64_t neighbour_search_count() const { return neighbour_searches_; }
    // Wall-guard events since the start.
    std::int64_t guard_events() const { return guard_events_; }
    // Deepest position beyond a tank face that the wall guard found since the start [m].
    double guard_depth() const { return guard_depth_; }
    // Solid-guard events since the start (fluid particles put back out of the solid) and the
    // deepest penetration into the solid corrected so far [m] (first-order estimate).
    std::int64_t solid_guard_events() const { return solid_guard_events_; }
    double solid_guard_max_depth() const { return solid_guard_max_depth_; }
    // Neighbour list and kernel weights of the last evaluation (points: fluid, then ghosts,
    // then periodic images; point_origin maps a point to its particle). A pair blocked across
    // a thin solid (one_sided_external) is listed with weight 0.
    const core::NeighbourList& neighbour_list() const { return neighbours_; }
    std::span<const double> pair_weights() const { return pair_w_; }
    std::span<const Index> point_origin() const { return origin_; }
    // Fluid-fluid pairs (counted once) blocked across a solid at the last search.
    Index blocked_pair_count() const { return blocked_pairs_; }
    // Side axis n_s and the two one-sided pressures of each ghost (walls: zero axis).
    std::span<const Vec> ghost_side_axes() const { return gaxis_; }
    std::span<const double> ghost_pressures_plus() const { return gp_plus_; }
    std::span<const double> ghost_pressures_minus() const { return gp_minus_; }

    // Isotropic lattice value m0 of the shape tensor (used by the fallback).
    double isotropic_shape_value() const { return m0_; }

    // Checkpoint and restart (solver_state.cpp): every member that carries state from one step
    // to the next -- particles in storage order with their ids, ghosts, the Verlet candidate
    // lists and the positions they were searched at, the last evaluation, the counters (step,
    // density filter and sort cadence, searches, guard events) -- under the prefix "fluid.",
    // so that a restored solver continues bit for bit. read_state throws core::ConfigError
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
    void evaluate_at(double t);
    void update_ghost_kinematics(double t);
    void find_neighbours();
    void wrap_periodic();
    void update_pressure();
    Index find_failure() const;
    std::string describe_failure(Index i, double t) const;
    // Force on point i from j (origin indices), x_ij = x_j - x_i, w = w(|x_ij|).
    // Inlined into the pair loops (a call per pair costs ~10 % of the step).
    [[gnu::always_inline]] inline Vec pair_force(Index i, Index j, const Vec& xij, double w) const;
    // sigma M^-1 of point a as seen by point b (one-sided ghosts: the side of b).
    const Mat& sigma_minv_seen(Index a, Index b, const Vec& xab) const;
    // Momentum pass and ghost reactions when the pair force is plain (no periodic images,
    // one-sided ghosts, SPH pressure or artificial stress): the same sums, specialised.
    template <bool kArtificialViscosity, bool kLaplacian> void plain_force_passes(const Vec& g);
    // The fused shape-tensor / velocity-gradient / divergence pass over the fluid rows.
    template <bool kImages, bool kVelocityGradient> Index shape_pass(double p_in_stress);
    // p / rho^2 of point a as seen by point b, and the textbook SPH pressure force on a from b
    // (pressure_gradient = sph).
    double pressure_over_density2_seen(Index a, Index b, const Vec& xab) const;
    Vec sph_pressure_force(Index a, Index b, const Vec& xab) const;
    // Artificial-stress force on a from b (artificial_stress > 0), w = w(|x_ab|).
    Vec artificial_stress_force(Index a, Index b, const Vec& xab, double w) const;
    void compute_side_axes();
    void block_cross_pairs();

    FluidParameters params_;
    core::GaussianKernel kernel_;
    WallMotion motion_;
    double h_ = 0.0;
    double support_ = 0.0;
    double v0_ = 0.0; // initial particle volume dx^d
    double m0_ = 0.0;
    double time_ = 0.0;
    std::int64_t step_ = 0;
    Index fallbacks_ = 0;
    std::int64_t total_fallbacks_ = 0;
    bool wall_shape_ready_ = false;
    bool laplacian_viscosity_ = false;
    bool sph_pressure_ = false;
    bool artificial_stress_on_ = false;
    double w_dx_ = 0.0; // kernel weight at the initial spacing (artificial stress)
    double artificial_viscosity_scale_ = 0.0; // alpha h c0 rho0
    double skin_ = 0.0;                       // Verlet skin [m]
    bool candidates_valid_ = false;
    bool parallel_ = false; // OpenMP loops on (enough points)
    std::int64_t neighbour_searches_ = 0;
    std::int64_t guard_events_ = 0;
    double guard_depth_ = 0.0;
    void guard_walls(double t);
    void guard_solid(double t);
    // Calls f(s, position) for every external ghost s among particle i's listed neighbours,
    // at the position of the image listed (a periodic image is shifted by the period).
    template <class F> void for_each_external_neighbour(Index i, F&& f) const {
        for (Index q = neighbours_.offsets[i]; q < neighbours_.offsets[i + 1]; ++q) {
            const Index k = neighbours_.indices[q];
            const Index o = origin_[k];
            if (o < nf_ || gkind_[o - nf_] != GhostKind::external) {
                continue;
            }
            const Index s = o - nf_;
            f(s, Vec(gx_[s] + (all_x_[k] - all_x_[o])));
        }
    }
    std::int64_t solid_guard_events_ = 0;
    double solid_guard_max_depth_ = 0.0;
    double solid_spacing_ = 0.0;                         // dx_s = mean external ghost volume^(1/d)
    core::GaussianKernel solid_kernel_{1.0};             // h = 1.2 dx_s (solid_volume_fraction)
    std::vector<SolidGuardCorrection> guard_correction_; // per fluid particle (this step)
    std::vector<std::uint8_t> guard_hit_;
    std::vector<Vec> guard_impulse_; // per ghost, applied when the step succeeds

    // Fluid (nf_).
    Index nf_ = 0;
    std::vector<Vec> x_, v_, dvdt_, x_start_, v_start_;
    std::vector<double> rho_, p_, m_, drhodt_, rho_start_;
    std::vector<Mat> tau_;       // viscous stress 2 mu eps_dot
    std::vector<ParticleId> id_; // persistent id of the particle stored at each index
    // Spatial sort: Z-order permutation, its keys, scratch arrays of apply_permutation.
    std::vector<Index> sort_order_;
    std::vector<std::uint64_t> sort_keys_;
    std::vector<Vec> sort_vec_;
    std::vector<double> sort_double_;
    std::vector<Mat> sort_mat_;
    std::vector<ParticleId> sort_id_;
    std::int64_t sorts_ = 0;

    // Ghosts (ng_ = n_wall_ + external).
    Index ng_ = 0;
    Index n_wall_ = 0;
    std::vector<Vec> gx_, gv_, ga_, gx_ref_, gv_ref_, ga_ref_, gvisc_, greaction_, gimpulse_;
    std::vector<double> gp_, grho_, gm_, gvol_;
    std::vector<GhostKind> gkind_;
    std::vector<std::uint8_t> gno_slip_;
    std::vector<int> ggroup_;
    std::vector<Vec> gaxis_;
    std::vector<double> gp_plus_, gp_minus_;
    std::vector<Mat> gsigma_plus_, gsigma_minus_;
    std::vector<double> gp_over_rho2_plus_, gp_over_rho2_minus_;
    std::vector<std::uint8_t> pair_blocked_;
    Index blocked_pairs_ = 0;
    double external_time_ = 0.0;

    // Combined arrays over all points: [0, nf) fluid, [nf, nf + ng) ghosts, then periodic
    // images; origin_[k] is the particle a point stands for.
    std::vector<Vec> all_x_;
    std::vector<Index> origin_;
    std::vector<Vec> visc_v_; // velocity in viscous/AV terms
    std::vector<Vec> cont_v_; // velocity in the continuity equation
    std::vector<double> vol_; // V = m / rho (fluid), V0 (ghost)
    std::vector<double> mass_all_;
    std::vector<double> p_over_rho2_; // p / rho^2 (pressure_gradient = sph)
    std::vector<Mat> minv_;           // shape tensor inverse
    std::vector<Mat> sigma_minv_;
    // Artificial stress R = epsilon max(-p, 0) per point (sph: R / rho^2).
    std::vector<double> artificial_stress_;
    std::unique_ptr<core::CellList> cells_;
    core::NeighbourList candidates_; // pairs within support + skin at the last search
    std::vector<Vec> candidate_x_;   // all_x_ at the last search
    core::NeighbourList neighbours_;
    std::vector<double> pair_w_; // kernel weight per listed pair
};

} // namespace fsi::fluid
