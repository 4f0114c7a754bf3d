#pragma once
// Outputs of the finite-element solid (the project's conventions, README "Every run writes"):
//  - solid_NNNNNN.vtu (deal.II DataOut, the reference mesh with the fields displacement,
//    velocity [vectors], stress [Cauchy, a tensor] and its components stress_xx, stress_yy,
//    stress_xy and von_mises [Pa]; in ParaView "Warp By Vector" on displacement shows the
//    deformed body) and solid.pvd, the time-series index, rewritten after each snapshot;
//  - probes.csv through core::ProbeWriter, columns <probe>.<quantity>:
//      point    -> ux, uy, vx, vy       (FE interpolation at the reference position)
//      reaction -> fx, fy               (force of the supports on the body, constrained nodes
//                                        inside the box)
//      energy   -> strain, kinetic, total, external_work   [J/m]

#include "fsi/fem/elastic_model.hpp"
#include "fsi/fem/point_sampler.hpp"

#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace fsi::fem {

class SnapshotSeries {
  public:
    SnapshotSeries(std::filesystem::path directory, std::string stem);
    // Write the model's current state as the next snapshot and rewrite the .pvd index.
    void write(const ElasticModel& model);
    std::size_t count() const { return records_.size(); }

  private:
    std::filesystem::path directory_;
    std::string stem_;
    std::vector<std::pair<double, std::string>> records_; // time, file name
};

class ProbeSet {
  public:
    // Throws core::ConfigError naming the probe for a point outside the mesh or a reaction
    // box without constrained nodes.
    ProbeSet(const ElasticModel& model, const std::vector<ProbeSettings>& probes);
    std::vector<std::string> columns() const;
    void sample(const ElasticModel& model, std::vector<double>& values) const;

  private:
    std::vector<ProbeSettings> probes_;
    std::unique_ptr<PointSampler> points_;             // one point per point probe, in order
    std::vector<std::vector<DofIndex>> reaction_dofs_; // per reaction probe, in order
};

} // namespace fsi::fem
