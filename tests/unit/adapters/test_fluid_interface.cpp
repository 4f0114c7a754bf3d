// The fluid side of the FSI interface (adapters/fluid_adapter.hpp): conservation of momentum
// across the interface, and the acoustic pressure on a piston.
#include "fsi_test_scenes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>

namespace fsi::adapters::testing {
namespace {

Vec fluid_momentum(const fluid::FluidModel& solver) {
    Vec p = Vec::Zero();
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        p += solver.masses()[i] * solver.velocities()[i];
    }
    return p;
}

// A compressed block of water (p > 0) next to a solid band moving and accelerating into it,
// no gravity, no walls: over every window the forces sent to the solid times the window length
// equal minus the fluid's momentum change.
TEST(FsiFluidInterface, WindowForcesEqualMinusFluidMomentumChange) {
    const double dx = 0.01;
    fluid::FluidCase scene = base_scene(dx, 20.0, Vec::Zero());
    scene.parameters.domain = core::Box{Vec(-0.2, -0.2), Vec(0.4, 0.4)};
    for (const Vec& x : core::fill_box(Vec(0.0, 0.0), Vec(0.12, 0.12), dx)) {
        scene.fluid.position.push_back(x);
        // Compressed by up to 1 % and stirred, so that pressure and viscous pair forces act.
        scene.fluid.density.push_back(1000.0 * (1.0 + 0.01 * std::sin(40.0 * x(0) + 13.0 * x(1))));
        scene.fluid.velocity.push_back(
            Vec(0.05 * std::cos(30.0 * x(1)), 0.03 * std::sin(20.0 * x(0))));
    }
    const coupling::InterfaceDescription band = band_box(Vec(-0.04, -0.02), Vec(0.0, 0.14), dx);
    FluidAdapter adapter(std::move(scene), FluidCouplingSettings{}, "");
    adapter.initialize(welcome_for(band));
    ASSERT_EQ(adapter.removed_fluid_particles(), 0);

    coupling::InterfaceData sent;
    double t = 0.0;
    for (int window = 0; window < 4; ++window) {
        const Vec velocity(0.2, 0.05 * window);
        const Vec acceleration(3.0, -1.0);
        adapter.read_interface(rigid_state(band, velocity * t, velocity, acceleration), t, 0.0);
        const Vec before = fluid_momentum(adapter.solver());
        double window_length = 0.0;
        for (int step = 0; step < 5; ++step) {
            const double dt = adapter.stable_time_step();
            adapter.advance(t, dt);
            t += dt;
            window_length += dt;
        }
        adapter.write_interface(sent);
        const Vec change = fluid_momentum(adapter.solver()) - before;
        const Vec impulse = total(sent.forces) * window_length;
        double scale = 0.0;
        for (const Vec& f : sent.forces) {
            scale += f.norm() * window_length;
        }
        ASSERT_GT(scale, 1e-6) << "the band must exert a force in this test";
        // Round-off of sums over ~10^4 pair terms of magnitude <= scale.
        const double kRoundOff = 1e-11;
        EXPECT_LT((impulse + change).norm(), kRoundOff * scale)
            << "window " << window << ": impulse " << impulse.transpose() << ", fluid change "
            << change.transpose();
    }
}

// A piston (4 layers of solid band particles) pushed at constant velocity v into still water
// (no gravity) carries the acoustic pressure rho0 c0 v until the wave reflected at the far
// wall comes back. The water column runs along y and is periodic in x, so that no side wall
// shares the load of the piston.
TEST(FsiFluidInterface, PistonPressureIsAcousticImpedance) {
    const double dx = 0.01;
    const double c0 = 20.0;
    const double v = 0.05;     // [m/s], Mach 0.0025: linear acoustics
    const double length = 0.6; // water column [m]
    const double width = 0.1;  // periodic width [m]
    fluid::FluidCase scene = base_scene(dx, c0, Vec::Zero());
    scene.parameters.artificial_viscosity = 0.02;
    scene.parameters.domain = core::Box{Vec(-0.1, -0.1), Vec(width + 0.1, length + 0.1)};
    scene.parameters.periodic_x = true;
    scene.parameters.periodic_lower = 0.0;
    scene.parameters.periodic_length = width;
    for (const Vec& x : core::fill_box(Vec(0.0, 0.0), Vec(width, length), dx)) {
        scene.fluid.position.push_back(x);
    }
    const double wall = 4 * dx;
    scene.walls.position = core::fill_box(Vec(0.0, length), Vec(width, length + wall), dx);
    scene.walls.no_slip.assign(scene.walls.position.size(), 0);
    const coupling::InterfaceDescription piston = band_box(Vec(0.0, -wall), Vec(width, 0.0), dx);
    FluidCouplingSettings settings;
    settings.no_slip = false;
    FluidAdapter adapter(std::move(scene), settings, "");
    adapter.initialize(welcome_for(piston));

    // The reflected wave is back at the piston at 2 L / c0 = 0.06 s; measure over
    // [0.2, 0.9] of that time, after the start-up ringing.
    const double t_return = 2.0 * length / c0;
    coupling::InterfaceData sent;
    double t = 0.0;
    double impulse = 0.0, measured_time = 0.0;
    while (t < 0.9 * t_return) {
        adapter.read_interface(rigid_state(piston, Vec(0.0, v * t), Vec(0.0, v), Vec::Zero()), t,
                               0.0);
        double window_length = 0.0;
        for (int step = 0; step < 2; ++step) {
            const double dt = adapter.stable_time_step();
            adapter.advance(t, dt);
            t += dt;
            window_length += dt;
        }
        adapter.write_interface(sent);
        if (t > 0.2 * t_return) {
            impulse += total(sent.forces)(1) * window_length;
            measured_time += window_length;
        }
    }
    const double pressure = -impulse / measured_time / width; // the force on the piston is -y
    const double expected = 1000.0 * c0 * v;
    const double kAcousticTolerance = 0.05; // brief: within 5 % of rho0 c0 v
    EXPECT_NEAR(pressure, expected, kAcousticTolerance * expected);
    RecordProperty("piston_pressure_Pa", std::to_string(pressure));
    std::cout << "piston pressure " << pressure << " Pa, rho0 c0 v = " << expected << " Pa\n";
}

} // namespace
} // namespace fsi::adapters::testing
