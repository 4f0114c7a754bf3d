#pragma once
// The finite-element solid as a coupling participant (docs/coupling.md §7, docs/fem_solid.md
// §5): implements fsi::coupling::SolverAdapter over an ElasticModel.
//
//  - initialize(): the fluid's ghost requirements (spacing, band depth, lattice origin) from
//    the Welcome; the model starts at welcome.t_begin.
//  - describe(): sample points on the fluid's lattice in the band (interface_band.hpp), each
//    located once in the mesh (PointSampler).
//  - write_interface(): x = X + u(X), v(X), a(X) by the shape functions.
//  - read_interface(): nodal forces f_i = sum_s N_i(X_s) f_s, held over the window.
//  - stable_time_step(): [solid.fem] time_step, or (time_step = 0, or static) the whole window
//    in one step. A static case solves the equilibrium under each window's forces.
//  - checkpoint()/restore(): the state at a window start.

#include "fsi/core/config.hpp"
#include "fsi/core/output.hpp"
#include "fsi/coupling/solver_adapter.hpp"
#include "fsi/fem/elastic_model.hpp"
#include "fsi/fem/fem_case.hpp"
#include "fsi/fem/fem_output.hpp"
#include "fsi/fem/point_sampler.hpp"

#include <filesystem>
#include <memory>
#include <vector>

namespace fsi::fem {

class FemSolidAdapter : public coupling::SolverAdapter {
  public:
    FemSolidAdapter(const FemSettings& settings, const std::filesystem::path& output_dir);

    void initialize(const coupling::Welcome& welcome) override;
    coupling::InterfaceDescription describe() override;
    void write_interface(coupling::InterfaceData& data) override;
    void read_interface(const coupling::InterfaceData& data, double t_begin,
                        double dt_window) override;
    double stable_time_step() override;
    void advance(double t, double dt) override;
    void write_output(double t) override;
    void write_probes(double t) override;
    void finish(double t) override;
    bool can_checkpoint() const override { return true; }
    void checkpoint() override { saved_ = model_.state(); }
    void restore() override { model_.restore(saved_); }

    const ElasticModel& model() const { return model_; }
    const PointSampler* sampler() const { return sampler_.get(); }

  private:
    FemSettings settings_;
    ElasticModel model_;
    ProbeSet probes_;
    SnapshotSeries snapshots_;
    core::ProbeWriter probe_writer_;
    coupling::GhostRequirements requirements_;
    std::unique_ptr<PointSampler> sampler_;
    std::vector<Vec> reference_, forces_, values_;
    std::vector<double> probe_values_;
    dealii::Vector<double> nodal_force_;
    ElasticModel::State saved_;
    double last_output_ = -1.0;
};

// The coupled run of `fem_solid --coupler ENDPOINT`: throws on failure (after the Abort).
void run_coupled_fem(const core::RunOptions& options);

} // namespace fsi::fem
