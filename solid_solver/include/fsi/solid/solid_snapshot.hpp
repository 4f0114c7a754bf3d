#pragma once
// Snapshot output of the solid (<output>/solid.h5 + .xmf), shared by the stand-alone run and
// the coupling adapter, so that both files hold the same datasets. Per particle:
//   displacement        [m]
//   velocity            [m/s]
//   stress              Cauchy stress xx, yy, xy in 2D; xx, yy, zz, xy, yz, xz in 3D [Pa]
//   damage              fraction of broken bonds [-]
//   reference_position  [m]
//   released            1 = the particle lost its last usable bonds (a free particle)
//   interface           1 = particle of the coupling interface band (0 in a stand-alone run)
//   fluid_force         fluid force on the particle [N/m in 2D] (0 off the band / stand-alone)
//   fluid_pressure      fluid pressure at the particle [Pa] (0 off the band / stand-alone)
// Row k of every snapshot is particle id k (the model's order).

#include "fsi/core/output.hpp"
#include "fsi/solid/solid_model.hpp"

#include <span>
#include <vector>

namespace fsi::solid {

class SolidSnapshot {
  public:
    // band: the particles of the coupling interface (empty in a stand-alone run).
    explicit SolidSnapshot(const SolidModel& model, std::span<const Index> band = {});
    // forces, pressures: the fluid's, one per band particle (empty: none received yet or a
    // stand-alone run; the fields stay 0).
    void write(core::SnapshotWriter& writer, const SolidModel& model,
               std::span<const Vec> forces = {}, std::span<const double> pressures = {});

  private:
    static constexpr int kStressComponents = kDim == 2 ? 3 : 6;
    std::vector<Index> band_;
    std::vector<core::ParticleId> ids_;
    std::vector<double> displacement_, velocity_, stress_, damage_, reference_, released_,
        interface_, force_, pressure_;
};

} // namespace fsi::solid
