#include "fsi/fluid/fluid_case.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/geometry.hpp"
#include "fsi/core/output.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

namespace fsi::fluid {

namespace {

std::string str(double value) {
    std::ostringstream s;
    s.precision(6);
    s << value;
    return s.str();
}

ProbeSpec read_probe(const core::ConfigTable& table) {
    ProbeSpec probe;
    probe.name = table.string("name");
    const std::string type = table.choice(
        "type", {"wave_gauge", "pressure", "surge_front", "column_height", "kinetic_energy"});
    probe.tank_frame = table.choice_or("frame", "tank", {"tank", "fixed"}) == "tank";
    if (type == "wave_gauge" || type == "column_height") {
        probe.type = type == "wave_gauge" ? ProbeType::wave_gauge : ProbeType::column_height;
        probe.x = table.number("x", core::any_number("m"));
    } else if (type == "pressure") {
        probe.type = ProbeType::pressure;
        probe.position = table.vector("position");
    } else if (type == "surge_front") {
        probe.type = ProbeType::surge_front;
    } else {
        probe.type = ProbeType::kinetic_energy;
    }
    return probe;
}

std::string vec_str(const Vec& v) {
    std::string s = "[";
    for (int d = 0; d < core::kDim; ++d) {
        s += (d ? ", " : "") + str(v(d));
    }
    return s + "]";
}

// The point at `along_x` along x, `height` up and (3D) `across` along y.
Vec tank_point(double along_x, double across, double height) {
    Vec x = Vec::Constant(across);
    x(0) = along_x;
    x(core::kVertical) = height;
    return x;
}

bool inside(const Box& box, const Vec& x) {
    return (x.array() > box.lower.array()).all() && (x.array() < box.upper.array()).all();
}

// Open boxes share a region of positive area.
bool overlap(const Box& a, const Box& b) {
    constexpr double kTouch = 1e-12; // [m] boxes that only touch do not overlap
    return (a.lower.array() < b.upper.array() - kTouch).all() &&
           (b.lower.array() < a.upper.array() - kTouch).all();
}

struct InternalWall {
    Box box;
    bool no_slip = false;
};

InternalWall read_internal_wall(const core::ConfigTable& wall, const Box& tank, double dx,
                                double support) {
    InternalWall result;
    result.box.lower = wall.vector("lower");
    result.box.upper = wall.vector("upper");
    result.no_slip = wall.choice_or("slip", "free", {"free", "no"}) == "no";
    const Box& b = result.box;
    for (int d = 0; d < core::kDim; ++d) {
        if (b.upper(d) - b.lower(d) < dx * (1.0 - 1e-9)) {
            wall.fail("upper", "the wall " + vec_str(b.lower) + " - " + vec_str(b.upper) +
                                   " is thinner than fluid.dx = " + str(dx) + " m in direction " +
                                   std::to_string(d) + " (upper must exceed lower by at least dx)");
        }
    }
    if (!overlap(b, tank)) {
        wall.fail("lower", "the wall " + vec_str(b.lower) + " - " + vec_str(b.upper) +
                               " lies outside the tank " + vec_str(tank.lower) + " - " +
                               vec_str(tank.upper));
    }
    // A wall thinner than the kernel support lets water on its two faces see each other
    // through it (measured inside the tank: a wall may reach into the tank's own walls).
    const Vec size = (b.upper.cwiseMin(tank.upper) - b.lower.cwiseMax(tank.lower)).eval();
    if (size.minCoeff() < support - 0.5 * dx) {
        core::log_warning("fluid", wall.path() + ": the wall is " + str(size.minCoeff()) +
                                       " m thick inside the tank, less than the kernel support " +
                                       str(support) +
                                       " m: water on its two faces would interact through it");
    }
    return result;
}

// A key that belongs to one tension treatment only, given with another: refused by name.
void refuse_unless(const core::ConfigTable& fluid, std::string_view key, bool applies,
                   std::string_view owner, const std::string& tension) {
    if (!applies && fluid.has(key)) {
        fluid.fail(key, "is read only with tension = \"" + std::string(owner) + "\" (here \"" +
                            tension + "\")");
    }
}

// fluid.shifting ("none" | "fickian", docs/fluid.md "Particle shifting"), with
// fluid.shifting_coefficient (A, default 2) and fluid.shifting_fill (default 1.02), read only
// with "fickian".
void read_shifting(const core::ConfigTable& fluid, FluidParameters& p) {
    const std::string shifting = fluid.choice_or("shifting", "none", {"none", "fickian"});
    p.shifting = shifting == "fickian" ? Shifting::fickian : Shifting::none;
    if (fluid.has("shifting_coefficient") && p.shifting == Shifting::none) {
        fluid.fail("shifting_coefficient", "is read only with shifting = \"fickian\"");
    }
    if (fluid.has("shifting_fill") && p.shifting == Shifting::none) {
        fluid.fail("shifting_fill", "is read only with shifting = \"fickian\"");
    }
    if (p.shifting == Shifting::fickian) {
        p.shifting_coefficient =
            fluid.number_or("shifting_coefficient", 2.0, core::in_range(0.0, 10.0));
        p.shifting_fill = fluid.number_or("shifting_fill", 1.02, core::in_range(0.0, 2.0));
    }
}

// fluid.tension ("none" | "reset_density" | "pressure_floor" | "free_surface"), with
// fluid.pressure_floor [Pa] <= 0 for "pressure_floor" (default 0) and "free_surface" (default
// none: tension inside the water), and fluid.free_surface_fill
// (default 0.85) for "free_surface". The boolean clamp_negative_pressure it replaces is
// refused with the key to use instead.
void read_tension(const core::ConfigTable& fluid, FluidParameters& p) {
    if (fluid.has("clamp_negative_pressure")) {
        fluid.fail("clamp_negative_pressure",
                   "was replaced by fluid.tension: clamp_negative_pressure = true is "
                   "tension = \"reset_density\", false is tension = \"none\"; the pressure "
                   "bounded in the equation of state only is tension = \"pressure_floor\" "
                   "(docs/fluid.md)");
    }
    const std::string tension = fluid.choice_or(
        "tension", "none", {"none", "reset_density", "pressure_floor", "free_surface"});
    p.tension = tension == "reset_density"    ? Tension::reset_density
                : tension == "pressure_floor" ? Tension::pressure_floor
                : tension == "free_surface"   ? Tension::free_surface
                                              : Tension::none;
    refuse_unless(fluid, "pressure_floor",
                  p.tension == Tension::pressure_floor || p.tension == Tension::free_surface,
                  "pressure_floor\" or \"free_surface", tension);
    refuse_unless(fluid, "free_surface_fill", p.tension == Tension::free_surface, "free_surface",
                  tension);
    if (p.tension == Tension::pressure_floor) {
        p.pressure_floor = fluid.number_or(
            "pressure_floor", 0.0, core::in_range(-std::numeric_limits<double>::max(), 0.0, "Pa"));
    }
    if (p.tension == Tension::free_surface) {
        p.free_surface_fill = fluid.number_or("free_surface_fill", 0.85, core::in_range(0.0, 1.0));
        // Inside the water: tension as the EOS gives it unless a floor is asked for.
        p.pressure_floor =
            fluid.number_or("pressure_floor", -std::numeric_limits<double>::max(),
                            core::in_range(-std::numeric_limits<double>::max(), 0.0, "Pa"));
    }
}

// [fluid]'s parameters other than the geometry, the water and the viscosity; returns whether
// the water starts hydrostatic (initial_pressure).
bool read_parameters(const core::ConfigTable& fluid, FluidCase& scene) {
    FluidParameters& p = scene.parameters;
    p.dx = fluid.number("dx", core::positive("m"));
    p.rest_density = fluid.number_or("density", 1000.0, core::positive("kg/m^3"));
    p.gamma = fluid.number_or("gamma", 7.0, core::in_range(1.0, 20.0));
    p.artificial_viscosity = fluid.number_or("artificial_viscosity", 0.0, core::in_range(0, 10));
    p.density_filter_interval =
        static_cast<int>(fluid.integer_or("density_filter_interval", 20, 0, 1000000));
    const std::string density_filter =
        fluid.choice_or("density_filter", "shepard", {"shepard", "mls", "hydrostatic"});
    p.density_filter = density_filter == "mls"           ? DensityFilter::mls
                       : density_filter == "hydrostatic" ? DensityFilter::hydrostatic
                                                         : DensityFilter::shepard;
    p.cfl = fluid.number_or("cfl", 0.25, core::in_range(1e-6, 1.0));
    p.viscous_number = fluid.number_or("viscous_number", 0.125, core::in_range(1e-6, 1.0));
    p.force_number = fluid.number_or("force_number", 0.25, core::in_range(1e-6, 1.0));
    Vec down = Vec::Zero();
    down(core::kVertical) = -9.81;
    p.gravity = fluid.vector_or("gravity", down);
    p.h_over_dx = fluid.number_or("h_over_dx", 1.2, core::in_range(0.5, 3.0));
    p.support_over_h = fluid.number_or("support_over_h", 3.0, core::in_range(1.5, 5.0));
    p.min_neighbours =
        static_cast<int>(fluid.integer_or("shape_tensor_min_neighbours", 5, 0, 1000));
    p.rcond_min = fluid.number_or("shape_tensor_rcond_min", 0.05, core::in_range(0.0, 1.0));
    p.min_density_ratio = fluid.number_or("min_density_ratio", 0.5, core::in_range(0.0, 1.0));
    p.max_density_ratio = fluid.number_or("max_density_ratio", 1.5, core::in_range(1.0, 100.0));
    p.ghost_shape =
        fluid.choice_or("ghost_shape_tensor", "lattice", {"lattice", "own_kind"}) == "lattice"
            ? GhostShape::lattice
            : GhostShape::own_kind;
    p.viscous_operator = fluid.choice_or("viscous_operator", "laplacian",
                                         {"laplacian", "stress_divergence"}) == "laplacian"
                             ? ViscousOperator::laplacian
                             : ViscousOperator::stress_divergence;
    p.pressure_gradient = fluid.choice_or("pressure_gradient", "ulph", {"ulph", "sph"}) == "ulph"
                              ? PressureGradient::ulph
                              : PressureGradient::sph;
    p.integrator = fluid.choice_or("integrator", "predictor_corrector",
                                   {"predictor_corrector", "verlet"}) == "verlet"
                       ? TimeIntegrator::velocity_verlet
                       : TimeIntegrator::predictor_corrector;
    p.artificial_stress = fluid.number_or("artificial_stress", 0.0, core::in_range(0.0, 1.0));
    p.artificial_stress_exponent =
        static_cast<int>(fluid.integer_or("artificial_stress_exponent", 4, 1, 8));
    read_tension(fluid, p);
    read_shifting(fluid, p);
    p.clamp_negative_wall_pressure = fluid.boolean_or("clamp_negative_wall_pressure", true);
    scene.fixed_time_step = fluid.number_or("time_step", 0.0, core::non_negative("s"));
    return fluid.choice_or("initial_pressure", "hydrostatic", {"hydrostatic", "zero"}) ==
           "hydrostatic";
}

// What the later steps need of the tank.
struct TankLayout {
    int layers = 4;
    bool closed_top = false;
    Vec column_upper = Vec::Zero(); // [fluid.column]: the column's upper corner
};

// Tank: given directly, or derived from a [fluid.column] (dam break of width a); its walls.
TankLayout read_tank(const core::ConfigTable& fluid, const core::ConfigTable& tank,
                     const std::optional<core::ConfigTable>& column, FluidCase& scene) {
    FluidParameters& p = scene.parameters;
    TankLayout layout;
    Vec& column_upper = layout.column_upper;
    if (column) {
        const double a = column->number("width", core::positive("m"));
        const double height = column->number_or("height", 2.0 * a, core::positive("m"));
        const double length = column->number_or("tank_length", 4.0 * a, core::positive("m"));
        const double tank_height =
            column->number_or("tank_height", 1.5 * height, core::positive("m"));
        if (length < a) {
            column->fail("tank_length", "the tank (" + str(length) +
                                            " m) must be at least as long as the column (" +
                                            str(a) + " m)");
        }
        if (tank_height < height) {
            column->fail("tank_height", "the tank must be at least as high as the column");
        }
        // In 3D the tank and the column span `depth` along y (default: the column's width).
        double depth = 0.0;
        if constexpr (core::kDim == 3) {
            depth = column->number_or("depth", a, core::positive("m"));
        }
        scene.tank_inner.lower = Vec::Zero();
        scene.tank_inner.upper = tank_point(length, depth, tank_height);
        column_upper = tank_point(a, depth, height);
        if (tank.has("lower") || tank.has("upper") || fluid.has("block")) {
            column->fail("width", "with [fluid.column] the tank corners and the water block are "
                                  "derived; remove fluid.tank.lower/upper and [[fluid.block]]");
        }
    } else {
        scene.tank_inner.lower = tank.vector("lower");
        scene.tank_inner.upper = tank.vector("upper");
    }
    for (int d = 0; d < core::kDim; ++d) {
        if (scene.tank_inner.upper(d) - scene.tank_inner.lower(d) < 4.0 * p.dx) {
            tank.fail("upper", "the tank must be at least 4 dx = " + str(4.0 * p.dx) +
                                   " m wide in every direction (fluid.dx = " + str(p.dx) + ")");
        }
    }
    layout.layers = static_cast<int>(tank.integer_or("wall_layers", 4, 1, 20));
    const int layers = layout.layers;
    const double support = p.support_radius();
    if (layers * p.dx < support - 0.5 * p.dx) {
        core::log_warning(
            "fluid", "fluid.tank.wall_layers = " + std::to_string(layers) +
                         " truncates the kernel support " + str(support) + " m; use at least " +
                         std::to_string(static_cast<int>(std::ceil(support / p.dx - 0.5))) +
                         " layers");
    }
    const bool no_slip = tank.choice_or("slip", "free", {"free", "no"}) == "no";
    layout.closed_top = tank.boolean_or("closed_top", false);
    const bool closed_top = layout.closed_top;
    scene.closed_top = closed_top;
    p.periodic_x = tank.boolean_or("periodic_x", false);
    const Vec& lo = scene.tank_inner.lower;
    const Vec& hi = scene.tank_inner.upper;
    if (p.periodic_x) {
        // Channel: walls below and above only, periodic in x.
        if (!closed_top) {
            tank.fail("periodic_x", "a periodic channel needs closed_top = true");
        }
        if constexpr (core::kDim == 3) {
            // Its sides across would be neither walls nor periodic.
            tank.fail("periodic_x", "a periodic channel is two-dimensional (this build has "
                                    "FSI_DIM = 3)");
        }
        const double length = hi(0) - lo(0);
        if (length < 2.0 * support) {
            tank.fail("upper", "the periodic length " + str(length) +
                                   " m must be at least two kernel supports (" +
                                   str(2.0 * support) + " m)");
        }
        p.periodic_lower = lo(0);
        p.periodic_length = length;
        constexpr int up = core::kVertical;
        Vec below_lo = lo;
        below_lo(up) -= layers * p.dx;
        Vec below_hi = hi;
        below_hi(up) = lo(up);
        Vec above_lo = lo;
        above_lo(up) = hi(up);
        Vec above_hi = hi;
        above_hi(up) += layers * p.dx;
        scene.walls.position = core::fill_box(below_lo, below_hi, p.dx);
        const std::vector<Vec> top = core::fill_box(above_lo, above_hi, p.dx);
        scene.walls.position.insert(scene.walls.position.end(), top.begin(), top.end());
    } else {
        scene.walls.position = core::tank_wall_layers(lo, hi, p.dx, layers, closed_top);
    }
    scene.walls.no_slip.assign(scene.walls.position.size(), no_slip ? 1 : 0);
    return layout;
}

void read_internal_walls(const core::ConfigTable& fluid, FluidCase& scene) {
    const FluidParameters& p = scene.parameters;
    const double support = p.support_radius();
    // Internal rigid walls: boxes of fixed ghosts on the fluid lattice, treated exactly as
    // the tank walls (same ghost kind, pressure and slip condition).
    const std::vector<core::ConfigTable> wall_tables = fluid.tables("wall");
    for (const core::ConfigTable& wall : wall_tables) {
        const InternalWall box = read_internal_wall(wall, scene.tank_inner, p.dx, support);
        scene.internal_walls.push_back(box.box);
        for (const Vec& x : core::fill_box(box.box.lower, box.box.upper, p.dx)) {
            // Points outside the tank interior are the tank's own wall (or beyond it).
            if (inside(scene.tank_inner, x)) {
                scene.walls.position.push_back(x);
                scene.walls.no_slip.push_back(box.no_slip ? 1 : 0);
            }
        }
    }
    for (std::size_t a = 0; a < scene.internal_walls.size(); ++a) {
        for (std::size_t b = a + 1; b < scene.internal_walls.size(); ++b) {
            if (overlap(scene.internal_walls[a], scene.internal_walls[b])) {
                wall_tables[b].fail("lower", "the wall overlaps fluid.wall[" + std::to_string(a) +
                                                 "]; give walls that do not overlap");
            }
        }
    }
}

void read_motion(const core::ConfigTable& tank, FluidCase& scene) {
    const FluidParameters& p = scene.parameters;
    // Motion.
    if (const auto motion = tank.optional_table("motion")) {
        const std::string type = motion->choice_or("type", "none", {"none", "sinusoid"});
        if (type == "sinusoid") {
            scene.motion.moving = true;
            scene.motion.sinusoid.amplitude = motion->number("amplitude", core::non_negative("m"));
            scene.motion.sinusoid.period = motion->number("period", core::positive("s"));
            Vec direction = motion->vector_or("direction", Vec::UnitX());
            if (!(direction.norm() > 0.0)) {
                motion->fail("direction", "must be a non-zero vector");
            }
            scene.motion.sinusoid.direction = direction.normalized();
            if (p.periodic_x) {
                motion->fail("type", "a periodic channel cannot move");
            }
        }
    }
    scene.walls.moving = scene.motion.moving;
}

// The water: blocks (or the column), its depth, the sound speed that depends on it, the
// particles with their initial density.
void read_water(const core::ConfigTable& fluid, const std::optional<core::ConfigTable>& column,
                const Vec& column_upper, bool hydrostatic, FluidCase& scene) {
    FluidParameters& p = scene.parameters;
    const Vec& lo = scene.tank_inner.lower;
    const Vec& hi = scene.tank_inner.upper;
    // Water blocks.
    struct Block {
        Vec lower, upper;
        const core::ConfigTable* table;
        const char* key; // key named in messages
    };
    const std::vector<core::ConfigTable> block_tables = fluid.tables("block");
    std::vector<Block> blocks;
    if (column) {
        blocks.push_back(Block{lo, column_upper, &*column, "width"});
    }
    for (const core::ConfigTable& block : block_tables) {
        blocks.push_back(Block{block.vector("lower"), block.vector("upper"), &block, "upper"});
    }
    if (blocks.empty()) {
        fluid.fail("block",
                   "at least one [[fluid.block]] of water (or a [fluid.column]) is required");
    }
    // The EOS needs c0 for the initial hydrostatic density; c0 may default to (2-7), which
    // needs the water depth: find the depth first.
    double top = lo(core::kVertical);
    for (const Block& b : blocks) {
        top = std::max(top, b.upper(core::kVertical));
    }
    scene.fluid_height = top - lo(core::kVertical);
    const double g = p.gravity.norm();
    scene.expected_max_velocity =
        fluid.number_or("expected_max_velocity", std::sqrt(2.0 * g * scene.fluid_height),
                        core::non_negative("m/s"));
    const double g_down = std::max(0.0, -p.gravity(core::kVertical));
    const double p_max = p.rest_density * g_down * scene.fluid_height;
    const double c_min = minimum_sound_speed(p_max, p.rest_density, scene.expected_max_velocity);
    p.sound_speed = fluid.number_or("sound_speed", c_min, core::positive("m/s"));
    if (p.sound_speed < c_min * (1.0 - 1e-12)) {
        core::log_warning("fluid", "fluid.sound_speed = " + str(p.sound_speed) +
                                       " m/s is below 10 max(sqrt(p_max/rho0), U_max) = " +
                                       str(c_min) + " m/s (p_max = " + str(p_max) +
                                       " Pa, U_max = " + str(scene.expected_max_velocity) +
                                       " m/s, Eq. 2-7): density may vary by more than 1 %");
    }
    for (const Block& b : blocks) {
        const core::ConfigTable& block = *b.table;
        const Vec& lower = b.lower;
        const Vec& upper = b.upper;
        for (int d = 0; d < core::kDim; ++d) {
            if (upper(d) - lower(d) < p.dx) {
                block.fail(b.key, "the block " + str(upper(d) - lower(d)) +
                                      " m is smaller than fluid.dx = " + str(p.dx) +
                                      " m in direction " + std::to_string(d));
            }
            if (lower(d) < lo(d) - 1e-12 || upper(d) > hi(d) + 1e-12) {
                block.fail(b.key, "the block must lie inside the tank [fluid.tank.lower, "
                                  "fluid.tank.upper]");
            }
        }
        for (std::size_t k = 0; k < scene.internal_walls.size(); ++k) {
            if (overlap(scene.internal_walls[k], Box{lower, upper})) {
                block.fail(b.key, "the water block overlaps the rigid wall fluid.wall[" +
                                      std::to_string(k) +
                                      "] (lower = " + vec_str(scene.internal_walls[k].lower) +
                                      ", upper = " + vec_str(scene.internal_walls[k].upper) + ")");
            }
        }
        const std::vector<Vec> points = core::fill_box(lower, upper, p.dx);
        for (const Vec& x : points) {
            scene.fluid.position.push_back(x);
            const double pressure = hydrostatic ? p.rest_density * g_down *
                                                      (upper(core::kVertical) - x(core::kVertical))
                                                : 0.0;
            scene.fluid.density.push_back(
                tait_density(pressure, p.rest_density, p.sound_speed, p.gamma));
        }
    }
}

void read_viscosity(const core::ConfigTable& fluid, FluidCase& scene) {
    FluidParameters& p = scene.parameters;
    const double g = p.gravity.norm();
    // Viscosity: mu directly, or from a Reynolds number with stated reference scales.
    if (fluid.has("reynolds")) {
        if (fluid.has("viscosity")) {
            fluid.fail("viscosity", "give either fluid.viscosity or fluid.reynolds, not both");
        }
        const double reynolds = fluid.number("reynolds", core::positive());
        const double u_ref = fluid.number_or(
            "reference_velocity", std::sqrt(g * scene.fluid_height), core::positive("m/s"));
        const double l_ref =
            fluid.number_or("reference_length", scene.fluid_height, core::positive("m"));
        p.viscosity = viscosity_from_reynolds(reynolds, p.rest_density, u_ref, l_ref);
    } else {
        p.viscosity = fluid.number_or("viscosity", 1e-3, core::non_negative("Pa s"));
    }
}

void set_domain(const core::ConfigTable& tank, const TankLayout& layout, FluidCase& scene) {
    FluidParameters& p = scene.parameters;
    const int layers = layout.layers;
    const bool closed_top = layout.closed_top;
    const Vec& lo = scene.tank_inner.lower;
    const Vec& hi = scene.tank_inner.upper;
    // Domain: the tank with its walls, its motion range, and room above an open top.
    const double wall = layers * p.dx;
    p.domain.lower = lo - Vec::Constant(wall + p.dx);
    p.domain.upper = hi + Vec::Constant(wall + p.dx);
    if (!closed_top) {
        // Spray thrown above the walls stays inside up to this height above the tank top; a
        // particle thrown higher is removed from the run and counted (open_top).
        const double headroom = tank.number_or(
            "headroom", hi(core::kVertical) - lo(core::kVertical), core::non_negative("m"));
        p.domain.upper(core::kVertical) += headroom;
    } else if (tank.has("headroom")) {
        tank.fail("headroom", "a closed tank has no room above its top; remove the key");
    }
    if (scene.motion.moving) {
        const Vec reach =
            2.0 * scene.motion.sinusoid.amplitude * scene.motion.sinusoid.direction.cwiseAbs();
        p.domain.lower -= reach;
        p.domain.upper += reach;
    }
    if (p.periodic_x) {
        p.domain.lower(0) = lo(0) - p.dx;
        p.domain.upper(0) = hi(0) + p.dx;
    }

    p.guard_walls = tank.boolean_or("wall_guard", true);
    p.guard_box = scene.tank_inner;
    p.guard_top = closed_top;
    p.open_top = !closed_top;
}

void check_fixed_time_step(const core::ConfigTable& fluid, const FluidCase& scene) {
    const FluidParameters& p = scene.parameters;
    const double g = p.gravity.norm();
    // Fixed time step: refuse one above the stable limit of the initial state.
    if (scene.fixed_time_step > 0.0) {
        const TimeStepLimits limits = fluid::stable_time_step(
            p.smoothing_length(), p.sound_speed, scene.expected_max_velocity, p.rest_density,
            p.viscosity, g, p.cfl, p.viscous_number, p.force_number);
        if (scene.fixed_time_step > limits.value()) {
            fluid.fail("time_step", "fluid.time_step = " + str(scene.fixed_time_step) +
                                        " s exceeds the stable limit " + str(limits.value()) +
                                        " s (acoustic " + str(limits.acoustic) + ", viscous " +
                                        str(limits.viscous) + ", body force " + str(limits.force) +
                                        " s)");
        }
    }
}

} // namespace

FluidCase build_fluid_case(const core::CaseConfig& config) {
    const core::ConfigTable root = config.root();
    const core::CaseHeader header = core::read_case_header(root);
    FluidCase scene;
    scene.name = header.name;
    scene.t_end = header.t_end;
    scene.output_interval = header.output_interval;
    scene.probe_interval = header.probe_interval;

    const core::ConfigTable fluid = root.table("fluid");
    const bool hydrostatic = read_parameters(fluid, scene);
    const core::ConfigTable tank = fluid.table("tank");
    const std::optional<core::ConfigTable> column = fluid.optional_table("column");
    const TankLayout layout = read_tank(fluid, tank, column, scene);
    read_internal_walls(fluid, scene);
    read_motion(tank, scene);
    read_water(fluid, column, layout.column_upper, hydrostatic, scene);
    read_viscosity(fluid, scene);
    set_domain(tank, layout, scene);
    check_fixed_time_step(fluid, scene);
    for (const core::ConfigTable& probe : fluid.tables("probe")) {
        scene.probes.push_back(read_probe(probe));
    }
    return scene;
}

} // namespace fsi::fluid
