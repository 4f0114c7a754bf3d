// Thin structures (DESIGN.md §4 "Thin structures"): a fixed plate three particles thick in
// still water carries the hydrostatic load rho g H^2 / 2 with water on one side and no net load
// with equal water on both sides, and the water on its two sides never interacts across it.
#include "fsi_test_scenes.hpp"

#include "fsi/core/geometry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

namespace fsi::adapters::testing {
namespace {

constexpr double kDx = 0.01;
constexpr double kDepth = 0.1;       // H [m]
constexpr double kPlateLeft = 0.15;  // left face of the plate [m]
constexpr double kPlateRight = 0.18; // right face: 3 dx thick, thinner than 1.2 supports
constexpr double kTankLength = 0.40; // right water 0.22 m wide, left 0.15 m: no mirror symmetry
constexpr double kGravity = 9.81;

struct PlateRun {
    double mean_load = 0.0; // time-averaged horizontal force on the plate [N/m]
    double min_cross_distance = std::numeric_limits<double>::infinity(); // left-right water [m]
    double support = 0.0;
    bool side_changed = false;
};

PlateRun run_plate(bool water_left, bool water_right) {
    fluid::FluidCase scene = plate_tank_scene(kDx, kTankLength, kGravity);
    if (water_left) {
        add_water(scene, Vec(0.0, 0.0), Vec(kPlateLeft, kDepth), kDepth);
    }
    if (water_right) {
        add_water(scene, Vec(kPlateRight, 0.0), Vec(kTankLength, kDepth), kDepth);
    }
    const Index left_count =
        water_left ? static_cast<Index>(std::lround(kPlateLeft / kDx) * std::lround(kDepth / kDx))
                   : 0;
    const coupling::InterfaceDescription plate =
        band_box(Vec(kPlateLeft, -4 * kDx), Vec(kPlateRight, 0.15), kDx); // root in the floor
    FluidCouplingSettings settings;
    settings.no_slip = false;
    FluidAdapter adapter(std::move(scene), settings, "");
    adapter.initialize(welcome_for(plate));
    PlateRun run;
    run.support = adapter.solver().parameters().support_radius();
    const StillPlateLoad load =
        run_still_plate(adapter, plate, left_count, kPlateLeft, kPlateRight);
    run.mean_load = load.mean_load;
    run.side_changed = load.side_changed;
    const fluid::FluidModel& solver = adapter.solver();
    const auto ids = solver.fluid_ids(); // the initial order: left of the plate first
    for (Index i = 0; i < solver.fluid_count(); ++i) {
        for (Index j = 0; j < solver.fluid_count(); ++j) {
            if (ids[i] >= left_count || ids[j] < left_count) {
                continue;
            }
            run.min_cross_distance = std::min(
                run.min_cross_distance, (solver.positions()[i] - solver.positions()[j]).norm());
        }
    }
    return run;
}

// Still water of depth H on the left only: the plate carries rho g H^2 / 2 (pushing +x).
TEST(FsiThinPlate, OneSidedWaterGivesHydrostaticLoad) {
    const PlateRun run = run_plate(true, false);
    const double expected = 0.5 * 1000.0 * kGravity * kDepth * kDepth;
    const double kLoadTolerance = 0.02; // brief: within 2 % of rho g H^2 / 2
    std::cout << "one-sided load " << run.mean_load << " N/m, rho g H^2/2 = " << expected << "\n";
    EXPECT_NEAR(run.mean_load, expected, kLoadTolerance * expected);
    EXPECT_FALSE(run.side_changed);
}

// Equal water on both sides: no net load (relative to the one-sided load), and the two water
// bodies stay further apart than the kernel support, so no fluid pair acts across the plate.
TEST(FsiThinPlate, EqualWaterOnBothSidesGivesNoNetLoad) {
    const PlateRun run = run_plate(true, true);
    const double one_sided = 0.5 * 1000.0 * kGravity * kDepth * kDepth;
    const double kNetTolerance = 0.02; // brief: within 2 % of the one-sided load
    std::cout << "two-sided net load " << run.mean_load << " N/m\n";
    EXPECT_NEAR(run.mean_load, 0.0, kNetTolerance * one_sided);
    EXPECT_FALSE(run.side_changed);
    EXPECT_GT(run.min_cross_distance, run.support);
}

} // namespace
} // namespace fsi::adapters::testing
