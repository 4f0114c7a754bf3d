#pragma once
// Probe time series of the solid (columns "<probe>.<quantity>" of probes.csv), shared by the
// stand-alone run and the coupling adapter. The probes are read from [[solid.probe]] by
// build_solid_case (solid_case.hpp); the quantities are documented in docs/solid.md:
//   point      <name>.ux, .uy, .vx, .vy    displacement and velocity of the particle nearest
//                                          to the requested position [m, m/s]
//   reaction   <name>.fx, .fy              reaction force of the supported region [N/m]
//   energy     <name>.strain, .kinetic, .total, .external_work, .dissipated, .stabilisation
//   damage     <name>.mean, .max, .broken_bonds, .released
//   hourglass  <name>.indicator
//   residual   <name>.relative, .force, .damping

#include "fsi/solid/solid_model.hpp"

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

// CSV column names "<probe>.<quantity>" of the probes, and their current values.
std::vector<std::string> probe_columns(const std::vector<SolidProbe>& probes);
void sample_probes(const std::vector<SolidProbe>& probes, const SolidModel& model,
                   std::vector<double>& values);

} // namespace fsi::solid
