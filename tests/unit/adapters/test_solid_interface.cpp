// The solid side of the FSI interface (adapters/solid_adapter.hpp): the band selection and the
// exchange of state and forces.
#include "fsi/adapters/solid_adapter.hpp"
#include "fsi/core/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fsi::adapters {
namespace {

using core::Vec;

// A 12 x 8 lattice block: the band of width 2 dx holds the particles at most 2 rows deep.
TEST(FsiSolidInterface, BandHoldsParticlesWithinTheWidthOfTheSurface) {
    const double dx = 0.01;
    const std::vector<Vec> points = core::fill_box(Vec(0.0, 0.0), Vec(0.12, 0.08), dx);
    ASSERT_EQ(points.size(), 96u);
    EXPECT_EQ(surface_particles(points, dx).size(), 2u * 12 + 2u * 6);
    const std::vector<Index> band = interface_band(points, dx, 2.0 * dx, std::nullopt);
    // Interior core more than 2 dx from every surface particle: (12 - 6) x (8 - 6).
    EXPECT_EQ(band.size(), 96u - 6u * 2u);
    for (Index i : band) {
        const Vec& x = points[i];
        const double depth =
            std::min({x(0), 0.12 - x(0), x(1), 0.08 - x(1)}) - 0.5 * dx; // rows below the surface
        EXPECT_LE(depth, 2.0 * dx + 1e-12);
    }
    // A wetted box keeps only the band particles inside it.
    const std::vector<Index> upper =
        interface_band(points, dx, 2.0 * dx, core::Box{Vec(-1.0, 0.04), Vec(1.0, 1.0)});
    for (Index i : upper) {
        EXPECT_GE(points[i](1), 0.04);
    }
    EXPECT_LT(upper.size(), band.size());
}

// An 8 cm square block of soft material, time step 1e-4 s; critical_stretch 0 = no failure.
solid::SolidCase block(double dx, double critical_stretch) {
    std::vector<Vec> points = core::fill_box(Vec(0.0, 0.0), Vec(0.08, 0.08), dx);
    std::vector<double> volumes(points.size(), dx * dx);
    solid::SolidParameters parameters;
    parameters.density = 1000.0;
    parameters.youngs_modulus = 1e6;
    parameters.poisson_ratio = 0.25;
    parameters.horizon = 3.015 * dx;
    parameters.critical_stretch = critical_stretch;
    solid::SolidCase scene;
    scene.model = std::make_unique<solid::SolidModel>(points, volumes, dx, parameters);
    scene.time_step = 1e-4;
    return scene;
}

// Forces received for a window act on the band particles: at rest (no internal force), the
// acceleration sent after a step is F / m on a band particle and zero on the others.
TEST(FsiSolidInterface, ReceivedForcesDriveTheBandParticles) {
    const double dx = 0.01;
    solid::SolidCase scene = block(dx, 0.0);
    scene.time_step = 1e-9; // a tiny step: internal forces stay at round-off level
    std::vector<Index> band =
        interface_band(scene.model->reference_positions(), dx, dx, std::nullopt);
    SolidAdapter adapter(std::move(scene), band, "");
    const coupling::InterfaceDescription description = adapter.describe();
    ASSERT_EQ(description.size(), band.size());
    coupling::InterfaceData received;
    const Vec force(2e-3, -1e-3); // [N/m]
    received.forces.assign(band.size(), force);
    adapter.read_interface(received, 0.0, 1e-9);
    adapter.advance(0.0, 1e-9);
    coupling::InterfaceData sent;
    adapter.write_interface(sent);
    ASSERT_EQ(sent.accelerations.size(), band.size());
    const double mass = 1000.0 * dx * dx;
    // Internal forces of the displacement after one step of 1e-9 s are ~1e-9 of the load.
    const double kTolerance = 1e-6;
    for (std::size_t k = 0; k < band.size(); ++k) {
        EXPECT_NEAR(sent.accelerations[k](0), force(0) / mass, kTolerance * force.norm() / mass);
        EXPECT_NEAR(sent.accelerations[k](1), force(1) / mass, kTolerance * force.norm() / mass);
        EXPECT_EQ(sent.positions[k],
                  description.reference_positions[k] + adapter.model().displacements()[band[k]]);
    }
    // Interior particles (not in the band) feel no external force.
    for (Index i = 0; i < adapter.model().size(); ++i) {
        if (std::find(band.begin(), band.end(), i) == band.end()) {
            EXPECT_LT(adapter.model().accelerations()[i].norm(), kTolerance * force.norm() / mass);
        }
    }
}

// A small block that can fracture (critical stretch given): by default every particle is in
// the band, so faces opened by a crack are exchanged; band = "surface" restores the surface
// band. The corner particle's bonds are all cut (an L-shaped notch around it): the solid
// releases it, it stays in the band and moves as a free particle under its fluid force alone.
solid::SolidCase fracturing_block(double dx) {
    return block(dx, 0.05);
}

// The same block with every bond of the corner particle (0.005, 0.005) cut: all leave the
// square [0, dx]^2 through its right or top edge (the notches run slightly past the corner).
solid::SolidCase block_with_free_corner(double dx) {
    solid::SolidCase scene = fracturing_block(dx);
    const double past = 1e-4 * dx;
    scene.model->add_notch(Vec(dx, -dx), Vec(dx, dx + past));
    scene.model->add_notch(Vec(-dx, dx), Vec(dx + past, dx));
    return scene;
}

TEST(FsiSolidInterface, FracturingSolidPutsEveryParticleInTheBand) {
    const double dx = 0.01;
    solid::SolidCase scene = fracturing_block(dx);
    SolidCouplingSettings settings;
    settings.band_width = dx;
    EXPECT_EQ(select_band(*scene.model, settings).size(), 64u);
    settings.whole_body = false; // band = "surface": the two outer rings (within dx of it)
    EXPECT_EQ(select_band(*scene.model, settings).size(), 64u - 16u);
    settings.whole_body = true;
    settings.wetted_region = core::Box{Vec(-1.0, 0.04), Vec(1.0, 1.0)};
    EXPECT_EQ(select_band(*scene.model, settings).size(), 32u);
}

TEST(FsiSolidInterface, ReleasedParticleStaysInTheBandAndMovesUnderItsFluidForce) {
    const double dx = 0.01;
    solid::SolidCase scene = block_with_free_corner(dx);
    SolidCouplingSettings settings;
    settings.band_width = dx;
    const std::vector<Index> band = select_band(*scene.model, settings);
    const Index corner = 0; // fill_box order: x fastest, the first point is (dx/2, dx/2)
    ASSERT_EQ(scene.model->reference_positions()[corner], Vec(0.5 * dx, 0.5 * dx));
    const auto slot = std::find(band.begin(), band.end(), corner);
    ASSERT_NE(slot, band.end());
    const std::size_t k = static_cast<std::size_t>(slot - band.begin());

    SolidAdapter adapter(std::move(scene), band, "");
    coupling::InterfaceData received;
    received.forces.assign(band.size(), Vec::Zero());
    const Vec force(2e-3, 1e-3); // [N/m] on the corner particle only
    received.forces[k] = force;
    const double dt = 1e-4;
    const int steps = 10;
    for (int n = 0; n < steps; ++n) {
        adapter.read_interface(received, n * dt, dt);
        adapter.advance(n * dt, dt);
    }
    const solid::SolidModel& model = adapter.model();
    EXPECT_EQ(model.released()[corner], 1);
    EXPECT_EQ(model.released_count(), 1);
    // Still exchanged: its state goes to the fluid as before.
    coupling::InterfaceData sent;
    adapter.write_interface(sent);
    ASSERT_EQ(sent.positions.size(), band.size());
    EXPECT_EQ(sent.positions[k],
              model.reference_positions()[corner] + model.displacements()[corner]);
    // Free particle: a = F / m exactly, and velocity Verlet integrates a constant acceleration
    // exactly: u = a t^2 / 2.
    const double mass = 1000.0 * dx * dx;
    const Vec a = force / mass;
    const double kRoundOff = 1e-12; // relative, sums of a few terms
    EXPECT_NEAR((sent.accelerations[k] - a).norm(), 0.0, kRoundOff * a.norm());
    const double t = steps * dt;
    const Vec expected = 0.5 * a * t * t;
    EXPECT_NEAR((model.displacements()[corner] - expected).norm(), 0.0,
                1e-9 * expected.norm()); // a few ulps of the position sums
    // The rest of the block, unloaded and no longer bonded to it, stays at rest.
    for (Index i = 1; i < model.size(); ++i) {
        EXPECT_LT(model.displacements()[i].norm(), 1e-3 * expected.norm());
    }
}

// Kinematic contact with the tank: a released particle driven into the floor stops on it (no
// velocity into it) and keeps sliding along it; a particle that starts below the floor (a
// buried root) is left alone.
TEST(FsiSolidInterface, BoxContactKeepsAFreePieceOnTheFloor) {
    const double dx = 0.01;
    solid::SolidCase scene = block_with_free_corner(dx);
    SolidCouplingSettings settings;
    settings.band_width = dx;
    const std::vector<Index> band = select_band(*scene.model, settings);
    SolidAdapter adapter(std::move(scene), band, "");
    const core::Box tank{Vec(-1.0, 0.0), Vec(1.0, 1.0)};
    adapter.set_contact_box(tank);
    coupling::InterfaceData received;
    received.forces.assign(band.size(), Vec::Zero());
    // Corner particle (index 0 and band slot 0): 0.005 m above the floor; a = F/m = (1e3, -2e4)
    // m/s^2 reaches the floor after 0.71 ms.
    ASSERT_EQ(band.front(), 0);
    received.forces[0] = Vec(100.0, -2000.0);
    const double dt = 1e-4;
    for (int n = 0; n < 20; ++n) {
        adapter.read_interface(received, n * dt, dt);
        adapter.advance(n * dt, dt);
    }
    const solid::SolidModel& model = adapter.model();
    const Vec x = model.reference_positions()[0] + model.displacements()[0];
    EXPECT_EQ(x(1), 0.0);                        // on the floor, not below it
    EXPECT_GE(model.velocities()[0](1), 0.0);    // not moving into it
    EXPECT_GT(model.displacements()[0](0), 0.0); // sliding along it under F_x
    EXPECT_GT(adapter.contact_events(), 0);
    // The pure function exempts particles that start outside the box.
    solid::SolidModel::State state = model.checkpoint();
    std::vector<Vec> reference(model.reference_positions().begin(),
                               model.reference_positions().end());
    reference[1](1) = -0.05; // pretend particle 1 is buried below the floor
    state.displacement[1] = Vec(0.0, 0.0);
    EXPECT_EQ(apply_box_contact(reference, tank, state), 0);
    EXPECT_EQ(state.displacement[1], Vec(0.0, 0.0));
}

} // namespace
} // namespace fsi::adapters
