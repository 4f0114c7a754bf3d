#pragma once
// The NOSB-PD solid as a coupling participant (docs/fsi.md).
//
// Interface band: the solid particles within the fluid kernel support (3 h of the fluid,
// h = 1.2 dx_fluid) of the solid's free surface, i.e. within band_width of a surface particle
// (a particle with fewer than 2 d lattice neighbours at distance <= 1.01 dx). It is described
// once (ids, reference positions, volumes). Each window the adapter sends the positions,
// velocities and accelerations of the band and applies the fluid forces it receives as
// external forces [N/m in 2D], held constant over all substeps of the window (serial scheme:
// the forces of this window; parallel: those of the previous one).
//
// Case keys (all optional), [solid.coupling]:
//   band_width = <m>            default: the band depth the fluid asks for in its ghost
//                               requirements (its kernel support 3 h), forwarded in the Welcome;
//                               the solid never reads [fluid]
//   wetted_lower / wetted_upper only particles inside this box belong to the band (e.g. leave
//                               out a clamped root buried in the tank floor)
//   band = "surface" | "all"    "all": every particle (inside the wetted box) is in the band,
//                               so that a crack can open anywhere and the new faces are still
//                               seen by the fluid. Default: "all" when the solid can fracture
//                               ([solid.failure] with a critical stretch), else "surface".
//                               Particles deeper than the fluid support below the water have
//                               no fluid neighbour and cost only their exchange.
//   contact_lower / contact_upper  optional rigid box (the tank) the solid stays in: after each
//                               step a particle found beyond a face of it is put back on the
//                               face and its outward normal velocity removed (kinematic
//                               contact for pieces broken free; particles that start outside,
//                               e.g. a root buried in the floor, are exempt). Off by default.
//
// Fracture: band membership is fixed at the start. A particle that loses its bonds (released
// by the solid: a free particle under external and body forces only) stays in the band, keeps
// being a ghost of the fluid and keeps receiving its fluid force, so broken-off pieces and the
// faces of a crack are wetted like the original surface.

#include "fsi/core/config.hpp"
#include "fsi/core/output.hpp"
#include "fsi/coupling/solver_adapter.hpp"
#include "fsi/solid/solid_case.hpp"
#include "fsi/solid/solid_snapshot.hpp"

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

namespace fsi::adapters {

using core::Index;

struct SolidCouplingSettings {
    double band_width = 0.0; // [m]; 0: the fluid's band depth (Welcome)
    std::optional<core::Box> wetted_region;
    std::optional<bool> whole_body;       // band = "all" (true) / "surface"; absent: by the failure
    std::optional<core::Box> contact_box; // rigid box the solid is kept in
};

// Kinematic contact with the faces of `box`: every particle of `state` whose reference position
// lies inside the box and whose current position X + u lies beyond a face is put back on that
// face, and its velocity component out of the box is removed. Returns the number of particles
// moved.
Index apply_box_contact(std::span<const core::Vec> reference_positions, const core::Box& box,
                        solid::SolidModel::State& state);

// Band of a model under these settings: every particle (inside the wetted box) if
// whole_body (absent: if the model can fracture), else interface_band of the surface.
std::vector<Index> select_band(const solid::SolidModel& model,
                               const SolidCouplingSettings& settings);

// [solid.coupling] of the [solid] table of a case.
SolidCouplingSettings read_solid_coupling_settings(const core::ConfigTable& solid);

// Surface particles of a lattice body: fewer than 2 d neighbours within 1.01 dx.
std::vector<Index> surface_particles(std::span<const core::Vec> reference_positions, double dx);

// The interface band: particles within band_width (inclusive, up to round-off) of a surface
// particle, optionally restricted to a box. Sorted ascending.
std::vector<Index> interface_band(std::span<const core::Vec> reference_positions, double dx,
                                  double band_width, const std::optional<core::Box>& wetted_region);

class SolidAdapter : public coupling::SolverAdapter {
  public:
    // A given band (tests). output_dir empty: no snapshots/probes.
    SolidAdapter(solid::SolidCase solid_case, std::vector<Index> band,
                 std::filesystem::path output_dir);
    // The band selected in initialize() by these settings, with the band depth the fluid asks
    // for (welcome.ghost_requirements) unless settings.band_width is given.
    SolidAdapter(solid::SolidCase solid_case, SolidCouplingSettings settings,
                 std::filesystem::path output_dir);
    ~SolidAdapter() override;

    coupling::InterfaceDescription describe() override;
    void initialize(const coupling::Welcome& welcome) override;
    void write_interface(coupling::InterfaceData& data) override;
    void read_interface(const coupling::InterfaceData& data, double t_begin,
                        double dt_window) override;
    double stable_time_step() override { return case_.time_step; }
    void advance(double t, double dt) override;
    void write_output(double t) override;
    void write_probes(double t) override;
    void finish(double t) override;
    bool can_checkpoint() const override { return true; }
    void checkpoint() override;
    void restore() override;

    // Coordinated checkpoints (docs/coupling.md "Checkpoint and restart"), as FluidAdapter:
    // <output>/checkpoint/window_<n>.h5 with the model's state, the fluid forces of the window,
    // the contact count and the sizes of probes.csv and solid.h5.
    void enable_checkpoints(std::string resolved_config, bool restart);
    bool can_write_checkpoint() const override { return !output_dir_.empty(); }
    std::string write_checkpoint(const coupling::LoopState& loop) override;
    void keep_checkpoint(std::int64_t window) override;
    coupling::LoopState read_checkpoint(std::int64_t window) override;

    const solid::SolidModel& model() const { return *case_.model; }
    const std::vector<Index>& band() const { return band_; }

  private:
    void select_band_for(const coupling::GhostRequirements& needs);
    solid::SolidCase case_;
    std::vector<Index> band_;
    std::filesystem::path output_dir_;
    std::vector<core::Vec> forces_; // fluid force on each band particle [N/m]
    std::vector<double> pressures_; // fluid pressure at each band particle [Pa]
    std::unique_ptr<core::SnapshotWriter> snapshots_;
    std::unique_ptr<core::ProbeWriter> probe_writer_;
    std::unique_ptr<solid::SolidSnapshot> snapshot_;
    std::vector<double> probe_values_;
    solid::SolidModel::State saved_;
    std::optional<core::Box> contact_box_;
    solid::SolidModel::State contact_state_;
    std::int64_t contact_events_ = 0;
    std::optional<SolidCouplingSettings> settings_; // band chosen in initialize()
    std::vector<std::string> probe_columns_;
    std::string resolved_config_; // stored in checkpoints, compared on a restart
    bool restart_ = false;

  public:
    // Kinematic contact with a rigid box (SolidCouplingSettings::contact_box), after each step.
    void set_contact_box(const core::Box& box) { contact_box_ = box; }
    std::int64_t contact_events() const { return contact_events_; }
};

// solid_solver --coupler ENDPOINT: build the model from the case file exactly as the
// standalone run does, select the band, write config.resolved.toml, take part in the run.
int run_coupled_solid(const core::RunOptions& options);

} // namespace fsi::adapters
