// The fluid's solid guard (FluidParameters::guard_solid, docs/fsi.md "No fluid inside the
// solid"): the solid volume fraction c(x) of the solid's particles, the correction of a fluid
// particle found inside (c > 1/2), and a coupled window loop in which water thrown at a solid
// is stopped at its face with the momentum it loses delivered to the solid.
#include "fsi_test_scenes.hpp"

#include "fsi/core/geometry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>

namespace fsi::adapters::testing {
namespace {

constexpr double kSolidDx = 0.001;

fluid::SolidFraction fraction_of(const std::vector<Vec>& solid, const Vec& x,
                                 const Vec& solid_velocity = Vec::Zero()) {
    const core::GaussianKernel kernel(1.2 * kSolidDx, 3.0);
    fluid::SolidFraction c;
    for (const Vec& xs : solid) {
        fluid::add_solid_particle(c, kernel, x, xs, kSolidDx * kSolidDx, solid_velocity);
    }
    return c;
}

// A half-plane of solid particles (x < 0, last row at x = -dx/2): c = 1 deep inside, 1/2 on the
// face x = 0, 0 a kernel support away, and grad c points into the solid.
TEST(FluidSolidFraction, IsOneInsideOneHalfOnTheFaceZeroOutside) {
    const std::vector<Vec> solid =
        core::fill_box(Vec(-0.02, -0.02), Vec(0.0, 0.02), kSolidDx); // 20 x 40 particles
    const double kLatticeTolerance = 0.01; // lattice sum of the Gaussian vs its integral
    EXPECT_NEAR(fraction_of(solid, Vec(-0.01, 0.0)).fraction, 1.0, kLatticeTolerance);
    EXPECT_NEAR(fraction_of(solid, Vec(0.0, 0.0)).fraction, 0.5, kLatticeTolerance);
    EXPECT_NEAR(fraction_of(solid, Vec(0.0, 0.0003)).fraction, 0.5, kLatticeTolerance);
    EXPECT_EQ(fraction_of(solid, Vec(3.7 * kSolidDx, 0.0)).fraction, 0.0);
    const Vec gradient = fraction_of(solid, Vec(0.0, 0.0)).gradient;
    EXPECT_LT(gradient(0), 0.0); // c falls towards +x (out of the solid)
    EXPECT_NEAR(gradient(1), 0.0, 1e-9 * std::abs(gradient(0)));
}

// A particle half a spacing inside the face, moving into the solid (v_x = -2 m/s) while the solid
// moves at +0.5 m/s: mirrored to just outside the face (c < 1/2), its velocity relative to the
// solid's along the normal becomes zero, the tangential velocity is kept. A particle outside
// is left alone.
TEST(FluidSolidGuardCorrection, MirrorsOutAndStopsTheApproach) {
    const std::vector<Vec> solid = core::fill_box(Vec(-0.02, -0.02), Vec(0.0, 0.02), kSolidDx);
    const Vec solid_velocity(0.5, 0.0);
    const Vec x(-0.0004, 0.0002);
    const Vec v(-2.0, 0.3);
    const fluid::SolidFraction c = fraction_of(solid, x, solid_velocity);
    ASSERT_GT(c.fraction, 0.5);
    const fluid::SolidGuardCorrection out = fluid::solid_guard_correction(x, v, c, kSolidDx);
    const double kNormalTolerance = 1e-6; // lattice asymmetry along the face
    EXPECT_NEAR(out.normal(0), 1.0, kNormalTolerance);
    // First-order depth on the continuum profile c = erfc(x / h) / 2 of a half-plane:
    // (c - 1/2) / |c'| = erf(0.4 / 1.2) / 2 / (exp(-(0.4 / 1.2)^2) / (sqrt(pi) h)) = 0.4306 mm,
    // so x' = -0.4 + 2 * 0.4306 mm + the clearance 0.05 dx_s (a little beyond the exact
    // mirror image 0.4 mm).
    const double h = 1.2 * kSolidDx;
    const double depth = 0.5 * std::erf(0.0004 / h) * std::sqrt(std::numbers::pi) * h /
                         std::exp(-(0.0004 / h) * (0.0004 / h));
    const double kLatticeTolerance = 0.01 * kSolidDx; // lattice sum vs the continuum profile
    EXPECT_NEAR(out.position(0), -0.0004 + 2.0 * depth + 0.05 * kSolidDx, kLatticeTolerance);
    EXPECT_LT(fraction_of(solid, out.position).fraction, 0.5);
    const double kRoundOff = 1e-12; // [m/s] a few operations on O(1) values
    EXPECT_NEAR((out.velocity - solid_velocity).dot(out.normal), 0.0, kRoundOff);
    const Vec change = out.velocity - v; // along the normal only: tangential velocity kept
    EXPECT_NEAR(change.dot(Vec(-out.normal(1), out.normal(0))), 0.0, kRoundOff);
    EXPECT_GT(change.dot(out.normal), 0.0);

    const Vec outside(0.0008, 0.0);
    const fluid::SolidGuardCorrection kept =
        fluid::solid_guard_correction(outside, v, fraction_of(solid, outside), kSolidDx);
    EXPECT_EQ(kept.position, outside);
    EXPECT_EQ(kept.velocity, v);
}

struct ThrownWater {
    double deepest = -1.0; // largest x of a fluid particle with |y| < 0.02 m [m] (face: x = 0)
    double largest_fraction = 0.0; // largest solid volume fraction at a fluid particle
    double momentum_error = 0.0;   // |fluid momentum change + impulse sent to the solid| [N s/m]
    double momentum_scale = 0.0;   // |initial fluid momentum|
    std::int64_t guard_events = 0;
};

// A 3 x 3 blob of water (fluid dx = 4 mm) thrown at 6 m/s at a fixed solid block (solid dx =
// 1 mm, its face at x = 0), no gravity, windows of 5 fluid steps as a coupled run drives them,
// for 6 ms (the blob would cross the 12 mm block in 2 ms).
ThrownWater throw_water(bool guard) {
    const double dx = 0.004;
    fluid::FluidCase scene = base_scene(dx, 20.0, Vec::Zero());
    scene.parameters.domain = core::Box{Vec(-0.2, -0.2), Vec(0.2, 0.2)};
    for (const Vec& x : core::fill_box(Vec(-0.016, -0.006), Vec(-0.004, 0.006), dx)) {
        scene.fluid.position.push_back(x);
        scene.fluid.velocity.push_back(Vec(6.0, 0.0));
    }
    const coupling::InterfaceDescription block =
        band_box(Vec(0.0, -0.03), Vec(0.012, 0.03), kSolidDx);
    FluidCouplingSettings settings;
    settings.solid_guard = guard;
    FluidAdapter adapter(std::move(scene), settings, "");
    adapter.initialize(welcome_for(block));
    EXPECT_EQ(adapter.removed_fluid_particles(), 0);
    const fluid::FluidModel& solver = adapter.solver();
    const auto momentum = [&] {
        Vec p = Vec::Zero();
        for (Index i = 0; i < solver.fluid_count(); ++i) {
            p += solver.masses()[i] * solver.velocities()[i];
        }
        return p;
    };
    ThrownWater result;
    const Vec start = momentum();
    result.momentum_scale = start.norm();
    Vec impulse = Vec::Zero();
    const coupling::InterfaceData at_rest =
        rigid_state(block, Vec::Zero(), Vec::Zero(), Vec::Zero());
    coupling::InterfaceData sent;
    double t = 0.0;
    while (t < 0.006) {
        adapter.read_interface(at_rest, t, 0.0);
        double window_length = 0.0;
        for (int step = 0; step < 5; ++step) {
            const double dt = std::min(adapter.stable_time_step(), 2e-5);
            adapter.advance(t, dt);
            t += dt;
            window_length += dt;
            for (const Vec& x : solver.positions()) {
                // The face x = 0 away from the block's corners (y = +-0.03 m), where c = 1/2
                // bends round; everywhere: the largest solid fraction at a fluid particle.
                if (std::abs(x(1)) < 0.02) {
                    result.deepest = std::max(result.deepest, x(0));
                }
                result.largest_fraction = std::max(
                    result.largest_fraction, fraction_of(block.reference_positions, x).fraction);
            }
        }
        adapter.write_interface(sent);
        impulse += total(sent.forces) * window_length;
    }
    result.momentum_error = (momentum() - start + impulse).norm();
    result.guard_events = solver.solid_guard_events();
    return result;
}

// With the guard no fluid particle gets past the face (x <= 0 to the lattice tolerance of the
// c = 1/2 surface), and the window forces sent to the solid still balance the fluid's momentum
// change to round-off; without it the same blob ends inside the block (the check can fail).
TEST(FsiSolidGuard, WaterThrownAtASolidIsStoppedAtItsFaceAndMomentumBalances) {
    const ThrownWater guarded = throw_water(true);
    const ThrownWater unguarded = throw_water(false);
    std::cout << "guarded: deepest x = " << guarded.deepest << " m, " << guarded.guard_events
              << " events, momentum error " << guarded.momentum_error << " of "
              << guarded.momentum_scale << ", largest solid fraction " << guarded.largest_fraction
              << "; unguarded: deepest x = " << unguarded.deepest << " m, largest solid fraction "
              << unguarded.largest_fraction << "\n";
    const double kFaceTolerance = 0.1 * kSolidDx; // lattice sum of c vs its integral at the face
    EXPECT_LT(guarded.deepest, kFaceTolerance);
    EXPECT_LT(guarded.largest_fraction, 0.5);
    EXPECT_GT(guarded.guard_events, 0);
    const double kRoundOff = 1e-12; // relative: sums of a few thousand pair terms
    EXPECT_LT(guarded.momentum_error, kRoundOff * guarded.momentum_scale);
    EXPECT_GT(unguarded.deepest, 0.25 * kSolidDx); // the check can fail
    EXPECT_GT(unguarded.largest_fraction, 0.9);
    EXPECT_EQ(unguarded.guard_events, 0);
}

} // namespace
} // namespace fsi::adapters::testing
