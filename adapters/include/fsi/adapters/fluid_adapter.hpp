#pragma once
// The ULPH fluid as a coupling participant (docs/fsi.md).
//
// The solid's interface band (ids, reference positions, volumes from the Welcome) becomes the
// fluid's external ghost particles, declared once. Each window [t_n, t_n + dt_c]:
//   read_interface:  solid state (x_n, v_n, a_n) of every band particle; inside the window the
//                    ghosts move kinematically, x(t) = x_n + v_n tau + a_n tau^2 / 2,
//                    v(t) = v_n + a_n tau, tau = t - t_n (FluidModel::set_external_state);
//                    their pressure is (2-42) with a_n, their velocity (2-40) no-slip or
//                    free-slip ([fluid.coupling] slip).
//   write_interface: force on each band particle = impulse of the fluid-ghost pair forces over
//                    the window / window length [N/m in 2D]: exactly minus the momentum the
//                    fluid received from the solid, so momentum is conserved to round-off;
//                    and the ghost pressures (2-42) at the last evaluation [Pa].
// Fluid particles initially closer to a band particle than half the mean of the two spacings
// are removed (the solid displaces the water it occupies), and so are wall ghosts that close to
// a band particle (a solid clamped in a wall replaces the wall's ghosts there: one ghost
// lattice, and the wall next to the solid does not take a share of the solid's load).
//
// Case keys (all optional), [fluid.coupling]:
//   slip = "no" | "free"     velocity condition of the solid ghosts (default "no")
//   ghost_acceleration = "solid" | "window_mean" | "none"   see GhostAcceleration (default
//                            "solid"; docs/fsi.md on the stability of short windows)
//   solid_guard = true | false   put fluid particles found inside the solid back out after
//                            every step (FluidParameters::guard_solid; default true); the
//                            events are counted in probes.csv (diagnostics.solid_guard_events)

#include "fsi/core/config.hpp"
#include "fsi/core/output.hpp"
#include "fsi/coupling/solver_adapter.hpp"
#include "fsi/fluid/fluid_case.hpp"
#include "fsi/fluid/fluid_model.hpp"
#include "fsi/fluid/fluid_probes.hpp"
#include "fsi/fluid/fluid_snapshot.hpp"

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

namespace fsi::adapters {

using core::Index;

// Acceleration of the solid ghosts used in (2-42) and in their kinematic motion inside a window.
enum class GhostAcceleration {
    solid,       // the solid's acceleration at the window start, as sent
    window_mean, // (v_n - v_{n-1}) / window: the mean over the last window (smoother)
    none         // zero: ghosts move with constant velocity inside a window
};

struct FluidCouplingSettings {
    bool no_slip = true;    // solid ghosts: no-slip (2-40) or free-slip velocity
    bool one_sided = false; // thin structures: one-sided ghost pressure, no fluid pair across
    GhostAcceleration acceleration = GhostAcceleration::solid;
    bool solid_guard = true; // fluid particles inside the solid are put back out
};

// [fluid.coupling] of a case (may be absent: defaults).
FluidCouplingSettings read_fluid_coupling_settings(const core::ConfigTable& fluid);

class FluidAdapter : public coupling::SolverAdapter {
  public:
    // output_dir empty: no snapshots/probes (tests).
    FluidAdapter(fluid::FluidCase scene, FluidCouplingSettings settings,
                 std::filesystem::path output_dir);
    ~FluidAdapter() override;

    coupling::InterfaceDescription describe() override { return {}; }
    // What the fluid needs of the solid's sample points: its spacing dx, its kernel support
    // 3 h (the depth of the band of ghosts), and its lattice (the tank's particle sites,
    // tank_inner.lower + (i + 1/2) dx).
    coupling::GhostRequirements ghost_requirements() override;
    // Potential energy of the water above the lowest point of the tank plus its kinetic
    // energy at the start [J/m] (coupling::available_energy); 0 (unknown) with moving walls.
    double available_energy() override;
    void initialize(const coupling::Welcome& welcome) override;
    void write_interface(coupling::InterfaceData& data) override;
    void read_interface(const coupling::InterfaceData& data, double t_begin,
                        double dt_window) override;
    double stable_time_step() override;
    void advance(double t, double dt) override;
    void write_output(double t) override;
    void write_probes(double t) override;
    void finish(double t) override;

    // Coordinated checkpoints (docs/coupling.md "Checkpoint and restart"): with an output
    // directory, into <output>/checkpoint/window_<n>.h5 -- the solver's state, this adapter's
    // window bookkeeping, the sizes of probes.csv and fluid.h5 -- with `resolved_config`,
    // which a restart compares. restart: continue from the checkpoint the Welcome names.
    void enable_checkpoints(std::string resolved_config, bool restart);
    bool can_write_checkpoint() const override { return !output_dir_.empty(); }
    std::string write_checkpoint(const coupling::LoopState& loop) override;
    void keep_checkpoint(std::int64_t window) override;
    coupling::LoopState read_checkpoint(std::int64_t window) override;

    // The solver (valid after initialize).
    const fluid::FluidModel& solver() const { return *solver_; }
    // Fluid particles removed because they overlapped the solid band.
    Index removed_fluid_particles() const { return removed_; }
    // Wall ghosts removed because the solid replaces the wall there.
    Index removed_wall_ghosts() const { return removed_walls_; }

  private:
    fluid::FluidCase scene_;
    FluidCouplingSettings settings_;
    std::filesystem::path output_dir_;
    std::unique_ptr<fluid::FluidModel> solver_;
    std::unique_ptr<fluid::FluidProbes> probes_;
    std::unique_ptr<core::SnapshotWriter> snapshots_;
    std::unique_ptr<core::ProbeWriter> probe_writer_;
    std::unique_ptr<fluid::FluidSnapshot> snapshot_;
    std::vector<double> probe_values_;
    Index removed_ = 0;
    Index removed_walls_ = 0;
    double window_duration_ = 0.0; // time advanced since the last read_interface [s]
    double last_dt_ = 0.0;
    std::vector<core::Vec> acceleration_;  // ghost accelerations handed to the solver
    std::vector<core::Vec> last_velocity_; // solid velocities of the previous window start
    double last_window_start_ = 0.0;
    bool have_last_velocity_ = false;
    std::vector<std::string> probe_columns_;
    std::string resolved_config_; // stored in checkpoints, compared on a restart
    bool restart_ = false;
    template <class Archive> void archive_window_state(Archive& a);
};

// fluid_solver --coupler ENDPOINT: build the scene from the case file exactly as the
// standalone run does, write config.resolved.toml, and take part in the coupled run.
// Returns the exit code (0); throws core::ConfigError / core::Error like run_fluid_case.
int run_coupled_fluid(const core::RunOptions& options);

} // namespace fsi::adapters
