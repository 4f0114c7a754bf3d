#pragma once
// The fluid model's inputs: its parameters (FluidParameters), the initial particles and walls
// (FluidInit, WallInit) and the rigid motion of moving walls (WallMotion). What each key of a
// case file sets is in docs/fluid.md; fluid_case.cpp reads them.

#include "fsi/core/types.hpp"
#include "fsi/fluid/density_filter.hpp"
#include "fsi/fluid/physics.hpp"

#include <cstdint>
#include <limits>
#include <vector>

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
// Time integration: the paper's predictor-corrector (2-47), two rate evaluations per step
// (default); or velocity Verlet with one evaluation per step (the rates at the end of a step
// are those at the start of the next), the cheaper scheme common in SPH codes.
enum class TimeIntegrator : std::uint8_t { predictor_corrector = 0, velocity_verlet = 1 };

// Treatment of tension (p < 0) in the fluid, applied where the pressure is computed from the
// density (apply_equation_of_state):
//   none:           p = Tait(rho) (2-6), tension as the EOS gives it (the paper);
//   reset_density:  rho := max(rho, rho0) after every update, then p = Tait(rho) >= 0 -- the
//                   continuity state itself is changed (every expansion is thrown away);
//   pressure_floor: p = max(Tait(rho), pressure_floor), rho untouched: the bound is a
//                   property of the EOS only (a fluid that sustains no more tension than
//                   -pressure_floor), the density keeps what the continuity equation says;
//   free_surface:   the free-surface condition p = 0 where it holds: particles whose kernel
//                   fill (free_surface.hpp) is below free_surface_fill have their density
//                   raised to rho0 if below it (p >= 0 there); everywhere else p = Tait(rho),
//                   tension included (artificial_stress against the tensile instability),
//                   bounded below by pressure_floor if one is given.
enum class Tension : std::uint8_t {
    none = 0,
    reset_density = 1,
    pressure_floor = 2,
    free_surface = 3
};

// Particle shifting (particle_shifting.hpp): none (the paper), or Fickian shifting down the
// gradient of the kernel fill with the coefficient of Skillen et al. (2013).
enum class Shifting : std::uint8_t { none = 0, fickian = 1 };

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
    TimeIntegrator integrator = TimeIntegrator::predictor_corrector;
    // Artificial stress against the tensile instability (Monaghan 2000; physics.hpp): every
    // point in tension (p < 0) adds epsilon |p| (w / w(dx))^n to the pressure of its pair
    // forces, in the form of the pressure gradient in use. 0 = off.
    double artificial_stress = 0.0;
    int artificial_stress_exponent = 4;
    // Ghost pressures below zero (tension at a wetted wall near the free surface) would pull
    // fluid into the wall; clamp them to 0 (default) or keep (2-42) as it is.
    bool clamp_negative_wall_pressure = true;
    // What the fluid does under tension (apply_equation_of_state; docs/fluid.md "Tension").
    Tension tension = Tension::none;
    // p_min of Tension::pressure_floor [Pa], <= 0 (the case key's default there: 0); with
    // Tension::free_surface the floor of the particles not at the surface. -max: no floor.
    double pressure_floor = -std::numeric_limits<double>::max();
    // Tension::free_surface: a particle with kernel fill below this is at the free surface
    // (0.85: between the top row of a flat surface, 0.73, and the row below it, 0.97).
    double free_surface_fill = 0.85;
    // Particle shifting after each step (not in the paper; particle_shifting.hpp), with its
    // coefficient A of delta x = -A h |v| dt grad C; particles with a kernel fill below
    // free_surface_fill are at the surface and not shifted.
    Shifting shifting = Shifting::none;
    double shifting_coefficient = 2.0;
    double shifting_fill = 1.02;
    Box domain; // particles leaving it stop the run, except through an open top (below)
    // Open top: the domain's top face (domain.upper(kVertical)) is open air, not a wall. A
    // fluid particle of finite state found above it, inside the domain along every other axis,
    // after a step has left the simulation as spray: it is removed at the end of the step and
    // counted (FluidModel::removed_count()), as SPH codes treat particles leaving an open tank.
    // Any other exit stops the run. The case reader sets it for a tank without a lid.
    bool open_top = false;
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

} // namespace fsi::fluid
