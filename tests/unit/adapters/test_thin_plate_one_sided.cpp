// Plates thinner than the fluid support (DESIGN.md §4 "Thin structures", docs/fsi.md §1) with
// one-sided ghost pressures ([fluid.coupling] one_sided = true): a fixed plate two fluid
// spacings thick, so that the water on its two faces (3 dx apart) is inside one support
// (3.6 dx), carries the hydrostatic load rho g H^2 / 2 with water on one side and no net load
// with equal water on both sides; no fluid pair acts across it; and the fluid-ghost pair
// forces stay exactly antisymmetric (the reactions balance the fluid's pair forces); with H
// on one side and H/2 on the other it carries the difference of the two hydrostatic loads.
#include "fsi_test_scenes.hpp"

#include "fsi/core/config.hpp"
#include "fsi/core/error.hpp"
#include "fsi/core/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace fsi::adapters::testing {
namespace {

constexpr double kDx = 0.01;
constexpr double kDepth = 0.1;       // H [m]
constexpr double kPlateLeft = 0.15;  // left face of the plate [m]
constexpr double kPlateRight = 0.17; // right face: 2 dx thick, the water 3 dx < 3.6 dx apart
constexpr double kTankLength = 0.40; // right water 0.23 m wide, left 0.15 m: no mirror symmetry
constexpr double kGravity = 9.81;

struct PlateRun {
    double mean_load = 0.0;         // time-averaged horizontal force on the plate [N/m]
    Index cross_pairs = 0;          // left-right fluid pairs with a nonzero weight, final list
    Index cross_within = 0;         // left-right fluid pairs closer than the support, final state
    Index blocked_pairs = 0;        // pairs the solver blocked at the last search
    double momentum_residual = 0.0; // |sum of fluid pair forces + sum of ghost reactions|
    double momentum_scale = 0.0;    // sum of |pair force| magnitudes on the fluid
    bool side_changed = false;
};

// Water depths on the two sides (0: dry).
PlateRun run_plate(double depth_left, double depth_right) {
    fluid::FluidCase scene = plate_tank_scene(kDx, kTankLength, kGravity);
    if (depth_left > 0.0) {
        add_water(scene, Vec(0.0, 0.0), Vec(kPlateLeft, depth_left), depth_left);
    }
    if (depth_right > 0.0) {
        add_water(scene, Vec(kPlateRight, 0.0), Vec(kTankLength, depth_right), depth_right);
    }
    const Index left_count =
        static_cast<Index>(std::lround(kPlateLeft / kDx) * std::lround(depth_left / kDx));
    const coupling::InterfaceDescription plate =
        band_box(Vec(kPlateLeft, -4 * kDx), Vec(kPlateRight, 0.15), kDx); // root in the floor
    FluidCouplingSettings settings;
    settings.no_slip = false;
    settings.one_sided = true;
    FluidAdapter adapter(std::move(scene), settings, "");
    adapter.initialize(welcome_for(plate));
    PlateRun run;
    const StillPlateLoad load =
        run_still_plate(adapter, plate, left_count, kPlateLeft, kPlateRight);
    run.mean_load = load.mean_load;
    run.side_changed = load.side_changed;

    // Final neighbour lists of the last rate evaluation (the corrector of the last step) and
    // the momentum balance of the same evaluation (dv/dt and the reactions are both from it).
    const fluid::FluidModel& solver = adapter.solver();
    const core::NeighbourList& list = solver.neighbour_list();
    const auto weights = solver.pair_weights();
    const auto origin = solver.point_origin();
    const Index nf = solver.fluid_count();
    const auto ids = solver.fluid_ids(); // the initial order: left of the plate first
    for (Index i = 0; i < nf; ++i) {
        if (ids[i] >= left_count) {
            continue;
        }
        for (Index q = list.offsets[i]; q < list.offsets[i + 1]; ++q) {
            const Index j = origin[list.indices[q]];
            if (j < nf && ids[j] >= left_count && weights[q] > 0.0) {
                ++run.cross_pairs;
            }
        }
        for (Index j = 0; j < nf; ++j) {
            if (ids[j] < left_count) {
                continue;
            }
            const double r = (solver.positions()[i] - solver.positions()[j]).norm();
            run.cross_within += r < solver.parameters().support_radius() ? 1 : 0;
        }
    }
    run.blocked_pairs = solver.blocked_pair_count();
    Vec balance = Vec::Zero();
    for (Index i = 0; i < nf; ++i) {
        const Vec pair_forces =
            solver.masses()[i] * (solver.accelerations()[i] - solver.parameters().gravity);
        balance += pair_forces;
        run.momentum_scale += pair_forces.norm();
    }
    for (const Vec& reaction : solver.ghost_reactions()) {
        balance += reaction;
    }
    run.momentum_residual = balance.norm();
    return run;
}

// Still water of depth H on the left only: the plate carries rho g H^2 / 2 (pushing +x).
TEST(FsiThinPlateOneSided, OneSidedWaterGivesHydrostaticLoad) {
    const PlateRun run = run_plate(kDepth, 0.0);
    const double expected = 0.5 * 1000.0 * kGravity * kDepth * kDepth;
    const double kLoadTolerance = 0.02; // brief: within 2 % of rho g H^2 / 2
    std::cout << "2 dx plate, one-sided load " << run.mean_load
              << " N/m, rho g H^2/2 = " << expected << "\n";
    EXPECT_NEAR(run.mean_load, expected, kLoadTolerance * expected);
    EXPECT_FALSE(run.side_changed);
}

// Equal water on both sides: no net load (relative to the one-sided load), the two water
// bodies are within one support of each other but no pair between them is active, and the
// fluid-ghost forces balance their reactions.
TEST(FsiThinPlateOneSided, EqualWaterOnBothSidesGivesNoNetLoadAndNoCrossPairs) {
    const PlateRun run = run_plate(kDepth, kDepth);
    const double one_sided = 0.5 * 1000.0 * kGravity * kDepth * kDepth;
    const double kNetTolerance = 0.02;       // brief: within 2 % of the one-sided load
    const double kMomentumTolerance = 1e-12; // round-off of sums of O(10^3) pair forces
    std::cout << "2 dx plate, two-sided net load " << run.mean_load << " N/m, " << run.cross_within
              << " left-right pairs within the support, " << run.blocked_pairs << " blocked\n";
    EXPECT_NEAR(run.mean_load, 0.0, kNetTolerance * one_sided);
    EXPECT_FALSE(run.side_changed);
    EXPECT_GT(run.cross_within, 0); // the plate is thinner than the support
    EXPECT_EQ(run.cross_pairs, 0);
    EXPECT_LE(run.momentum_residual, kMomentumTolerance * run.momentum_scale);
}

// Unequal water (H on the left, H/2 on the right): the net load rho g (H^2 - (H/2)^2) / 2.
// A two-sided Shepard average would hand both faces near the mean pressure and lose most of
// it; this is the case that needs the one-sided pressures.
TEST(FsiThinPlateOneSided, UnequalWaterGivesDifferenceOfHydrostaticLoads) {
    const PlateRun run = run_plate(kDepth, 0.5 * kDepth);
    const double one_sided = 0.5 * 1000.0 * kGravity * kDepth * kDepth;
    const double expected = 0.75 * one_sided;
    const double kLoadTolerance = 0.02; // as above: 2 % of the one-sided load
    std::cout << "2 dx plate, H | H/2 net load " << run.mean_load << " N/m, expected " << expected
              << "\n";
    EXPECT_NEAR(run.mean_load, expected, kLoadTolerance * one_sided);
    EXPECT_FALSE(run.side_changed);
    EXPECT_EQ(run.cross_pairs, 0);
}

// The case key: off by default, on with one_sided = true, a non-boolean value is refused.
TEST(FsiThinPlateOneSided, CaseKeyOneSidedIsReadFromFluidCoupling) {
    const auto settings_of = [](const char* text) {
        const core::CaseConfig config = core::CaseConfig::parse(text, "case.toml");
        return read_fluid_coupling_settings(config.root().table("fluid"));
    };
    EXPECT_FALSE(settings_of("[fluid]\n").one_sided);
    EXPECT_TRUE(settings_of("[fluid.coupling]\none_sided = true\n").one_sided);
    EXPECT_THROW(settings_of("[fluid.coupling]\none_sided = \"yes\"\n"), core::ConfigError);
}

} // namespace
} // namespace fsi::adapters::testing
