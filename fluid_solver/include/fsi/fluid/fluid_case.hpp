#pragma once
// Fluid scene from a case file: parameters, water blocks, tank walls, wall motion, probes.
// Case schema (SI units; see docs/fluid.md for every key and its default):
//   [case]                 name, kind, description, t_end, output_interval, probe_interval
//   [fluid]                dx, density, sound_speed, gamma, viscosity | reynolds (+
//                          reference_velocity, reference_length), artificial_viscosity,
//                          density_filter_interval, cfl, viscous_number, force_number,
//                          time_step, gravity, h_over_dx, support_over_h,
//                          expected_max_velocity, initial_pressure, ghost_shape_tensor, ...
//   [[fluid.block]]        lower, upper               (rectangles of water)
//   [[fluid.wall]]         lower, upper, slip         (internal rigid walls: boxes of fixed
//                                                      ghosts, parts outside the tank dropped)
//   [fluid.tank]           lower, upper, wall_layers, slip, closed_top, periodic_x
//   [fluid.tank.motion]    type = "none" | "sinusoid", amplitude, period, direction
//   [[fluid.probe]]        name, type, x | position, frame

#include "fsi/core/config.hpp"
#include "fsi/fluid/fluid_model.hpp"

#include <string>
#include <vector>

namespace fsi::fluid {

enum class ProbeType { wave_gauge, pressure, surge_front, column_height, kinetic_energy };

struct ProbeSpec {
    std::string name;
    ProbeType type = ProbeType::kinetic_energy;
    Vec position = Vec::Zero(); // pressure probe point
    double x = 0.0;             // wave_gauge / column_height abscissa
    bool tank_frame = true;     // coordinates move with the tank
};

struct FluidCase {
    std::string name;
    double t_end = 0.0;
    double output_interval = 0.0;
    double probe_interval = 0.0;
    double fixed_time_step = 0.0; // 0: adaptive
    FluidParameters parameters;
    FluidInit fluid;
    WallInit walls;
    WallMotion motion;
    Box tank_inner;                  // the water region of the tank at t = 0
    std::vector<Box> internal_walls; // [[fluid.wall]] boxes (their ghosts are in `walls`)
    double fluid_height = 0.0;       // initial water depth H [m]
    bool closed_top = false;
    double expected_max_velocity = 0.0;
    std::vector<ProbeSpec> probes;
};

// Read the fluid part of a case ([case] and [fluid...]); throws ConfigError naming file, key
// and value for anything malformed or non-physical. Logs a warning when c0 violates (2-7).
FluidCase build_fluid_case(const core::CaseConfig& config);

} // namespace fsi::fluid
