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
inline fluid::FluidScene base_scene(double dx, double sound_speed, const Vec& gravity) {
    fluid::FluidScene scene;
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
inline void add_water(fluid::FluidScene& scene, const Vec& lower, const Vec& upper,
                      double surface) {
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

} // namespace fsi::adapters::testing
