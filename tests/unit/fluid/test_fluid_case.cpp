// Scene building from a case file (fluid_solver/include/fsi/fluid/fluid_case.hpp): internal rigid
// walls ([[fluid.wall]]) and their checks against the tank and the water blocks.
#include "fsi/core/error.hpp"
#include "fsi/fluid/fluid_case.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <regex>
#include <string>

namespace fsi::fluid {
namespace {

using core::kDim;
using core::kVertical;
using core::Vec;

// The cases below are written in the plane, [x, z] with z up. In 3D every box of them spans
// the tank's width across, y from 0 to 0.2 m: lower = [x, z] becomes [x, 0.0, z], upper =
// [x, z] becomes [x, 0.2, z].
std::string in_this_dimension(const std::string& text) {
    if constexpr (kDim == 2) {
        return text;
    }
    const std::regex lower(R"(lower = \[([^,\]]+), ([^\]]+)\])");
    const std::regex upper(R"(upper = \[([^,\]]+), ([^\]]+)\])");
    return std::regex_replace(std::regex_replace(text, lower, "lower = [$1, 0.0, $2]"), upper,
                              "upper = [$1, 0.2, $2]");
}

// Lattice points of a box across (1 in 2D, 0.2 m / dx = 20 in 3D).
constexpr std::size_t kAcross = kDim == 2 ? 1 : 20;

// A 0.2 x 0.2 m tank (0.2 m across in 3D), dx = 0.01 m, with water on the left and room for a
// wall on the right.
std::string tank_case(const std::string& extra) {
    return in_this_dimension(R"(
[case]
name = "scene"
kind = "fluid"
t_end = 0.1
output_interval = 0.01
probe_interval = 0.01
[fluid]
dx = 0.01
sound_speed = 20.0
[fluid.tank]
lower = [0.0, 0.0]
upper = [0.2, 0.2]
wall_layers = 4
[[fluid.block]]
lower = [0.0, 0.0]
upper = [0.08, 0.1]
)" + extra);
}

FluidCase build(const std::string& text) {
    const core::CaseConfig config = core::CaseConfig::parse(text, "scene.toml");
    FluidCase scene = build_fluid_case(config);
    config.check_all_keys_used();
    return scene;
}

std::string error_of(const std::string& text) {
    try {
        build(text);
    } catch (const core::ConfigError& e) {
        return e.what();
    }
    return "";
}

// tank_case("") with `keys` added after the line `anchor`.
std::string with_keys_after(const std::string& anchor, const std::string& keys) {
    std::string text = tank_case("");
    text.replace(text.find(anchor), anchor.size(), anchor + keys);
    return text;
}

std::string with_tank_keys(const std::string& keys) {
    return with_keys_after("wall_layers = 4\n", keys);
}

std::string with_fluid_keys(const std::string& keys) {
    return with_keys_after("sound_speed = 20.0\n", keys);
}

TEST(FluidCase, OpenTopDomainReachesTheHeadroomAboveTheTank) {
    // Default: one tank height (0.2 m) above the top; wall 4 dx + dx margin = 0.05 m.
    const FluidCase plain = build(tank_case(""));
    EXPECT_NEAR(plain.parameters.domain.upper(kVertical), 0.2 + 0.05 + 0.2, 1e-12);
    const FluidCase tall = build(with_tank_keys("headroom = 1.5\n"));
    EXPECT_NEAR(tall.parameters.domain.upper(kVertical), 0.2 + 0.05 + 1.5, 1e-12);
    EXPECT_EQ(tall.parameters.domain.lower(kVertical), plain.parameters.domain.lower(kVertical));
    for (int d = 0; d < kVertical; ++d) { // no headroom sideways
        EXPECT_NEAR(tall.parameters.domain.upper(d), 0.2 + 0.05, 1e-12);
    }
}

TEST(FluidCase, HeadroomOfAClosedTankIsRefusedNamingTheKey) {
    const std::string message = error_of(with_tank_keys("closed_top = true\nheadroom = 1.0\n"));
    EXPECT_NE(message.find("headroom"), std::string::npos) << message;
    EXPECT_NE(message.find("closed tank"), std::string::npos) << message;
    const std::string negative = error_of(with_tank_keys("headroom = -1.0\n"));
    EXPECT_NE(negative.find("headroom"), std::string::npos) << negative;
}

TEST(FluidCase, InternalWallAddsItsGhostsInsideTheTankOnly) {
    const FluidCase plain = build(tank_case(""));
    // A wall 4 dx thick from the floor to above the tank top: the part above the open top
    // (z > 0.2) and below the floor is dropped, the rest is 4 x 15 lattice points (x 20 across
    // in 3D).
    const FluidCase walled = build(tank_case(R"(
[[fluid.wall]]
lower = [0.1, -0.05]
upper = [0.14, 0.15]
)"));
    ASSERT_EQ(walled.internal_walls.size(), 1u);
    EXPECT_EQ(walled.walls.position.size(), plain.walls.position.size() + 4u * 15u * kAcross);
    EXPECT_EQ(walled.walls.no_slip.size(), walled.walls.position.size());
    EXPECT_EQ(walled.fluid.position.size(), plain.fluid.position.size());
    for (std::size_t k = plain.walls.position.size(); k < walled.walls.position.size(); ++k) {
        const Vec& x = walled.walls.position[k];
        EXPECT_GT(x(0), 0.1);
        EXPECT_LT(x(0), 0.14);
        EXPECT_GT(x(kVertical), 0.0);
        EXPECT_LT(x(kVertical), 0.15);
    }
}

TEST(FluidCase, WallSlipConditionIsPerWall) {
    const FluidCase scene = build(tank_case(R"(
[[fluid.wall]]
lower = [0.1, 0.0]
upper = [0.14, 0.05]
slip = "no"
)"));
    ASSERT_GT(scene.walls.no_slip.size(), 0u);
    EXPECT_EQ(scene.walls.no_slip.back(), 1);
    EXPECT_EQ(scene.walls.no_slip.front(), 0); // the tank's own walls stay free-slip
}

TEST(FluidCase, WaterBlockOverlappingAWallIsRefusedNamingTheBlock) {
    const std::string message = error_of(tank_case(R"(
[[fluid.wall]]
lower = [0.05, 0.0]
upper = [0.09, 0.05]
)"));
    EXPECT_NE(message.find("scene.toml"), std::string::npos) << message;
    EXPECT_NE(message.find("block"), std::string::npos) << message;
    EXPECT_NE(message.find("overlaps the rigid wall fluid.wall[0]"), std::string::npos) << message;
}

TEST(FluidCase, WallThinnerThanDxIsRefusedNamingTheKey) {
    const std::string message = error_of(tank_case(R"(
[[fluid.wall]]
lower = [0.1, 0.0]
upper = [0.105, 0.05]
)"));
    EXPECT_NE(message.find("wall"), std::string::npos) << message;
    EXPECT_NE(message.find("upper"), std::string::npos) << message;
    EXPECT_NE(message.find("thinner than fluid.dx"), std::string::npos) << message;
}

TEST(FluidCase, WallOutsideTheTankIsRefused) {
    const std::string message = error_of(tank_case(R"(
[[fluid.wall]]
lower = [0.3, 0.0]
upper = [0.35, 0.05]
)"));
    EXPECT_NE(message.find("outside the tank"), std::string::npos) << message;
}

TEST(FluidCase, OverlappingWallsAreRefused) {
    const std::string message = error_of(tank_case(R"(
[[fluid.wall]]
lower = [0.1, 0.0]
upper = [0.14, 0.05]
[[fluid.wall]]
lower = [0.12, 0.04]
upper = [0.16, 0.08]
)"));
    EXPECT_NE(message.find("overlaps fluid.wall[0]"), std::string::npos) << message;
}

TEST(FluidCase, WallsThatOnlyTouchAreAccepted) {
    const FluidCase scene = build(tank_case(R"(
[[fluid.wall]]
lower = [0.1, 0.0]
upper = [0.14, 0.05]
[[fluid.wall]]
lower = [0.1, 0.05]
upper = [0.14, 0.1]
)"));
    EXPECT_EQ(scene.internal_walls.size(), 2u);
}

// [fluid.column]: the water block in the tank's corner, 4 a x 1.5 (2 a) (x depth across in
// 3D); `depth` is a 3D key, refused in 2D.
TEST(FluidCase, ColumnFillsTheCornerOfItsTankAcrossTheDepth) {
    const std::string head = R"(
[case]
name = "column"
kind = "fluid"
t_end = 0.1
output_interval = 0.01
probe_interval = 0.01
[fluid]
dx = 0.01
sound_speed = 20.0
[fluid.tank]
wall_layers = 4
[fluid.column]
width = 0.05
)";
    const std::string depth = "depth = 0.04\n";
    if constexpr (kDim == 2) {
        EXPECT_NE(error_of(head + depth).find("depth"), std::string::npos);
    }
    const FluidCase scene = build(kDim == 2 ? head : head + depth);
    EXPECT_NEAR(scene.tank_inner.upper(0), 0.2, 1e-12);
    EXPECT_NEAR(scene.tank_inner.upper(kVertical), 0.15, 1e-12);
    if constexpr (kDim == 3) {
        EXPECT_NEAR(scene.tank_inner.upper(1), 0.04, 1e-12);
    }
    EXPECT_EQ(scene.fluid.position.size(), 5u * 10u * (kDim == 2 ? 1u : 4u));
    for (const Vec& x : scene.fluid.position) {
        EXPECT_LT(x(0), 0.05);
        EXPECT_LT(x(kVertical), 0.1);
    }
    EXPECT_NEAR(scene.fluid_height, 0.1, 1e-12);
}

// fluid.tension: the three treatments, the floor only with "pressure_floor", and the boolean it
// replaced refused with the key to use.
TEST(FluidCase, TensionTreatmentIsReadWithItsFloor) {
    EXPECT_EQ(build(tank_case("")).parameters.tension, Tension::none);
    EXPECT_EQ(build(with_fluid_keys("tension = \"reset_density\"\n")).parameters.tension,
              Tension::reset_density);
    const FluidCase floor = build(with_fluid_keys("tension = \"pressure_floor\"\n"));
    EXPECT_EQ(floor.parameters.tension, Tension::pressure_floor);
    EXPECT_EQ(floor.parameters.pressure_floor, 0.0);
    const FluidCase deeper =
        build(with_fluid_keys("tension = \"pressure_floor\"\npressure_floor = -2000.0\n"));
    EXPECT_EQ(deeper.parameters.pressure_floor, -2000.0);
    const FluidCase surface = build(with_fluid_keys("tension = \"free_surface\"\n"));
    EXPECT_EQ(surface.parameters.tension, Tension::free_surface);
    EXPECT_EQ(surface.parameters.free_surface_fill, 0.85);
    EXPECT_EQ(surface.parameters.pressure_floor, -std::numeric_limits<double>::max()); // none
    const FluidCase floored = build(with_fluid_keys(
        "tension = \"free_surface\"\nfree_surface_fill = 0.9\npressure_floor = 0.0\n"));
    EXPECT_EQ(floored.parameters.free_surface_fill, 0.9);
    EXPECT_EQ(floored.parameters.pressure_floor, 0.0);
}

TEST(FluidCase, BadTensionKeysAreRefusedNamingTheKey) {
    const std::string old = error_of(with_fluid_keys("clamp_negative_pressure = true\n"));
    EXPECT_NE(old.find("clamp_negative_pressure"), std::string::npos) << old;
    EXPECT_NE(old.find("tension = \"reset_density\""), std::string::npos) << old;
    const std::string positive =
        error_of(with_fluid_keys("tension = \"pressure_floor\"\npressure_floor = 10.0\n"));
    EXPECT_NE(positive.find("pressure_floor"), std::string::npos) << positive;
    const std::string unused = error_of(with_fluid_keys("pressure_floor = -10.0\n"));
    EXPECT_NE(unused.find("pressure_floor"), std::string::npos) << unused;
    const std::string fill = error_of(with_fluid_keys("free_surface_fill = 0.9\n"));
    EXPECT_NE(fill.find("free_surface_fill"), std::string::npos) << fill;
    const std::string unknown = error_of(with_fluid_keys("tension = \"clamp\"\n"));
    EXPECT_NE(unknown.find("tension"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("pressure_floor"), std::string::npos) << unknown; // lists the choices
}

TEST(FluidCase, ShiftingIsReadWithItsCoefficientAndFill) {
    EXPECT_EQ(build(tank_case("")).parameters.shifting, Shifting::none);
    const FluidCase on = build(with_fluid_keys("shifting = \"fickian\"\n"));
    EXPECT_EQ(on.parameters.shifting, Shifting::fickian);
    EXPECT_EQ(on.parameters.shifting_coefficient, 2.0);
    EXPECT_EQ(on.parameters.shifting_fill, 1.02);
    const FluidCase set = build(with_fluid_keys(
        "shifting = \"fickian\"\nshifting_coefficient = 1.5\nshifting_fill = 0.98\n"));
    EXPECT_EQ(set.parameters.shifting_coefficient, 1.5);
    EXPECT_EQ(set.parameters.shifting_fill, 0.98);
}

TEST(FluidCase, BadShiftingKeysAreRefusedNamingTheKey) {
    const std::string unknown = error_of(with_fluid_keys("shifting = \"lind\"\n"));
    EXPECT_NE(unknown.find("shifting"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("fickian"), std::string::npos) << unknown; // lists the choices
    const std::string unused = error_of(with_fluid_keys("shifting_coefficient = 2.0\n"));
    EXPECT_NE(unused.find("shifting_coefficient"), std::string::npos) << unused;
    const std::string unused_fill = error_of(with_fluid_keys("shifting_fill = 1.0\n"));
    EXPECT_NE(unused_fill.find("shifting_fill"), std::string::npos) << unused_fill;
    const std::string negative = error_of(
        with_fluid_keys("shifting = \"fickian\"\nshifting_coefficient = -1.0\n"));
    EXPECT_NE(negative.find("shifting_coefficient"), std::string::npos) << negative;
}

} // namespace
} // namespace fsi::fluid
