#pragma once
// Inputs of the finite-element solid: everything a case file says about it, validated, as
// plain values (no deal.II types, so that the case reader compiles fast and is tested alone).
//
// Case keys (docs/fem_solid.md has the full table; shared spellings with the NOSB-PD solid):
//   [solid]            program (ignored here: the run script's choice), plane = "strain" |
//                      "stress", body_acceleration = [gx, gy] [m/s^2]
//   [solid.fem]        degree = 1 | 2, element_size [m], analysis = "dynamic" | "static",
//                      time_integrator = "newmark" | "generalized_alpha", rho_infinity,
//                      time_step [s] (0: one step per coupling window), tolerance,
//                      max_iterations, load_steps (static)
//   [solid.material]   model = "linear_elastic" | "saint_venant_kirchhoff", density,
//                      youngs_modulus, poisson_ratio
//   [[solid.body]]     lower, upper: boxes meshed with quadrilaterals and merged
//   [[solid.boundary]] type = "clamp" | "displacement", lower, upper (the nodes inside),
//                      ux, uy (displacement: polynomial triples [c, i, j] of c x^i y^j),
//                      ramp_time [s]
//   [[solid.load]]     type = "edge": lower, upper, outer_face = "+x" | "-x" | "+y" | "-y",
//                      force = total [N/m], distribution = "uniform" | "parabolic",
//                      ramp_time; type = "point": position, force, ramp_time
//   [[solid.probe]]    name, type = "point" (position) | "reaction" (lower, upper) | "energy"
//   [solid.coupling]   wetted_lower, wetted_upper (coupled runs: the wetted part of the band),
//                      transfer = "cell" | "point"

#include "fsi/core/config.hpp"
#include "fsi/core/types.hpp"

#include <optional>
#include <string>
#include <vector>

namespace fsi::fem {

using core::Vec;

enum class MaterialModel { linear_elastic, saint_venant_kirchhoff };
enum class PlaneModel { plane_strain, plane_stress };
enum class Analysis { dynamic, statics };
enum class TimeIntegrator { newmark, generalized_alpha };

struct MaterialSettings {
    MaterialModel model = MaterialModel::linear_elastic;
    double density = 0.0;        // [kg/m^3]
    double youngs_modulus = 0.0; // [Pa]
    double poisson_ratio = 0.0;  // [-]
};

struct BoxSettings {
    Vec lower = Vec::Zero();
    Vec upper = Vec::Zero();
};

struct BodySettings {
    BoxSettings box;
    std::optional<core::ConfigTable> table;
};

// A polynomial sum_k c_k x^i_k y^j_k (the PD solid's "displacement" boundary spelling).
struct Polynomial {
    struct Term {
        double coefficient = 0.0;
        int power_x = 0;
        int power_y = 0;
    };
    std::vector<Term> terms;
    double operator()(const Vec& x) const;
};

struct BoundarySettings {
    enum class Type { clamp, displacement } type = Type::clamp;
    BoxSettings box;
    Polynomial ux, uy;                      // displacement: prescribed u(X) (clamp: zero)
    double ramp_time = 0.0;                 // [s] linear ramp from 0 (0: at once)
    std::optional<core::ConfigTable> table; // where it was read (messages name file:line)
};

struct LoadSettings {
    enum class Type { edge, point } type = Type::edge;
    BoxSettings box;            // edge: faces with their centre inside
    int face_axis = 0;          // edge: outward normal +-e_axis
    double face_sign = 1.0;     //
    bool parabolic = false;     // edge: 1 - (2 (s - s_c) / h)^2 over the box height
    Vec position = Vec::Zero(); // point: nearest node
    Vec force = Vec::Zero();    // total [N per unit thickness]
    double ramp_time = 0.0;     // [s]
    std::optional<core::ConfigTable> table;
};

struct ProbeSettings {
    enum class Type { point, reaction, energy } type = Type::point;
    std::string name;
    Vec position = Vec::Zero(); // point
    BoxSettings box;            // reaction: the constrained nodes inside
    std::optional<core::ConfigTable> table;
};

struct CouplingSettings {
    std::optional<BoxSettings> wetted; // only points inside belong to the interface band
    // "cell": each point stands for its lattice cell ∩ band (point at the centroid, forces
    // spread and kinematics averaged with int N_i over it); "point": N_i(X_s) at the point.
    bool cell_transfer = true;
};

struct FemSettings {
    // [solid]
    PlaneModel plane = PlaneModel::plane_strain;
    Vec body_acceleration = Vec::Zero(); // [m/s^2]
    MaterialSettings material;
    // [solid.fem]: discretisation and solver
    int degree = 2;
    double element_size = 0.0; // [m]
    Analysis analysis = Analysis::dynamic;
    TimeIntegrator integrator = TimeIntegrator::newmark;
    double rho_infinity = 1.0; // generalized-alpha spectral radius at infinite frequency
    double time_step = 0.0;    // [s] 0: as large as the caller asks (one step per window)
    double tolerance = 1e-8;   // Newton: ||residual|| <= tolerance * force scale
    int max_iterations = 25;
    int load_steps = 1; // static: load increments
    // geometry, boundary conditions, loads, outputs
    std::vector<BodySettings> bodies;
    std::vector<BoundarySettings> boundaries;
    std::vector<LoadSettings> loads;
    std::vector<ProbeSettings> probes;
    CouplingSettings coupling;
};

// Throw a ConfigError about `key` of `table` (file:line) or, for settings built in code, with
// the message alone.
[[noreturn]] void fail_setting(const std::optional<core::ConfigTable>& table, std::string_view key,
                               std::string_view what);

// Read and validate [solid] of a case (throws core::ConfigError naming file:line and key).
FemSettings read_fem_settings(const core::ConfigTable& solid);

} // namespace fsi::fem
