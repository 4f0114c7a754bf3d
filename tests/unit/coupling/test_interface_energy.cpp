// The interface-energy laws and the coupler's monitor (coupling/include/fsi/coupling/
// interface_energy.hpp): work of a known force/displacement series, the available energy of a
// water column, the trigger.
#include "fsi/coupling/interface_energy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

using fsi::core::Box;
using fsi::core::Vec;
using namespace fsi::coupling;

// Sums of a few products of exactly representable numbers, in a fixed order: round-off only.
constexpr double kRoundOff = 1e-12;

Vec v2(double x, double y) {
    Vec v = Vec::Zero();
    v[0] = x;
    v[1] = y;
    return v;
}

TEST(CouplingInterfaceEnergy, DisplacementWorkIsTheSumOfForceDotDisplacement) {
    const std::vector<Vec> f = {v2(2.0, 1.0), v2(-3.0, 0.5)};
    const std::vector<Vec> x0 = {v2(0.0, 0.0), v2(1.0, 1.0)};
    const std::vector<Vec> x1 = {v2(0.5, -1.0), v2(0.0, 3.0)};
    // 2 * 0.5 + 1 * (-1) + (-3) * (-1) + 0.5 * 2 = 4
    EXPECT_NEAR(displacement_work(f, x0, x1), 4.0, kRoundOff);
    EXPECT_NEAR(displacement_work(f, x1, x0), -4.0, kRoundOff);
}

TEST(CouplingInterfaceEnergy, PredictedWorkFollowsUniformAcceleration) {
    const std::vector<Vec> f = {v2(10.0, -4.0)};
    const std::vector<Vec> v = {v2(0.5, 1.0)};
    const std::vector<Vec> a = {v2(2.0, -6.0)};
    const double dt = 0.1;
    // displacement v dt + a dt^2 / 2 = (0.06, 0.07): work 0.6 - 0.28
    EXPECT_NEAR(predicted_work(f, v, a, dt), 0.32, kRoundOff);
}

// nx x ny lattice of spacing dx with cell centres from `lower`.
std::vector<Vec> column(int nx, int ny, double dx, const Vec& lower) {
    std::vector<Vec> x;
    for (int i = 0; i < nx; ++i) {
        for (int j = 0; j < ny; ++j) {
            x.push_back(lower + v2((i + 0.5) * dx, (j + 0.5) * dx));
        }
    }
    return x;
}

TEST(CouplingInterfaceEnergy, AvailableEnergyOfAColumnOnTheFloorIsRhoGLHSquaredHalf) {
    const double dx = 0.01, rho = 1000.0, g = 9.81;
    const int nx = 10, ny = 6;
    const std::vector<Vec> x = column(nx, ny, dx, v2(0.0, 0.0));
    const std::vector<double> m(x.size(), rho * dx * dx);
    const Box tank{v2(0.0, 0.0), v2(0.4, 0.3)};
    const double L = nx * dx, H = ny * dx;
    // sum_i m g y_i over cell centres (j + 1/2) dx is exactly rho g L H^2 / 2.
    const double expected = rho * g * L * H * H / 2.0;
    EXPECT_NEAR(available_energy(x, {}, m, v2(0.0, -g), tank), expected, kRoundOff * expected);

    // The lowest point is the domain's: a domain reaching 0.05 m lower adds M g 0.05.
    const Box deeper{v2(0.0, -0.05), v2(0.4, 0.3)};
    const double mass = rho * L * H;
    EXPECT_NEAR(available_energy(x, {}, m, v2(0.0, -g), deeper), expected + mass * g * 0.05,
                kRoundOff * expected);

    // Kinetic energy adds: all moving at (1, -2) m/s.
    const std::vector<Vec> v(x.size(), v2(1.0, -2.0));
    EXPECT_NEAR(available_energy(x, v, m, v2(0.0, -g), tank), expected + 0.5 * mass * 5.0,
                kRoundOff * expected);
}

TEST(CouplingInterfaceEnergy, AvailableEnergyIsMeasuredAlongGravity) {
    const double dx = 0.01;
    const std::vector<Vec> x = column(4, 2, dx, v2(0.1, 0.0));
    const std::vector<double> m(x.size(), 1.0);
    const Box tank{v2(0.0, 0.0), v2(0.2, 0.1)};
    // Gravity towards -x: heights are x - 0 (the domain's left side).
    double expected = 0.0;
    for (const Vec& xi : x) {
        expected += 2.0 * xi[0];
    }
    EXPECT_NEAR(available_energy(x, {}, m, v2(-2.0, 0.0), tank), expected, kRoundOff);
    // No gravity, at rest: nothing to give.
    EXPECT_EQ(available_energy(x, {}, m, Vec::Zero(), tank), 0.0);
}

TEST(CouplingInterfaceEnergy, TriggerFiresOnlyAboveFactorTimesAKnownBound) {
    EXPECT_FALSE(interface_energy_exceeded(1.0, 1.0, 1.0));
    EXPECT_TRUE(interface_energy_exceeded(1.0 + 1e-9, 1.0, 1.0));
    EXPECT_FALSE(interface_energy_exceeded(1.9, 1.0, 2.0));
    EXPECT_TRUE(interface_energy_exceeded(2.1, 1.0, 2.0));
    EXPECT_FALSE(interface_energy_exceeded(1e9, 0.0, 1.0)); // unknown bound: never
}

// One interface particle moving at constant velocity u under a force F(t) = F0 + r t (window
// average of window n: F0 + r (n - 1/2) dt), windows of dt.
struct Piston {
    double u = 0.5, f0 = 10.0, rate = 100.0, dt = 0.01;
    InterfaceData solid(int n) const {
        InterfaceData d;
        d.positions = {v2(u * n * dt, 0.0)};
        d.velocities = {v2(u, 0.0)};
        d.accelerations = {Vec::Zero()};
        return d;
    }
    InterfaceData fluid(int n) const {
        InterfaceData d;
        d.forces = {v2(n == 0 ? f0 : f0 + rate * (n - 0.5) * dt, 0.0)};
        return d;
    }
};

TEST(CouplingInterfaceEnergyMonitor, SerialSchemeOnAnExactPredictionCreatesNoEnergy) {
    const Piston p;
    InterfaceEnergyMonitor monitor(Scheme::serial_explicit);
    monitor.start(p.solid(0), p.fluid(0));
    double expected = 0.0;
    for (int n = 1; n <= 20; ++n) {
        monitor.end_window(p.fluid(n), p.solid(n), p.dt);
        expected += p.fluid(n).forces[0][0] * p.u * p.dt;
    }
    EXPECT_NEAR(monitor.solid_work(), expected, kRoundOff);
    EXPECT_NEAR(monitor.fluid_work(), expected, kRoundOff);
    EXPECT_NEAR(monitor.created(), 0.0, kRoundOff);
    EXPECT_NEAR(monitor.measure(), expected, kRoundOff);
}

TEST(CouplingInterfaceEnergyMonitor, ParallelSchemeWorksWithTheForcesOfThePreviousWindow) {
    const Piston p;
    InterfaceEnergyMonitor monitor(Scheme::parallel_explicit);
    monitor.start(p.solid(0), p.fluid(0));
    const int windows = 20;
    double on_solid = 0.0;
    for (int n = 1; n <= windows; ++n) {
        monitor.end_window(p.fluid(n), p.solid(n), p.dt);
        on_solid += p.fluid(n - 1).forces[0][0] * p.u * p.dt;
    }
    EXPECT_NEAR(monitor.solid_work(), on_solid, kRoundOff);
    // The lag telescopes: created = -(F_N - F_0) u dt.
    const double created = -(p.fluid(windows).forces[0][0] - p.f0) * p.u * p.dt;
    EXPECT_NEAR(monitor.created(), created, kRoundOff);
}

TEST(CouplingInterfaceEnergyMonitor, SolidLeavingThePredictionCreatesEnergyAndTrips) {
    // The solid reports itself at rest (the fluid's ghosts stand still) but moves along the
    // force: all of its work is created by the interface.
    const double f = 20.0, step = 1e-3, dt = 1e-3;
    InterfaceEnergyMonitor monitor(Scheme::serial_explicit);
    auto solid = [&](int n) {
        InterfaceData d;
        d.positions = {v2(step * n, 0.0)};
        d.velocities = {Vec::Zero()};
        d.accelerations = {Vec::Zero()};
        return d;
    };
    InterfaceData fluid;
    fluid.forces = {v2(f, 0.0)};
    monitor.start(solid(0), fluid);
    const double bound = 0.51; // [J/m]
    int tripped = 0;
    for (int n = 1; n <= 100 && tripped == 0; ++n) {
        monitor.end_window(fluid, solid(n), dt);
        if (interface_energy_exceeded(monitor.measure(), bound, 1.0)) {
            tripped = n;
        }
    }
    EXPECT_NEAR(monitor.fluid_work(), 0.0, kRoundOff);
    EXPECT_NEAR(monitor.created(), monitor.solid_work(), kRoundOff);
    // f * step = 0.02 J/m per window: 0.50 after 25 windows, 0.52 > 0.51 after 26.
    EXPECT_EQ(tripped, 26);
}

TEST(CouplingInterfaceEnergyMonitor, RefusesAWindowOfAnotherSize) {
    InterfaceEnergyMonitor monitor(Scheme::serial_explicit);
    InterfaceData solid;
    solid.positions = {Vec::Zero()};
    solid.velocities = {Vec::Zero()};
    solid.accelerations = {Vec::Zero()};
    InterfaceData fluid;
    fluid.forces = {Vec::Zero()};
    monitor.start(solid, fluid);
    fluid.forces.push_back(Vec::Zero());
    EXPECT_THROW(monitor.end_window(fluid, solid, 1e-3), CouplingError);
}

} // namespace
