#pragma once
// Physics laws of the ULPH fluid (paper §2.1, §2.3, §2.4; ../shared/paper/ulph-nosbpd-fsi.md).
// Small stateless functions, SI units; each is unit-tested in tests/unit/fluid/.

#include "fsi/core/types.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace fsi::fluid {

using core::Mat;
using core::Vec;

// Tait equation of state (2-6):
//   p = c0^2 rho0 / gamma * ((rho / rho0)^gamma - 1)          [Pa]
// rho [kg/m^3], rho0 reference density [kg/m^3], c0 reference sound speed [m/s].
inline double tait_pressure(double rho, double rho0, double c0, double gamma) {
    return c0 * c0 * rho0 / gamma * (std::pow(rho / rho0, gamma) - 1.0);
}

// Exact inverse of (2-6): rho = rho0 (1 + gamma p / (c0^2 rho0))^(1/gamma)   [kg/m^3].
// Used for the ghost density instead of the linearisation (2-44), so that ghost and fluid
// obey the same EOS. Pressures below the EOS floor -c0^2 rho0 / gamma (where the inverse does
// not exist) are clamped to a density of 1e-3 rho0.
inline double tait_density(double p, double rho0, double c0, double gamma) {
    const double base = 1.0 + gamma * p / (c0 * c0 * rho0);
    constexpr double kFloor = 1e-21; // (1e-3)^7: density 1e-3 rho0 for gamma = 7
    return rho0 * std::pow(base > kFloor ? base : kFloor, 1.0 / gamma);
}

// The EOS pressure bounded below (FluidParameters::Tension::pressure_floor): p = max(p_eos,
// p_min) [Pa]. Only the pressure is bounded; the density it came from is left as it is.
inline double floored_pressure(double p_eos, double p_min) {
    return std::max(p_eos, p_min);
}

// Tension::free_surface: the free-surface condition p = 0 on a particle whose kernel fill
// lambda (free_surface.hpp) is below the threshold, as the density of p = 0 where the continuity
// equation gave less (a compressed surface particle keeps its density); elsewhere rho as it is.
inline double free_surface_density(double rho, double rho0, double fill, double threshold) {
    return fill < threshold ? std::max(rho, rho0) : rho;
}

// Sound speed of the Tait fluid at density rho: c^2 = dp/drho = c0^2 (rho/rho0)^(gamma-1).
inline double tait_sound_speed(double rho, double rho0, double c0, double gamma) {
    return c0 * std::sqrt(std::pow(rho / rho0, gamma - 1.0));
}

// Dynamic viscosity from a Reynolds number Re = rho0 U L / mu   [Pa s].
inline double viscosity_from_reynolds(double reynolds, double rho0, double velocity,
                                      double length) {
    return rho0 * velocity * length / reynolds;
}

// Weak-compressibility rule (2-7): the smallest admissible c0 = 10 max(sqrt(p_max/rho0), U_max).
inline double minimum_sound_speed(double p_max, double rho0, double u_max) {
    return 10.0 * std::max(std::sqrt(std::max(p_max, 0.0) / rho0), u_max);
}

// Monaghan-type artificial viscosity switch (2-27), x_IJ = x_J - x_I, v_IJ = v_J - v_I:
//   pi_IJ = v_IJ . x_IJ / (|x_IJ|^2 + (0.1 h)^2)   if v_IJ . x_IJ < 0 (approaching), else 0
// [1/s]. Symmetric: pi_IJ = pi_JI.
inline double artificial_viscosity_pi(const Vec& v_ij, const Vec& x_ij, double h) {
    const double vx = v_ij.dot(x_ij);
    if (vx >= 0.0) {
        return 0.0;
    }
    return vx / (x_ij.squaredNorm() + 0.01 * h * h);
}

// Artificial stress against the tensile instability (Monaghan 2000, Gray, Monaghan & Swift
// 2001; not in the paper). A particle in tension adds a repulsive pressure to its pair forces,
//   R_I = epsilon max(-p_I, 0)                                                       [Pa]
// (zero for p_I >= 0), weighted by phi^n, phi = w(r) / w(dx): 1 at the initial spacing,
// growing as a pair closes in, so the repulsion is short-ranged and stiffer than the tensile
// attraction that drives the clumping. epsilon ~ 0.2, n = 4 in the references.
inline double artificial_stress(double p, double epsilon) {
    return epsilon * std::max(-p, 0.0);
}
// phi^n = (w / w_dx)^n for integer n >= 1 [-]; w = w(r), w_dx = w(dx) > 0.
inline double artificial_stress_weight(double w, double w_dx, int n) {
    const double phi = w / w_dx;
    double value = phi;
    for (int k = 1; k < n; ++k) {
        value *= phi;
    }
    return value;
}
// ULPH form: the pressure part of (2-23) with p replaced by R phi^n, on I from J,
// x_IJ = x_J - x_I, w = w(|x_IJ|), phi_n = artificial_stress_weight(w, w(dx), n):
//   f_IJ = -V_I V_J w phi_n (R_I M_I^-1 + R_J M_J^-1) x_IJ                   [N/m in 2D]
// Repulsive, and antisymmetric bit for bit (f_JI = -f_IJ): conserves linear momentum.
inline Vec ulph_artificial_stress_force(double volume_i, double volume_j, double w, double phi_n,
                                        double r_i, const Mat& minv_i, double r_j,
                                        const Mat& minv_j, const Vec& x_ij) {
    return (-(volume_i * volume_j) * w * phi_n) * ((r_i * minv_i + r_j * minv_j) * x_ij);
}
// SPH form (Monaghan 2000): f_ab = -m_a m_b (R_a / rho_a^2 + R_b / rho_b^2) phi_n grad_a W_ab
// with grad_a W_ab = gradient_factor x_ab, gradient_factor = -(dW/dr) / r > 0,
// x_ab = x_b - x_a. Arguments r_over_rho2_a = R_a / rho_a^2 [m^5/(kg s^2)]. Antisymmetric.
inline Vec sph_artificial_stress_force(double mass_a, double mass_b, double r_over_rho2_a,
                                       double r_over_rho2_b, double phi_n, double gradient_factor,
                                       const Vec& x_ab) {
    return (-(mass_a * mass_b) * (r_over_rho2_a + r_over_rho2_b) * phi_n * gradient_factor) * x_ab;
}

// Deviatoric strain rate (2-5)/(2-25) from the velocity gradient L = grad v (L_ab = dv_a/dx_b):
//   eps_dot = sym(L) - 1/3 tr(L) I                                           [1/s]
// The factor 1/3 is the paper's (2-5) in both 2D and 3D (in 2D this is the plane-strain
// deviator of a 3D flow with no out-of-plane velocity).
inline Mat strain_rate(const Mat& velocity_gradient) {
    return 0.5 * (velocity_gradient + velocity_gradient.transpose()) -
           (velocity_gradient.trace() / 3.0) * Mat::Identity();
}

// Newtonian Cauchy stress (2-3)/(2-4): sigma = -p I + 2 mu eps_dot   [Pa].
inline Mat newtonian_stress(double p, double mu, const Mat& strain_rate_tensor) {
    return -p * Mat::Identity() + 2.0 * mu * strain_rate_tensor;
}

// Result of inverting a shape tensor with the conditioning guard.
struct ShapeInverse {
    Mat inverse = Mat::Identity();
    bool fallback = false;
};

// Inverse of the shape tensor (2-15) M = sum_J w x_IJ (x) x_IJ V_J   [m^2 -> 1/m^2], guarded.
// M is symmetric positive semi-definite. If the particle has fewer than `min_neighbours`
// neighbours or the reciprocal condition number lambda_min / lambda_max < rcond_min (a
// splash particle, a filament), M^-1 is replaced by I / m0, m0 = isotropic lattice value of M
// (tr M / d on a full lattice): with the Gaussian kernel w x / m0 is then the plain kernel
// gradient (grad w = -2 x / h^2 w and m0 -> h^2 / 2), a lower-order but stable rule.
ShapeInverse invert_shape_tensor(const Mat& shape_tensor, int neighbours, int min_neighbours,
                                 double rcond_min, double isotropic_value);

// Ghost (wall) pressure by Shepard interpolation with the hydrostatic correction (2-42):
//   p_s = (sum_f p_f w_sf - (g - a_s) . sum_f rho_f x_sf w_sf) / sum_f w_sf,  x_sf = x_f - x_s
// The sums are accumulated by the caller: sum_pw = sum p_f w, sum_rho_xw = sum rho_f x_sf w,
// sum_w = sum w. Returns 0 when the ghost has no fluid neighbour (sum_w == 0).
// With g pointing down and the ghost below the fluid, (g . x_sf) < 0, so p_s > p_f:
// the pressure keeps increasing into a floor, as hydrostatics requires.
inline double wall_pressure(double sum_pw, const Vec& sum_rho_xw, double sum_w, const Vec& gravity,
                            const Vec& wall_acceleration) {
    if (!(sum_w > 0.0)) {
        return 0.0;
    }
    return (sum_pw - (gravity - wall_acceleration).dot(sum_rho_xw)) / sum_w;
}

// No-slip ghost velocity (2-40): v_s = 2 v_wall - v_tilde, v_tilde = Shepard average of the
// neighbouring fluid velocities (2-41).
inline Vec no_slip_velocity(const Vec& wall_velocity, const Vec& interpolated_fluid_velocity) {
    return 2.0 * wall_velocity - interpolated_fluid_velocity;
}

// Stable time step of the explicit scheme (§2.4):
//   dt = min(C_cfl h / (c0 + |v|_max), C_visc rho0 h^2 / mu, C_f sqrt(h / max(|g|, |a|_max)))
// [s]; the viscous limit is skipped for mu = 0.
struct TimeStepLimits {
    double acoustic = 0.0;
    double viscous = 0.0;
    double force = 0.0;
    double value() const { return std::min(acoustic, std::min(viscous, force)); }
};
inline TimeStepLimits stable_time_step(double h, double c0, double v_max, double rho0, double mu,
                                       double a_max, double c_cfl, double c_visc, double c_force) {
    TimeStepLimits limits;
    limits.acoustic = c_cfl * h / (c0 + v_max);
    limits.viscous =
        mu > 0.0 ? c_visc * rho0 * h * h / mu : std::numeric_limits<double>::infinity();
    const double a = std::max(a_max, 1e-12);
    limits.force = c_force * std::sqrt(h / a);
    return limits;
}

// Prescribed sinusoidal wall motion of the sloshing tank (2-51):
//   u(t) = -(2 pi / T) A0 sin(2 pi t / T) along `direction` (unit vector)
// displacement d(t) = A0 (cos(2 pi t / T) - 1) (d(0) = 0), acceleration
// a(t) = du/dt = -(2 pi / T)^2 A0 cos(2 pi t / T) (the a_s of (2-42)).
struct SinusoidalMotion {
    double amplitude = 0.0; // A0 [m]
    double period = 1.0;    // T [s]
    Vec direction = Vec::UnitX();

    double omega() const { return 2.0 * std::numbers::pi / period; }
    Vec displacement(double t) const {
        return amplitude * (std::cos(omega() * t) - 1.0) * direction;
    }
    Vec velocity(double t) const {
        return -omega() * amplitude * std::sin(omega() * t) * direction;
    }
    Vec acceleration(double t) const {
        return -omega() * omega() * amplitude * std::cos(omega() * t) * direction;
    }
};

} // namespace fsi::fluid
