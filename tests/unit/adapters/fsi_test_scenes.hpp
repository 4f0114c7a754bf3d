#pragma once
// Small fluid scenes with a solid interface band, driven through the FluidAdapter exactly as a
// coupled run drives it (read_interface, substeps, write_interface per window), for the FSI
// interface tests.

#include "fsi/adapters/fluid_adapter.hpp"
#include "fsi/core/geometry.hpp"
#include "fsi/fluid/physics.hpp"

#include <vector>

namespace fsi::adapters::testing {

using core::Vec;

// Band description of a lattice box of solid particles of spacing dx.
inline coupling::InterfaceDescription band_box(const Vec& lower, const Vec& upper, double dx) {
    coupling::InterfaceDescription band;
    band.reference_positions = core::fill_box(lower, upper, dx);
    for (std::size_t k = 0; k < band.reference_positions.size(); ++k) {
        band.ids.push_back(static_cast<core::ParticleId>(k));
        band.volumes.push_back(dx * dx);
    }
    return band;
}

// A still-water scene parameter set: rho0 = 1000, the given c0, alpha = 0.1, water viscosity.
inline fluid::FluidCase base_scene(double dx, double sound_speed, const Vec& gravity) {
    fluid::FluidCase scene;
    scene.name = "test";
    fluid::FluidParameters& p = scene.parameters;
    p.dx = dx;
    p.rest_density = 1000.0;
    p.sound_speed = sound_speed;
    p.viscosity = 1e-3;
    p.artificial_viscosity = 0.1;
    p.gravity = gravity;
    return scene;
}

// Water blocks at hydrostatic density for a free surface at `surface` (gravity along -y).
inline void add_water(fluid::FluidCase& scene, const Vec& lower, const Vec& upper, double surface) {
    const fluid::FluidParameters& p = scene.parameters;
    const double g = -p.gravity(1);
    for (const Vec& x : core::fill_box(lower, upper, p.dx)) {
        scene.fluid.position.push_back(x);
        const double pressure = p.rest_density * g * (surface - x(1));
        scene.fluid.density.push_back(
            fluid::tait_density(pressure, p.rest_density, p.sound_speed, p.gamma));
    }
}

inline coupling::Welcome welcome_for(const coupling::InterfaceDescription& band) {
    coupling::Welcome welcome;
    welcome.solid_interface = band;
    return welcome;
}

// Solid state of a band at rest at its reference positions (or moving rigidly).
inline coupling::InterfaceData rigid_state(const coupling::InterfaceDescription& band,
                                           const Vec& displacement, const Vec& velocity,
                                           const Vec& acceleration) {
    coupling::InterfaceData data;
    for (const Vec& x : band.reference_positions) {
        data.positions.push_back(x + displacement);
        data.velocities.push_back(velocity);
        data.accelerations.push_back(acceleration);
    }
    return data;
}

inline Vec total(const std::vector<Vec>& values) {
    Vec sum = Vec::Zero();
    for (const Vec& v : values) {
        sum += v;
    }
    return sum;
}

// Still water in an open tank [0, tank_length] x [0, 0.3] with 4 free-slip wall layers; the
// water itself is added with add_water.
inline fluid::FluidCase plate_tank_scene(double dx, double tank_length, double gravity) {
    fluid::FluidCase scene = base_scene(dx, 15.0, Vec(0.0, -gravity));
    scene.tank_inner = core::Box{Vec(0.0, 0.0), Vec(tank_length, 0.3)};
    scene.walls.position =
        core::tank_wall_layers(scene.tank_inner.lower, scene.tank_inner.upper, dx, 4, false);
    scene.walls.no_slip.assign(scene.walls.position.size(), 0);
    scene.parameters.domain = core::Box{Vec(-0.06, -0.06), Vec(tank_length + 0.06, 0.6)};
    return scene;
}

struct StillPlateLoad {
    double mean_load = 0.0;    // horizontal force on the plate averaged over t > 0.1 s [N/m]
    bool side_changed = false; // a fluid particle got to the other side of the plate
};

// Holds the plate at rest for 0.3 s in windows of 5 fluid steps and averages the window forces
// the adapter sends after t = 0.1 s (the start-up transient). Fluid particles 0..left_count-1
// start left of plate_left, the others right of plate_right.
inline StillPlateLoad run_still_plate(FluidAdapter& adapter,
                                      const coupling::InterfaceDescription& plate, Index left_count,
                                      double plate_left, double plate_right) {
    const coupling::InterfaceData at_rest =
        rigid_state(plate, Vec::Zero(), Vec::Zero(), Vec::Zero());
    StillPlateLoad result;
    coupling::InterfaceData sent;
    double t = 0.0, impulse = 0.0, measured = 0.0;
    const double t_end = 0.3, t_measure = 0.1;
    while (t < t_end) {
        adapter.read_interface(at_rest, t, 0.0);
        double window_length = 0.0;
        for (int step = 0; step < 5; ++step) {
            const double dt = adapter.stable_time_step();
            adapter.advance(t, dt);
            t += dt;
            window_length += dt;
        }
        adapter.write_interface(sent);
        if (t > t_measure) {
            impulse += total(sent.forces)(0) * window_length;
            measured += window_length;
        }
        const fluid::FluidModel& solver = adapter.solver();
        for (Index i = 0; i < solver.fluid_count(); ++i) {
            const double x = solver.positions()[i](0);
            const bool left = solver.fluid_ids()[i] < left_count; // ids: the initial order
            result.side_changed |= left ? x > plate_left : x < plate_right;
        }
    }
    result.mean_load = impulse / measured;
    return result;
}

} // namespace fsi::adapters::testing
