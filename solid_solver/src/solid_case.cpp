#include "fsi/solid/solid_case.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/geometry.hpp"
#include "fsi/core/neighbour_search.hpp"
#include "fsi/solid/face_load.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <sstream>

namespace fsi::solid {

namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

std::string vec_text(const Vec& v) {
    std::ostringstream s;
    s << "[";
    for (int d = 0; d < kDim; ++d) {
        s << (d ? ", " : "") << v[d];
    }
    s << "]";
    return s.str();
}

SolidParameters read_parameters(const core::ConfigTable& solid, double dx) {
    SolidParameters p;
    p.horizon = solid.number_or("horizon_factor", 3.015, core::in_range(1.5, 10.0, "dx")) * dx;
    p.influence = solid.choice_or("influence", "gaussian", {"constant", "gaussian"}) == "constant"
                      ? Influence::constant
                      : Influence::gaussian;
    p.kinematics = solid.choice_or("kinematics", "first_order", {"first_order", "second_order"}) ==
                           "second_order"
                       ? Kinematics::second_order
                       : Kinematics::first_order;
    const std::string plane = solid.choice_or("plane", "strain", {"strain", "stress"});
    p.plane = plane == "stress" ? PlaneModel::plane_stress : PlaneModel::plane_strain;
    p.body_acceleration = solid.vector_or("body_acceleration", Vec::Zero());

    const core::ConfigTable material = solid.table("material");
    const std::string model =
        material.choice("model", {"linear_elastic", "saint_venant_kirchhoff", "drucker_prager"});
    p.model = model == "linear_elastic"           ? MaterialModel::linear_elastic
              : model == "saint_venant_kirchhoff" ? MaterialModel::saint_venant_kirchhoff
                                                  : MaterialModel::drucker_prager;
    p.density = material.number("density", core::positive("kg/m^3"));
    p.youngs_modulus = material.number("youngs_modulus", core::positive("Pa"));
    p.poisson_ratio = material.number("poisson_ratio", {-1.0, 0.5, true, true, ""});
    if (p.model == MaterialModel::drucker_prager) {
        if (kDim == 2 && p.plane != PlaneModel::plane_strain) {
            solid.fail("plane", "the Drucker-Prager model needs plane = \"strain\"");
        }
        p.cohesion = material.number("cohesion", core::non_negative("Pa"));
        p.friction_angle =
            material.number("friction_angle", {0.0, 90.0, false, true, "deg"}) * kDegree;
        p.dilatancy_angle =
            material.number("dilatancy_angle", core::in_range(0.0, 90.0, "deg")) * kDegree;
        if (p.dilatancy_angle > p.friction_angle) {
            material.fail("dilatancy_angle", "must not exceed friction_angle");
        }
    }

    if (const auto stab = solid.optional_table("stabilisation")) {
        p.stabilisation = stab->number_or("coefficient", 1.0, core::in_range(0.0, 100.0, ""));
    } else {
        p.stabilisation = 1.0;
    }
    p.time_step_safety = solid.number_or("time_step_safety", 0.8, {0.0, 1.0, true, false, ""});
    if (const auto damping = solid.optional_table("damping")) {
        const std::string type = damping->choice_or(
            "type", "mass_proportional", {"mass_proportional", "adaptive_dynamic_relaxation"});
        if (type == "adaptive_dynamic_relaxation") {
            p.damping_type = DampingType::adaptive_dynamic_relaxation;
            if (damping->has("coefficient")) {
                damping->fail("coefficient", "adaptive dynamic relaxation computes its own "
                                             "damping coefficient; remove this key");
            }
            if (solid.number_or("time_step", 0.0, core::non_negative("s")) > 0.0) {
                solid.fail("time_step", "adaptive dynamic relaxation uses a pseudo time step "
                                        "of 1 per iteration; set 0 (t_end and ramp_time then "
                                        "count iterations)");
            }
        } else {
            p.damping = damping->number_or("coefficient", 0.0, core::non_negative("1/s"));
        }
    }
    if (const auto failure = solid.optional_table("failure")) {
        if (failure->boolean_or("enabled", true)) {
            const bool stretch = failure->has("critical_stretch");
            const bool energy = failure->has("fracture_energy");
            if (stretch == energy) {
                failure->fail("", "give exactly one of critical_stretch [-] or "
                                  "fracture_energy [J/m^2]");
            }
            if (stretch) {
                p.critical_stretch = failure->number("critical_stretch", core::positive(""));
            } else {
                // (2-38): s0 = sqrt(5 G0 / (9 K delta)), K = E / (3 (1 - 2 nu)).
                const double G0 = failure->number("fracture_energy", core::positive("J/m^2"));
                const double K = p.youngs_modulus / (3.0 * (1.0 - 2.0 * p.poisson_ratio));
                p.critical_stretch = std::sqrt(5.0 * G0 / (9.0 * K * p.horizon));
            }
        }
        p.min_shape_conditioning =
            failure->number_or("min_shape_conditioning", 0.1, core::in_range(0.0, 1.0, ""));
    }
    return p;
}

std::vector<Vec> read_bodies(const core::ConfigTable& solid, double dx) {
    const std::vector<core::ConfigTable> bodies = solid.tables("body");
    if (bodies.empty()) {
        solid.fail("body", "at least one [[solid.body]] box (lower, upper) is required");
    }
    std::vector<Vec> points;
    for (const core::ConfigTable& body : bodies) {
        const Vec lower = body.vector("lower");
        const Vec upper = body.vector("upper");
        if (!((upper - lower).array() >= dx).all()) {
            body.fail("upper", "the box must be at least dx = " + std::to_string(dx) +
                                   " m wide in every direction (lower = " + vec_text(lower) + ")");
        }
        std::vector<Vec> box = core::fill_box(lower, upper, dx);
        if (!points.empty()) {
            box = core::remove_overlapping(box, points, 0.5 * dx);
        }
        points.insert(points.end(), box.begin(), box.end());
    }
    // Z-order (core::morton_order over cells of dx), once, before the bonds are built: the
    // fill order (box by box, row by row) puts the bond partners of a particle a few whole rows
    // apart in memory, which costs 1.9x per step at 10^6 particles (bench/README.md). Particle
    // ids of the outputs are this order's indices; probes, boundaries and loads select
    // particles by position.
    z_order_body(points, dx);
    return points;
}

Index nearest_particle(std::span<const Vec> points, const Vec& x) {
    Index best = 0;
    double best_distance = std::numeric_limits<double>::infinity();
    for (Index i = 0; i < static_cast<Index>(points.size()); ++i) {
        const double d = (points[i] - x).squaredNorm();
        if (d < best_distance) {
            best_distance = d;
            best = i;
        }
    }
    return best;
}

std::vector<Index> particles_in_box(const core::ConfigTable& table, std::span<const Vec> points) {
    const Vec lower = table.vector("lower");
    const Vec upper = table.vector("upper");
    std::vector<Index> selected = core::select_in_box(points, lower, upper);
    if (selected.empty()) {
        table.fail("lower", "the box [" + vec_text(lower) + ", " + vec_text(upper) +
                                "] contains no solid particle");
    }
    return selected;
}

void read_boundaries(const core::ConfigTable& solid, SolidModel& model) {
    for (const core::ConfigTable& bc : solid.tables("boundary")) {
        const std::string type = bc.choice("type", {"clamp", "velocity", "displacement"});
        const std::vector<Index> selected = particles_in_box(bc, model.reference_positions());
        if (type == "clamp") {
            if (!bc.boolean_or("mirror", false)) {
                model.add_velocity_region(selected, Vec::Zero(), 0.0);
                continue;
            }
            // Antisymmetric clamp about the plane through mirror_point with normal
            // mirror_normal: each clamped particle mirrors the free particle at its image.
            const Vec point = bc.vector("mirror_point");
            const Vec normal_raw = bc.vector("mirror_normal");
            if (!(normal_raw.norm() > 0.0)) {
                bc.fail("mirror_normal", "must be a non-zero vector");
            }
            const Vec normal = normal_raw.normalized();
            const auto X = model.reference_positions();
            std::vector<Index> partners(selected.size());
            for (std::size_t k = 0; k < selected.size(); ++k) {
                const Vec& x = X[selected[k]];
                const Vec image = x - 2.0 * (x - point).dot(normal) * normal;
                partners[k] = nearest_particle(X, image);
                if ((X[partners[k]] - image).norm() > 1e-6 * model.dx()) {
                    bc.fail("mirror_point", "the mirror image " + vec_text(image) +
                                                " of the clamped particle at " + vec_text(x) +
                                                " is not a lattice point of the body");
                }
            }
            model.add_mirror_region(selected, partners);
        } else if (type == "displacement") {
            // u_a(x, y) = sum_k c_k x^i_k y^j_k, given as flat triples [c, i, j, c, i, j, ...].
            const auto X = model.reference_positions();
            std::vector<Vec> targets(selected.size(), Vec::Zero());
            const char* keys[] = {"ux", "uy", "uz"};
            for (int a = 0; a < kDim; ++a) {
                const std::vector<double> terms = bc.has(keys[a])
                                                      ? bc.numbers(keys[a], core::any_number(""), 3)
                                                      : std::vector<double>{};
                if (terms.size() % 3 != 0) {
                    bc.fail(keys[a], "expected triples [coefficient, power of x, power of y]");
                }
                for (std::size_t t = 0; t < terms.size(); t += 3) {
                    const double px = terms[t + 1], py = terms[t + 2];
                    if (px < 0 || py < 0 || px != std::floor(px) || py != std::floor(py)) {
                        bc.fail(keys[a], "powers of x and y must be non-negative integers");
                    }
                    for (std::size_t k = 0; k < selected.size(); ++k) {
                        const Vec& x = X[selected[k]];
                        targets[k][a] += terms[t] * std::pow(x[0], px) * std::pow(x[1], py);
                    }
                }
            }
            const double ramp = bc.number_or("ramp_time", 0.0, core::non_negative("s"));
            model.add_displacement_region(selected, targets, ramp);
        } else {
            const Vec velocity = bc.vector("velocity");
            const double ramp = bc.number_or("ramp_time", 0.0, core::non_negative("s"));
            // components = "xy" (default) or "x" / "y": a roller prescribes one component.
            const std::string components = bc.choice_or("components", "xy", {"xy", "x", "y"});
            std::array<bool, kDim> constrained;
            constrained.fill(true);
            if (components != "xy") {
                constrained.fill(false);
                constrained[components == "x" ? 0 : 1] = true;
            }
            model.add_velocity_region(selected, velocity, ramp, constrained);
        }
    }
}

void read_loads(const core::ConfigTable& solid, SolidModel& model) {
    const auto X = model.reference_positions();
    for (const core::ConfigTable& load : solid.tables("load")) {
        const std::string type = load.choice("type", {"point", "edge"});
        const Vec force = load.vector("force");
        const double ramp = load.number_or("ramp_time", 0.0, core::non_negative("s"));
        if (type == "point") {
            const std::vector<Index> one{nearest_particle(X, load.vector("position"))};
            const std::vector<Vec> forces{force};
            model.add_load(one, forces, ramp);
            continue;
        }
        std::vector<Index> selected = particles_in_box(load, X);
        // Optionally keep only the outermost layer of the selection on one face (a load
        // "on the end face" independent of dx).
        const std::string face =
            kDim == 2 ? load.choice_or("outer_face", "none", {"none", "+x", "-x", "+y", "-y"})
                      : load.choice_or("outer_face", "none",
                                       {"none", "+x", "-x", "+y", "-y", "+z", "-z"});
        if (face != "none") {
            const int axis = face[1] - 'x';
            const double sign = face[0] == '+' ? 1.0 : -1.0;
            double extreme = -std::numeric_limits<double>::infinity();
            for (Index i : selected) {
                extreme = std::max(extreme, sign * X[i][axis]);
            }
            std::erase_if(selected,
                          [&](Index i) { return sign * X[i][axis] < extreme - 0.5 * model.dx(); });
        }
        const std::string distribution =
            load.choice_or("distribution", "uniform", {"uniform", "parabolic"});
        std::vector<double> weight(selected.size(), 1.0);
        if (distribution == "parabolic") {
            // Shear traction of a beam end: weight 1 - (2 (y - y_c) / h)^2 over the box height.
            const Vec lower = load.vector("lower");
            const Vec upper = load.vector("upper");
            const double centre = 0.5 * (lower[1] + upper[1]);
            const double half = 0.5 * (upper[1] - lower[1]);
            for (std::size_t k = 0; k < selected.size(); ++k) {
                const double s = (X[selected[k]][1] - centre) / half;
                weight[k] = std::max(0.0, 1.0 - s * s);
            }
        }
        double total = 0.0;
        for (double w : weight) {
            total += w;
        }
        if (!(total > 0.0)) {
            load.fail("distribution", "no particle of the box carries load");
        }
        std::vector<Vec> forces(selected.size());
        for (std::size_t k = 0; k < selected.size(); ++k) {
            forces[k] = force * (weight[k] / total);
        }
        // at_face = true: the traction acts on the face of the body, dx/2 beyond the outer
        // particle layer, not on the particles themselves. Moving each force f_k from the face
        // point to its particle adds the moment r x f_k (r = dx/2 along the face normal), which
        // is applied as a couple of normal forces linear in the tangential coordinate t:
        //   f_n,k = alpha (t_k - t_mean),  zero net force, moment sum r x f_k.
        // Without it the lever arm of an end load is short by dx/2 (an O(dx) stiffening).
        if (load.boolean_or("at_face", false)) {
            if (face == "none") {
                load.fail("at_face", "needs outer_face (\"+x\", \"-x\", \"+y\" or \"-y\")");
            }
            const int axis = face[1] - 'x';
            const double r = (face[0] == '+' ? 1.0 : -1.0) * 0.5 * model.dx();
            if (!add_face_couple(X, selected, axis, r, forces)) {
                load.fail("at_face", kDim == 2 ? "the loaded face has a single particle"
                                               : "the loaded face has a single particle or row");
            }
        }
        model.add_load(selected, forces, ramp);
    }
}

void read_initial_velocity(const core::ConfigTable& solid, SolidModel& model) {
    const auto initial = solid.optional_table("initial_velocity");
    if (!initial) {
        return;
    }
    const std::string profile = initial->choice("profile", {"uniform", "first_bending_mode"});
    const Vec velocity = initial->vector("velocity");
    const auto X = model.reference_positions();
    std::vector<Vec> v(X.size(), velocity);
    if (profile == "first_bending_mode") {
        // Clamped-free Euler-Bernoulli beam along x from origin_x over `length`:
        // phi(s) = cosh(b s) - cos(b s) - r (sinh(b s) - sin(b s)), b = 1.8751, r = 0.7341,
        // scaled so that the free end (s = 1) moves with `velocity`.
        const double origin = initial->number("origin_x", core::any_number("m"));
        const double length = initial->number("length", core::positive("m"));
        const double b = 1.87510407;
        const double r = (std::cosh(b) + std::cos(b)) / (std::sinh(b) + std::sin(b));
        auto phi = [&](double s) {
            return std::cosh(b * s) - std::cos(b * s) - r * (std::sinh(b * s) - std::sin(b * s));
        };
        const double tip = phi(1.0);
        for (std::size_t i = 0; i < X.size(); ++i) {
            const double s = std::clamp((X[i][0] - origin) / length, 0.0, 1.0);
            v[i] = velocity * (phi(s) / tip);
        }
    }
    model.set_initial_velocities(v);
}

std::vector<SolidProbe> read_probes(const core::ConfigTable& solid, const SolidModel& model) {
    std::vector<SolidProbe> probes;
    for (const core::ConfigTable& table : solid.tables("probe")) {
        SolidProbe probe;
        probe.name = table.string("name");
        for (const SolidProbe& other : probes) {
            if (other.name == probe.name) {
                table.fail("name", "probe names must be unique");
            }
        }
        const std::string type = table.choice(
            "type", {"point", "reaction", "energy", "damage", "hourglass", "residual"});
        if (type == "point") {
            probe.type = SolidProbe::Type::point;
            probe.particle =
                nearest_particle(model.reference_positions(), table.vector("position"));
        } else if (type == "reaction") {
            probe.type = SolidProbe::Type::reaction;
            probe.particles = particles_in_box(table, model.reference_positions());
        } else if (type == "energy") {
            probe.type = SolidProbe::Type::energy;
        } else if (type == "damage") {
            probe.type = SolidProbe::Type::damage;
        } else if (type == "residual") {
            probe.type = SolidProbe::Type::residual;
        } else {
            probe.type = SolidProbe::Type::hourglass;
        }
        probes.push_back(std::move(probe));
    }
    return probes;
}

} // namespace

SolidCase build_solid_case(const core::ConfigTable& solid) {
    // solid.program: which solid program the run script starts for [solid] (docs/coupling.md).
    if (solid.has("program") &&
        solid.choice("program", {"solid_solver", "fem_solid"}) != "solid_solver") {
        solid.fail("program", "this case is for the finite-element solid: run it with fem_solid "
                              "(./fsi run starts it)");
    }
    const double dx = solid.number("dx", core::positive("m"));
    const SolidParameters parameters = read_parameters(solid, dx);
    std::vector<Vec> points = read_bodies(solid, dx);
    const double volume = std::pow(dx, kDim);
    std::vector<double> volumes(points.size(), volume);

    SolidCase solid_case;
    solid_case.model =
        std::make_unique<SolidModel>(std::move(points), std::move(volumes), dx, parameters);
    SolidModel& model = *solid_case.model;
    for (const core::ConfigTable& notch : solid.tables("notch")) {
        solid_case.notch_bonds += model.add_notch(notch.vector("start"), notch.vector("end"));
    }
    read_boundaries(solid, model);
    read_loads(solid, model);
    read_initial_velocity(solid, model);
    solid_case.probes = read_probes(solid, model);

    solid_case.critical_time_step = model.stable_time_step();
    const double fixed = solid.number_or("time_step", 0.0, core::non_negative("s"));
    const double safety = parameters.time_step_safety;
    if (const auto damping = solid.optional_table("damping")) {
        // Stop criterion of a quasi-static run: relative residual below `tolerance` once every
        // ramp has ended (0 = run to t_end).
        solid_case.residual_tolerance =
            damping->number_or("tolerance", 0.0, core::in_range(0.0, 1.0, ""));
    }
    if (fixed > 0.0) {
        if (fixed > solid_case.critical_time_step) {
            std::ostringstream what;
            what << "exceeds the stability limit dt_crit = " << solid_case.critical_time_step
                 << " s (dx / P-wave speed, with the hourglass-control stiffness); use a "
                    "smaller value or 0 for automatic";
            solid.fail("time_step", what.str());
        }
        solid_case.time_step = fixed;
    } else {
        solid_case.time_step = safety * solid_case.critical_time_step;
    }
    return solid_case;
}

void z_order_body(std::vector<Vec>& points, double dx) {
    if (points.empty()) {
        return;
    }
    core::Box bounds{points.front(), points.front()};
    for (const Vec& x : points) {
        bounds.lower = bounds.lower.cwiseMin(x);
        bounds.upper = bounds.upper.cwiseMax(x);
    }
    bounds.lower.array() -= 0.5 * dx;
    bounds.upper.array() += 0.5 * dx;
    std::vector<Index> order;
    std::vector<std::uint64_t> keys;
    core::morton_order(points, bounds, dx, order, keys);
    std::vector<Vec> scratch;
    core::apply_permutation(std::span<const Index>(order), points, scratch);
}

} // namespace fsi::solid
