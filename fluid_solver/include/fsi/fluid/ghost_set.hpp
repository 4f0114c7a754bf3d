#pragma once
// The ghost particles of the fluid (paper §2.3): tank walls at rest, tank walls in rigid
// prescribed motion (sloshing, 2-51) and external ghosts whose state comes from outside every
// step (the solid's interface band in a coupled run). Stored in one set, walls first, then
// external ghosts; each kind has its own kinematics (update_kinematics). Their pressure rule
// (2-42) and stresses are evaluated by the scheme (ulph_scheme.hpp).

#include "fsi/core/types.hpp"
#include "fsi/fluid/fluid_parameters.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace fsi::fluid {

// Shape-tensor groups of the ghosts (own_kind shape tensors sum over one group only).
inline constexpr int kWallGroup = 0;
inline constexpr int kExternalGroup = 1;

struct GhostSet {
    Index wall_count = 0;
    // Prescribed kinematics: the reference state, and the state at the current evaluation.
    std::vector<Vec> x_ref, v_ref, a_ref; // walls: positions at t = 0; external: at external_time
    std::vector<Vec> x, v, a;
    double external_time = 0.0;
    std::vector<double> volume;
    std::vector<GhostKind> kind;
    std::vector<std::uint8_t> no_slip;
    std::vector<int> group;
    // Fields of the last evaluation: velocity in the viscous terms, reaction of the fluid on
    // the ghost [N/m in 2D], impulse since the last reset, pressure (2-42), density, mass.
    std::vector<Vec> visc, reaction, impulse;
    std::vector<double> p, rho, m;
    // Thin structures (one_sided_external): side axis n_s and the two one-sided pressures,
    // stresses sigma M^-1 and p / rho^2 (sph).
    std::vector<Vec> axis;
    std::vector<double> p_plus, p_minus;
    std::vector<Mat> sigma_plus, sigma_minus;
    std::vector<double> p_over_rho2_plus, p_over_rho2_minus;

    Index count() const { return static_cast<Index>(x_ref.size()); }
    Index external_count() const { return count() - wall_count; }
    bool is_external(Index s) const { return kind[s] == GhostKind::external; }

    // The tank walls (fixed or moving), each of volume dx^d.
    void set_walls(const WallInit& walls, double volume);
    // Appends external ghosts and sizes every field array (densities rho0, masses rho0 V).
    void add_external(std::span<const Vec> positions, std::span<const double> volumes, bool no_slip,
                      double rest_density);
    // The external ghosts' state at `time` (positions, velocities, accelerations).
    void set_external_state(double time, std::span<const Vec> positions,
                            std::span<const Vec> velocities, std::span<const Vec> accelerations);
    // Positions, velocities and accelerations at time t: walls at rest, walls in the rigid
    // motion, external ghosts moving kinematically from their state at external_time,
    // x(t) = x + v tau + a tau^2 / 2, v(t) = v + a tau, tau = t - external_time.
    void update_kinematics(double t, const WallMotion& motion);
};

} // namespace fsi::fluid
