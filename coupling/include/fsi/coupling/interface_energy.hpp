#pragma once
// Energy bookkeeping of the coupling interface (docs/coupling.md, "Interface-energy check").
//
// An explicit partitioned scheme exchanges the momentum of the interface exactly (the solid
// receives the window-averaged reaction of the fluid's pair forces) but not its energy: the
// fluid computes its forces on ghost particles moved along a kinematic prediction of the solid
// (x_{n-1} + v_{n-1} tau + a_{n-1} tau^2 / 2), while the solid then moves along its own path
// under forces that may be a window old (parallel scheme). The difference of the two works is
// energy the interface creates (or destroys); an unstable scheme (added mass, too long a
// window) creates it window after window. Per window n of length dt:
//
//   work on the solid  W_s += sum_i F_s,i . (x_n,i - x_{n-1},i)            (F_s: the forces the
//                                                                           solid applied)
//   work of the fluid  W_f += sum_i F_f,i . (v_{n-1},i dt + a_{n-1},i dt^2 / 2)  (F_f: the forces
//                                                                           the fluid returned)
//   created            E_c  = W_s - W_f
//
// Serial scheme F_s = F_f = forces of window n; parallel scheme F_s = forces of window n-1.
// The bound is the energy the fluid holds at the start beyond the lowest state it can reach
// (potential energy above the lowest point of its tank plus kinetic energy): physically
// W_s cannot exceed it, and E_c is zero. The measure compared with it is max(W_s, E_c).

#include "fsi/coupling/messages.hpp"

#include <span>
#include <vector>

namespace fsi::coupling {

// Work of forces along displacements, W = sum_i F_i . (x_end,i - x_begin,i)
// [J; 2D: N/m * m = J/m].
double displacement_work(std::span<const core::Vec> forces, std::span<const core::Vec> x_begin,
                         std::span<const core::Vec> x_end);

// Work of forces along the fluid's kinematic prediction of the ghosts over a window dt,
// W = sum_i F_i . (v_i dt + a_i dt^2 / 2) [J; 2D: J/m].
double predicted_work(std::span<const core::Vec> forces, std::span<const core::Vec> velocities,
                      std::span<const core::Vec> accelerations, double dt);

// Energy a body of particles (positions x [m], velocities v [m/s], masses m [kg; 2D: kg/m])
// can give away in gravity g [m/s^2] inside `domain`: potential energy above the lowest point
// of the domain plus kinetic energy,
//   E = sum_i m_i g . (x_low - x_i) + sum_i m_i |v_i|^2 / 2,
// x_low the corner of the domain (or particle, if one lies lower) where -g . x is smallest
// [J; 2D: J/m]. v may be empty (at rest).
double available_energy(std::span<const core::Vec> x, std::span<const core::Vec> v,
                        std::span<const double> m, const core::Vec& g, const core::Box& domain);

// The trigger of the check: the interface measure exceeds factor x bound. A bound <= 0
// (unknown) never triggers.
bool interface_energy_exceeded(double measure, double bound, double factor);

// Accumulates W_s and W_f window by window (the coupler's monitor). Allocates in start()
// only; end_window() copies into buffers of the interface size.
class InterfaceEnergyMonitor {
  public:
    explicit InterfaceEnergyMonitor(Scheme scheme) : scheme_(scheme) {}

    // Initial data (window 0): solid state and fluid forces at t_begin.
    void start(const InterfaceData& solid, const InterfaceData& fluid);
    // After window n of length dt: the fluid's forces of window n and the solid's state at
    // its end.
    void end_window(const InterfaceData& fluid, const InterfaceData& solid, double dt);

    double solid_work() const { return solid_work_; }            // W_s [J; 2D: J/m]
    double fluid_work() const { return fluid_work_; }            // W_f
    double created() const { return solid_work_ - fluid_work_; } // E_c
    double measure() const;                                      // max(W_s, E_c)

    // Checkpoint and restart: archive(name, member) for every member (a core checkpoint file
    // writes or reads them; core/include/fsi/core/checkpoint_file.hpp).
    template <class Archive> void archive(Archive& a) {
        a("energy.solid_work", solid_work_);
        a("energy.fluid_work", fluid_work_);
        a("energy.x", x_);
        a("energy.v", v_);
        a("energy.a", a_);
        a("energy.force", force_);
    }

  private:
    Scheme scheme_;
    double solid_work_ = 0.0;
    double fluid_work_ = 0.0;
    std::vector<core::Vec> x_; // solid state at the window start
    std::vector<core::Vec> v_;
    std::vector<core::Vec> a_;
    std::vector<core::Vec> force_; // fluid forces of the previous window (parallel scheme)
};

} // namespace fsi::coupling
