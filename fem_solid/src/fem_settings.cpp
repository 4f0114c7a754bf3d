#include "fsi/fem/fem_settings.hpp"

#include <cmath>
#include <sstream>

namespace fsi::fem {

double Polynomial::operator()(const Vec& x) const {
    double value = 0.0;
    for (const Term& t : terms) {
        value += t.coefficient * std::pow(x[0], t.power_x) * std::pow(x[1], t.power_y);
    }
    return value;
}

void fail_setting(const std::optional<core::ConfigTable>& table, std::string_view key,
                  std::string_view what) {
    if (table) {
        table->fail(key, what);
    }
    throw core::ConfigError(std::string(key) + ": " + std::string(what));
}

namespace {

std::string vec_text(const Vec& v) {
    std::ostringstream s;
    s << "[" << v[0] << ", " << v[1] << "]";
    return s.str();
}

BoxSettings read_box(const core::ConfigTable& table) {
    BoxSettings box{table.vector("lower"), table.vector("upper")};
    if (!((box.upper - box.lower).array() > 0.0).all()) {
        table.fail("upper", "must exceed lower = " + vec_text(box.lower) + " in every direction");
    }
    return box;
}

// u_a(x, y) = sum_k c_k x^i_k y^j_k, given as flat triples [c, i, j, c, i, j, ...].
Polynomial read_polynomial(const core::ConfigTable& table, const char* key) {
    Polynomial p;
    if (!table.has(key)) {
        return p;
    }
    const std::vector<double> flat = table.numbers(key, core::any_number(""), 3);
    if (flat.size() % 3 != 0) {
        table.fail(key, "expected triples [coefficient, power of x, power of y]");
    }
    for (std::size_t t = 0; t < flat.size(); t += 3) {
        const double px = flat[t + 1], py = flat[t + 2];
        if (px < 0 || py < 0 || px != std::floor(px) || py != std::floor(py) || px > 20 ||
            py > 20) {
            table.fail(key, "powers of x and y must be integers in 0..20");
        }
        p.terms.push_back({flat[t], static_cast<int>(px), static_cast<int>(py)});
    }
    return p;
}

MaterialSettings read_material(const core::ConfigTable& solid) {
    const core::ConfigTable table = solid.table("material");
    MaterialSettings m;
    m.model = table.choice("model", {"linear_elastic", "saint_venant_kirchhoff"}) ==
                      "saint_venant_kirchhoff"
                  ? MaterialModel::saint_venant_kirchhoff
                  : MaterialModel::linear_elastic;
    m.density = table.number("density", core::positive("kg/m^3"));
    m.youngs_modulus = table.number("youngs_modulus", core::positive("Pa"));
    m.poisson_ratio = table.number("poisson_ratio", {-1.0, 0.5, true, true, ""});
    return m;
}

void read_discretisation(const core::ConfigTable& solid, FemSettings& s) {
    const core::ConfigTable fem = solid.table("fem");
    s.degree = static_cast<int>(fem.integer_or("degree", 2, 1, 2));
    s.element_size = fem.number("element_size", core::positive("m"));
    s.analysis = fem.choice_or("analysis", "dynamic", {"dynamic", "static"}) == "static"
                     ? Analysis::statics
                     : Analysis::dynamic;
    s.tolerance = fem.number_or("tolerance", 1e-8, {0.0, 1e-2, true, false, ""});
    s.max_iterations = static_cast<int>(fem.integer_or("max_iterations", 25, 1, 1000));
    if (s.analysis == Analysis::statics) {
        s.load_steps = static_cast<int>(fem.integer_or("load_steps", 1, 1, 100000));
        return;
    }
    s.integrator = fem.choice_or("time_integrator", "newmark", {"newmark", "generalized_alpha"}) ==
                           "generalized_alpha"
                       ? TimeIntegrator::generalized_alpha
                       : TimeIntegrator::newmark;
    if (s.integrator == TimeIntegrator::generalized_alpha) {
        s.rho_infinity = fem.number_or("rho_infinity", 0.8, core::in_range(0.0, 1.0, ""));
    }
    s.time_step = fem.number_or("time_step", 0.0, core::non_negative("s"));
}

void read_boundaries(const core::ConfigTable& solid, FemSettings& s) {
    for (const core::ConfigTable& table : solid.tables("boundary")) {
        BoundarySettings b;
        b.table = table;
        b.type = table.choice("type", {"clamp", "displacement"}) == "displacement"
                     ? BoundarySettings::Type::displacement
                     : BoundarySettings::Type::clamp;
        b.box = read_box(table);
        if (b.type == BoundarySettings::Type::displacement) {
            b.ux = read_polynomial(table, "ux");
            b.uy = read_polynomial(table, "uy");
        }
        b.ramp_time = table.number_or("ramp_time", 0.0, core::non_negative("s"));
        s.boundaries.push_back(std::move(b));
    }
}

void read_loads(const core::ConfigTable& solid, FemSettings& s) {
    for (const core::ConfigTable& table : solid.tables("load")) {
        LoadSettings l;
        l.table = table;
        l.type = table.choice("type", {"edge", "point"}) == "point" ? LoadSettings::Type::point
                                                                    : LoadSettings::Type::edge;
        l.force = table.vector("force");
        l.ramp_time = table.number_or("ramp_time", 0.0, core::non_negative("s"));
        if (l.type == LoadSettings::Type::point) {
            l.position = table.vector("position");
        } else {
            l.box = read_box(table);
            const std::string face = table.choice("outer_face", {"+x", "-x", "+y", "-y"});
            l.face_axis = face[1] == 'x' ? 0 : 1;
            l.face_sign = face[0] == '+' ? 1.0 : -1.0;
            l.parabolic =
                table.choice_or("distribution", "uniform", {"uniform", "parabolic"}) == "parabolic";
            // The PD solid's at_face = true moves its particle load onto the face; a finite
            // element traction acts on the face itself, so only true is meaningful here.
            if (!table.boolean_or("at_face", true)) {
                table.fail("at_face", "the finite-element solid applies an edge load as a "
                                      "traction on the face itself; remove the key or set true");
            }
        }
        s.loads.push_back(std::move(l));
    }
}

void read_probes(const core::ConfigTable& solid, FemSettings& s) {
    for (const core::ConfigTable& table : solid.tables("probe")) {
        ProbeSettings p;
        p.table = table;
        p.name = table.string("name");
        for (const ProbeSettings& other : s.probes) {
            if (other.name == p.name) {
                table.fail("name", "probe names must be unique");
            }
        }
        const std::string type = table.choice("type", {"point", "reaction", "energy"});
        if (type == "point") {
            p.type = ProbeSettings::Type::point;
            p.position = table.vector("position");
        } else if (type == "reaction") {
            p.type = ProbeSettings::Type::reaction;
            p.box = read_box(table);
        } else {
            p.type = ProbeSettings::Type::energy;
        }
        s.probes.push_back(std::move(p));
    }
}

} // namespace

FemSettings read_fem_settings(const core::ConfigTable& solid) {
    static_assert(core::kDim == 2, "the finite-element solid is two-dimensional (FSI_DIM = 2)");
    FemSettings s;
    solid.string_or("program", "fem_solid"); // the run script's choice of program
    s.plane = solid.choice_or("plane", "strain", {"strain", "stress"}) == "stress"
                  ? PlaneModel::plane_stress
                  : PlaneModel::plane_strain;
    s.body_acceleration = solid.vector_or("body_acceleration", Vec::Zero());
    s.material = read_material(solid);
    read_discretisation(solid, s);

    const std::vector<core::ConfigTable> bodies = solid.tables("body");
    if (bodies.empty()) {
        solid.fail("body", "at least one [[solid.body]] box (lower, upper) is required");
    }
    for (const core::ConfigTable& body : bodies) {
        s.bodies.push_back({read_box(body), body});
    }
    read_boundaries(solid, s);
    read_loads(solid, s);
    read_probes(solid, s);
    if (const auto coupling = solid.optional_table("coupling")) {
        if (coupling->has("wetted_lower") || coupling->has("wetted_upper")) {
            s.coupling.wetted =
                BoxSettings{coupling->vector("wetted_lower"), coupling->vector("wetted_upper")};
        }
        s.coupling.cell_transfer =
            coupling->choice_or("transfer", "cell", {"cell", "point"}) == "cell";
    }
    return s;
}

} // namespace fsi::fem
