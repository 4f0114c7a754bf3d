#pragma once
// Case-file front end of the solid solver: builds a SolidModel from the [solid] table of a
// case file (geometry, material, stabilisation, damping, failure, boundary conditions, loads,
// initial velocity, probes), samples the probes, and runs a stand-alone solid case.
// The keys are documented in docs/solid.md; every value is range-checked by the core reader.

#include "fsi/core/config.hpp"
#include "fsi/solid/solid_model.hpp"

#include <memory>
#include <string>
#include <vector>

namespace fsi::solid {

struct SolidProbe {
    enum class Type { point, reaction, energy, damage, hourglass, residual };
    Type type = Type::point;
    std::string name;
    Index particle = -1;          // point: particle nearest to the requested position
    std::vector<Index> particles; // reaction: the supported region
};

struct SolidScene {
    std::unique_ptr<SolidModel> model;
    double time_step = 0.0;          // [s] used by the run
    double critical_time_step = 0.0; // [s] stability estimate
    std::vector<SolidProbe> probes;
    std::size_t notch_bonds = 0; // bonds broken by pre-notches
    // [solid.damping] tolerance: a stand-alone run stops once the relative residual is below
    // it after the last ramp (0 = run to t_end).
    double residual_tolerance = 0.0;
};

// Read the [solid] table (and everything below it) and build the model. Throws
// core::ConfigError naming file, key and value for every bad input (including a fixed time
// step above the stability limit).
SolidScene build_solid_scene(const core::ConfigTable& solid);
// Puts a body's lattice points in Z-order (core::morton_order over cells of dx, bounding box
// of the points): what build_solid_scene does with a case's body before its bonds are built.
void z_order_body(std::vector<Vec>& points, double dx);

// CSV column names "<probe>.<quantity>" of the probes, and their current values.
std::vector<std::string> probe_columns(const std::vector<SolidProbe>& probes);
void sample_probes(const std::vector<SolidProbe>& probes, const SolidModel& model,
                   std::vector<double>& values);

struct SolidRunSummary {
    std::int64_t steps = 0;
    double time = 0.0;
    Index particles = 0;
    double wall_seconds = 0.0;
    std::string line() const;
};

// Stand-alone run: load the case, build, write config.resolved.toml, snapshots
// (<output>/solid.h5 + .xmf), probes.csv.
SolidRunSummary run_solid_case(const core::RunOptions& options);

// main() of the solid_solver program: exit 0 on success, 2 for a bad case file or command
// line (core::ConfigError), 1 for any other error.
int solid_solver_main(int argc, char** argv);

} // namespace fsi::solid
