#pragma once
// Probe time series of the fluid (columns "<probe>.<quantity>" of probes.csv):
//   wave_gauge     <name>.elevation  highest fluid particle with |x_p - x| < dx, plus dx/2 [m]
//                                    (the tank floor height if the gauge is dry)
//   pressure       <name>.pressure   fluid pressure at a point, interpolated like a wall ghost
//                                    (2-42): Shepard average + hydrostatic correction [Pa]
//   surge_front    <name>.x          rightmost fluid particle within 2 dx of the floor, plus
//                                    dx/2 (its outer edge) [m]
//   column_height  <name>.height     highest fluid particle within 2 dx of x (a wall), plus
//                                    dx/2 [m]
//   kinetic_energy <name>.energy     sum 1/2 m |v|^2 [J/m in 2D]
// plus diagnostics.shape_fallbacks (fluid particles on the shape-tensor fallback at the last
// evaluation), diagnostics.wall_penetration (deepest fluid particle beyond the tank's inner
// faces [m], 0 when none crossed), diagnostics.wall_guard_events (particles mirrored back by
// the wall guard since the start, see FluidParameters::guard_walls), diagnostics.wall_guard_depth
// (deepest position beyond a face the guard found since the start [m]), diagnostics.dt (last
// time step [s]) and diagnostics.removed_particles (fluid particles removed through the open
// top since the start, FluidModel::removed_count()). Coordinates of a probe with frame = "tank"
// (default) move with the tank.

#include "fsi/fluid/fluid_case.hpp"
#include "fsi/fluid/fluid_model.hpp"

#include <string>
#include <vector>

namespace fsi::fluid {

class FluidProbes {
  public:
    FluidProbes(std::vector<ProbeSpec> probes, const Box& tank_inner, const WallMotion& motion,
                bool closed_top);
    const std::vector<std::string>& columns() const { return columns_; }
    // Evaluate every column for the current solver state; dt = last time step.
    void evaluate(const FluidModel& solver, double dt, std::vector<double>& values) const;

  private:
    std::vector<ProbeSpec> probes_;
    Box tank_inner_;
    WallMotion motion_;
    bool closed_top_ = false;
    std::vector<std::string> columns_;
};

} // namespace fsi::fluid
