#pragma once
// NOSB-PD solid (paper §2.2, correspondence model) as a library object: the stand-alone
// solid_solver and the coupling adapter drive the same SolidModel.
//
// Equation of motion (2-32), discretised over the bonds of the reference configuration:
//   rho0 V_I a_I = V_I sum_J mu_IJ omega V_J (P_I g_IJ - P_J g_JI)                (2-33)
//                + V_I sum_J mu_IJ G omega V_J (z_I<xi_IJ> - z_J<xi_JI>)  (stabilisation)
//                + f_ext,I + rho0 V_I b - c rho0 V_I v_I                    (mass damping)
// with F_I = sum_J omega V_J Y<xi_IJ> (x) g_IJ and, for the first-order model of the paper,
// g_IJ = K_I^-1 xi_IJ, K (2-34), F (2-36), so the pair term is (P_I K_I^-1 + P_J K_J^-1) xi_IJ.
// The second-order option replaces g by the dual vector of a quadratic Taylor fit (see
// Kinematics). z_I<xi> = Y<xi> - C_I p(xi) is the residual of the fit (Y - F xi at first
// order), Y<xi_IJ> = y_J - y_I. Each pair term is exactly antisymmetric in I and J, so internal
// forces conserve linear momentum, and the forces are the exact gradient of sum V W(F).
//
// Zero-energy (hourglass) control after Silling (2017), J. Elasticity 127:269 (stabilised
// correspondence force state, with the bond-based micromodulus as the stiffness scale):
//   T_s<xi> = G omega z<xi>,   G = G_s c_b / delta,   c_b = 12 kappa / (pi delta^3) (2D),
//                                                     c_b = 18 kappa / (pi delta^4) (3D),
// kappa the in-plane bulk modulus, c_b the bond-based micromodulus, G_s the dimensionless
// case coefficient (0 = off). Because sum_J omega V_J z (x) xi = 0, this force state is exactly
// the gradient of the energy 1/2 sum_I V_I sum_J G omega V_J |z_IJ|^2, which is counted in the
// strain energy, so an undamped run conserves total energy.
//
// Failure: a bond breaks for good when its stretch s = (|Y| - |xi|) / |xi| exceeds s0 (2-37);
// damage (2-39) phi_I = 1 - sum_J mu V_J / sum_J V_J. A point whose intact bonds no longer
// give a usable shape tensor (fewer than kDim bonds, or collinear: normalised det K below a
// threshold) is released: all its bonds are broken and it moves as a free particle under body
// and external forces only (no stress). Releases are counted.
//
// Time integration: velocity Verlet (2-46); the mass-proportional damping -c v is integrated
// implicitly in the second half kick, v_{n+1} = (v_{n+1/2} + dt/2 a_{n+1}) / (1 + c dt/2).
// Prescribed-velocity regions (clamps are v = 0) override v at t + dt/2 and t + dt.
//
// Adaptive dynamic relaxation (Kilic & Madenci 2010, Theor. Appl. Fract. Mech. 53:194), the
// damping option for quasi-static runs: time becomes a pseudo time with dt = 1 per iteration,
// the masses are replaced by a fictitious diagonal density Lambda_I = rho~ V_I chosen so that
// dt = 1 is `time_step_safety` times the stability estimate,
//   rho~ = (lambda + 2 mu) / dx^2 + 4 G max_I sum_J omega V_J   [kg/m^3 per s^2 of pseudo time]
//          divided by safety^2,
// and the damping coefficient is updated every iteration from Rayleigh's quotient of the
// local diagonal stiffness,
//   c_n = 2 sqrt( (U^T K_n U) / (U^T U) ),  K_n,ii = -(a_i^n - a_i^(n-1)) / (dt v_i^(n-1/2)),
// a = f / Lambda (without damping), over free particles and components with v != 0; c = 0
// when the quotient is not positive, and c <= 1.9 / dt. The velocity-Verlet update with the
// implicit damping above is then exactly Kilic's
//   v^(n+1/2) = ((2 - c dt) v^(n-1/2) + 2 dt a^n) / (2 + c dt).
// Only the converged (static) state is physical: velocities and kinetic energy are not.

#include "fsi/solid/bond_family.hpp"
#include "fsi/solid/constitutive.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace fsi::core {
class CheckpointWriter;
class CheckpointReader;
} // namespace fsi::core

namespace fsi::solid {

enum class MaterialModel { linear_elastic, saint_venant_kirchhoff, drucker_prager };

// Damping of the equation of motion: `mass_proportional` -c v with a fixed c (SolidParameters::
// damping, 0 = none), or `adaptive_dynamic_relaxation` for static solutions (see above).
enum class DampingType { mass_proportional, adaptive_dynamic_relaxation };

struct SolidParameters {
    double density = 0.0;        // rho0 [kg/m^3]
    double youngs_modulus = 0.0; // E [Pa]
    double poisson_ratio = 0.0;  // nu [-]
    PlaneModel plane = PlaneModel::plane_strain;
    MaterialModel model = MaterialModel::linear_elastic;
    double cohesion = 0.0;        // Drucker-Prager c [Pa]
    double friction_angle = 0.0;  // [rad]
    double dilatancy_angle = 0.0; // [rad]
    double horizon = 0.0;         // delta [m]
    Influence influence = Influence::constant;
    Kinematics kinematics = Kinematics::first_order;
    double stabilisation = 0.0;          // G_s [-], 0 = off
    double damping = 0.0;                // c [1/s], 0 = off
    double critical_stretch = 0.0;       // s0 [-], 0 = no failure
    double min_shape_conditioning = 0.1; // release threshold of normalised det K [-]
    Vec body_acceleration = Vec::Zero(); // b [m/s^2]
    DampingType damping_type = DampingType::mass_proportional;
    double time_step_safety = 0.8; // ADR: dt = 1 is this fraction of the stability estimate
};

struct SolidEnergies {
    double strain = 0.0;        // sum V W(F) (+ stabilisation energy) [J per m thickness]
    double stabilisation = 0.0; // part of `strain` stored in the hourglass control [J/m]
    double kinetic = 0.0;       // 1/2 sum rho V |v|^2 [J/m]
    double external_work = 0.0; // work of external + body forces since t = 0 [J/m]
    double dissipated = 0.0;    // work of the damping force (>= 0) [J/m]
};

class SolidModel {
  public:
    // Particles at reference positions X with volumes V (area per unit thickness in 2D);
    // dx is the lattice spacing (time step estimate). Throws core::ConfigError for
    // inconsistent parameters.
    SolidModel(std::vector<Vec> reference_positions, std::vector<double> volumes, double dx,
               const SolidParameters& parameters);

    // ---- Set-up --------------------------------------------------------------------------
    // Prescribed velocity v(t) = velocity * min(t / ramp_time, 1) on `particles` (a clamp is
    // velocity zero). A particle in two regions keeps the last one.
    void add_velocity_region(std::span<const Index> particles, const Vec& velocity,
                             double ramp_time);
    // The same for the components d with constrained[d] only (a roller: e.g. {false, true}
    // prescribes v_y and leaves x free).
    void add_velocity_region(std::span<const Index> particles, const Vec& velocity,
                             double ramp_time, const std::array<bool, kDim>& constrained);
    // Prescribed displacement u_i(t) = displacements[k] * min(t / ramp_time, 1) on
    // particles[k] (e.g. the closed-form field on the support layer of a verification case).
    void add_displacement_region(std::span<const Index> particles,
                                 std::span<const Vec> displacements, double ramp_time);
    // Antisymmetric (mirror) clamp: particle particles[k] always carries minus the displacement
    // and velocity of partners[k], its mirror image across the clamped plane. This imposes
    // u = 0 on the plane with a continuous displacement gradient across it, so that the
    // nonlocal fit of the particles within a horizon of the support is not smeared by a rigid
    // layer (fictitious-layer technique, e.g. Madenci & Oterkus, Peridynamic Theory and Its
    // Applications, 2014). Partners must be free particles.
    void add_mirror_region(std::span<const Index> particles, std::span<const Index> partners);
    // External load: force vector per particle [N/m in 2D], scaled by min(t / ramp_time, 1).
    void add_load(std::span<const Index> particles, std::span<const Vec> forces, double ramp_time);
    // Pre-notch: break all bonds crossing the segment [a, b] (before the first step).
    std::size_t add_notch(const Vec& a, const Vec& b);
    // Initial velocity of every particle (before the first step).
    void set_initial_velocities(std::span<const Vec> velocities);

    // ---- Coupling interface --------------------------------------------------------------
    // Replace the externally supplied forces [N/m] on `particles` (all others: zero). They act
    // in every step until replaced.
    void set_external_forces(std::span<const Index> particles, std::span<const Vec> forces);
    void clear_external_forces();
    // Gather a subset of particle data (out spans sized like `particles`).
    void gather_positions(std::span<const Index> particles, std::span<Vec> out) const;
    void gather_velocities(std::span<const Index> particles, std::span<Vec> out) const;
    void gather_accelerations(std::span<const Index> particles, std::span<Vec> out) const;
    void gather_volumes(std::span<const Index> particles, std::span<double> out) const;

    // Complete dynamic state (for implicit coupling: checkpoint at the start of a window,
    // restore to repeat it).
    struct State {
        double time = 0.0;
        std::int64_t step = 0;
        std::vector<Vec> displacement, velocity, acceleration, internal_force;
        std::vector<std::uint8_t> intact, released;
        std::vector<Mat3> plastic_strain;
        SolidEnergies energies;
        std::int64_t released_count = 0;
    };
    State checkpoint() const;
    // The same into an existing State (no allocation once its arrays have the right size).
    void checkpoint(State& into) const;
    void restore(const State& state);
    // The State plus what else outlives a step (the external forces of the coupling, the
    // adaptive damping and its previous accelerations) to a checkpoint file under the prefix
    // "solid." and back (solid_state.cpp): a restored model continues bit for bit.
    // read_state throws core::ConfigError naming the file for another particle count.
    void write_state(core::CheckpointWriter& file) const;
    void read_state(core::CheckpointReader& file);

    // ---- Time stepping -------------------------------------------------------------------
    // Stability limit [s]: dt_crit = 1 / sqrt(c_p^2 / dx^2 + 4 G sum_J omega V_J / rho0),
    // c_p = sqrt((lambda + 2 mu) / rho0) the P-wave speed; the nonlocal model with a horizon
    // of ~3 dx is stable up to a little above this (C = 1 in dt = C dx / c_p).
    double stable_time_step() const { return stable_time_step_; }
    // One velocity-Verlet step. Throws core::SimulationError if a NaN appears.
    void step(double dt);

    // ---- State ---------------------------------------------------------------------------
    Index size() const { return static_cast<Index>(reference_.size()); }
    double time() const { return time_; }
    std::int64_t step_count() const { return step_; }
    double dx() const { return dx_; }
    const SolidParameters& parameters() const { return parameters_; }
    const ElasticConstants& elastic() const { return elastic_; }
    const BondFamily& bonds() const { return bonds_; }
    std::span<const Vec> reference_positions() const { return reference_; }
    std::span<const Vec> positions() const { return current_; }
    std::span<const Vec> displacements() const { return displacement_; }
    std::span<const Vec> velocities() const { return velocity_; }
    std::span<const Vec> accelerations() const { return acceleration_; }
    std::span<const double> volumes() const { return volume_; }
    // Internal (bond) force on each particle [N/m], excluding external and body forces.
    std::span<const Vec> internal_forces() const { return internal_force_; }
    std::span<const Mat> deformation_gradients() const { return deformation_gradient_; }
    std::span<const Mat> cauchy_stresses() const { return cauchy_; }
    std::span<const std::uint8_t> released() const { return released_; }
    std::int64_t released_count() const { return released_count_; }
    // phi (2-39) of every particle, into `out` (size n).
    void damage(std::span<double> out) const;
    std::size_t broken_bond_count() const; // bonds broken in either direction, counted once
    SolidEnergies energies() const;
    // Hourglass indicator: sqrt(sum |z|^2 / sum |Y - xi|^2) over intact bonds of stressed
    // particles, z = Y - F xi (first order) or the quadratic-fit residual (second order):
    // 0 for an affine (quadratic) field, O(1) for a zero-energy mode.
    double hourglass_indicator() const;
    // Net force of the supports on `particles`: -sum (internal + external) force [N/m].
    Vec reaction(std::span<const Index> particles) const;
    // Out-of-balance force: ||r|| = sqrt(sum |f_int + f_ext + m b|^2) over the free components
    // of the free particles [N/m], and the same divided by the load scale sqrt(sum |f_ext|^2
    // + sum |f_int|^2 over the constrained components) (reactions included): the relative
    // residual of a static solution, 0 at equilibrium.
    double out_of_balance_force() const;
    double relative_residual() const;
    // Current damping coefficient c [1/s] (fixed, or the adaptive one).
    double damping_coefficient() const { return damping_now_; }
    // Latest end of any load or displacement ramp [s] (0 if none).
    double last_ramp_time() const;

    // Recompute F, stresses and internal forces for the current positions (after the caller
    // has imposed displacements, e.g. in tests); does not advance time.
    void update_internal_forces();
    // Impose displacements (tests, initial conditions); follow with update_internal_forces().
    void set_displacements(std::span<const Vec> displacements);

  private:
    // The state at the start of the current step: an unstable step is undone to it before
    // its error is thrown, so the caller's final snapshot is the last good state.
    State step_start_;
    void update_shape_tensors();
    bool break_overstretched_bonds();
    void compute_stress();
    void compute_forces();
    template <bool kSecondOrder> void compute_stress_kernel();
    template <bool kSecondOrder> void compute_forces_kernel();
    void update_bond_sums();
    Vec prescribed_velocity(Index i, double t) const;
    // The parts of step(): load_force_ = the ramped loads at t; the first half kick and the
    // drift (with the external work and the damping's dissipation of the step); the
    // adaptive-relaxation damping from Rayleigh's quotient; the second half kick, returning
    // the number of particles in an unstable state; and undoing an unstable step (throws
    // core::SimulationError naming the first such particle).
    void sum_loads(double t);
    void kick_and_drift(double dt, double t_half, double t_new);
    void update_relaxation_damping(double dt);
    int second_half_kick(double dt, double t_new, double max_speed_squared);
    void undo_unstable_step(int bad, double max_speed_squared);

    SolidParameters parameters_;
    ElasticConstants elastic_;
    DruckerPragerParameters drucker_prager_;
    double dx_;
    double stabilisation_modulus_ = 0.0; // G [N/m^(2 kDim + 1)... per length]
    double stable_time_step_ = 0.0;
    BondFamily bonds_;

    std::vector<Vec> reference_, current_, displacement_, velocity_, acceleration_;
    std::vector<Vec> internal_force_, load_force_, coupling_force_;
    std::vector<double> volume_, mass_;
    // Mass used by the time stepping: mass_ (physical) or the ADR fictitious diagonal mass.
    std::vector<double> step_mass_;
    double damping_now_ = 0.0;                 // c used in the current step [1/s]
    std::vector<Vec> relaxation_acceleration_; // ADR: a^(n-1) = f / Lambda without damping
    bool relaxation_started_ = false;
    // Per bond: dual basis vector q_b = M_I^-1 p(xi_b) (quadratic part zero for a
    // first-order particle); F_I = sum_b omega V Y_b g_b^T with g_b = q_b.head / delta.
    std::vector<Basis> dual_;
    std::vector<Coefficients> fit_;   // C_I = sum_b omega V Y_b q_b^T: Y ~ C_I p(xi)
    std::vector<std::uint8_t> order_; // 2 or 1 per particle (second order falls back to 1)
    bool any_second_order_ = false;
    // Per bond: g of the mirror bond, g_JI (contiguous, so the force pass reads no other row);
    // per particle over intact bonds: sum omega V g and sum omega V p(xi) (the parts of the
    // pair sums that depend on I only). Refreshed whenever the intact set changes.
    std::vector<Vec> sum_weighted_gradient_;
    std::vector<Basis> sum_weighted_basis_;
    // Per bond, pre-multiplied by omega V_J and the intact flag (0 for a broken bond), so the
    // two bond passes of a step are branch-free and stream as few bytes per bond as possible:
    // the dual vector (second order) or its first kDim entries (first order), g_JI, omega V,
    // and p(-xi) (second order) or -xi / delta (first order).
    std::vector<Basis> weighted_dual_;
    std::vector<Vec> weighted_dual_head_;
    std::vector<Vec> weighted_back_gradient_;
    std::vector<double> intact_weight_;
    std::vector<Basis> weighted_back_basis_;
    std::vector<Vec> weighted_back_basis_head_;
    std::vector<Mat> deformation_gradient_, piola_, cauchy_;
    std::vector<double> energy_density_;
    std::vector<Mat3> plastic_strain_, plastic_strain_trial_;
    std::vector<Index> intact_count_;
    std::vector<std::uint8_t> released_;
    std::int64_t released_count_ = 0;

    struct VelocityRegion {
        Vec velocity;
        double ramp_time;
        Vec constrained; // 1 for a prescribed component, 0 for a free one
    };
    std::vector<VelocityRegion> velocity_regions_;
    std::vector<Index> velocity_region_of_; // -1 = free
    std::vector<Index> mirror_of_;          // -1 = none, else the partner particle
    std::vector<Index> displaced_;          // particles with a prescribed displacement
    std::vector<Vec> displacement_target_;  // their final displacement
    std::vector<double> displacement_ramp_; // and ramp time [s]
    std::vector<Index> mirrored_;           // particles with a partner
    struct Load {
        std::vector<Index> particles;
        std::vector<Vec> forces;
        double ramp_time;
    };
    std::vector<Load> loads_;

    double time_ = 0.0;
    std::int64_t step_ = 0;
    SolidEnergies work_; // external_work and dissipated accumulate here
};

} // namespace fsi::solid
