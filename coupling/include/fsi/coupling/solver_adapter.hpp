#pragma once
// What a solver implements to take part in a coupled run (docs/coupling.md, "Adapter API").
// The coupled time loop itself is run_coupled() (coupled_run.hpp), written once for all
// solvers: it owns the windows, the substeps inside a window and the output cadence.

#include "fsi/core/time_loop.hpp"
#include "fsi/coupling/messages.hpp"

namespace fsi::coupling {

// The coupled loop's own state at a window end (the time loop's state, with the window):
// stored in a participant's checkpoint beside the solver's state, so that a restarted loop
// continues exactly.
using core::LoopState;

// A solver in a coupled run is a core::Steppable (stable_time_step, advance, write_output,
// write_probes) driven by the same time loop as its stand-alone run, plus the exchange below.
class SolverAdapter : public core::Steppable {
  public:
    ~SolverAdapter() override = default;

    // The fluid: what it needs of the solid's interface (its spacing, kernel support, lattice),
    // sent in Hello and forwarded to the solid in its Welcome. The solid: nothing (default).
    virtual GhostRequirements ghost_requirements() { return {}; }

    // The solid: its interface sample points (the band the fluid sees), reference
    // configuration, placed by welcome.ghost_requirements (docs/coupling.md §7). Called once,
    // after initialize(). The fluid: an empty description (never called).
    virtual InterfaceDescription describe() = 0;

    // The fluid: the most energy it can give the solid, at the start [J; 2D: J/m] -- its
    // potential energy above the lowest point of its domain plus its kinetic energy
    // (fsi::coupling::available_energy). Sent in Hello; the coupler stops a run whose interface
    // creates energy beyond it (docs/coupling.md). 0 = unknown (no check), the default.
    virtual double available_energy() { return 0.0; }

    // Called once after the handshake: the run's settings; for the fluid the solid's interface
    // description in welcome.solid_interface, for the solid the fluid's needs in
    // welcome.ghost_requirements. Size buffers here.
    virtual void initialize(const Welcome& welcome) = 0;

    // Data this side sends, for the window just finished (window 0: the initial state).
    //  solid: positions, velocities, accelerations of the interface particles at time t;
    //  fluid: the force on each solid interface particle averaged over the window (exact
    //         reaction of the fluid-solid pair terms) and its interpolated pressure.
    // `data` keeps its capacity between windows; fill, do not reallocate.
    virtual void write_interface(InterfaceData& data) = 0;

    // Data from the other side for the window [t_begin, t_begin + dt_window] about to run.
    //  fluid: solid state at t_begin (serial) or at the end of the previous window (parallel);
    //         move the solid ghost particles kinematically inside the window;
    //  solid: fluid forces of this window (serial) or of the previous one (parallel).
    virtual void read_interface(const InterfaceData& data, double t_begin, double dt_window) = 0;

    // stable_time_step(), advance(t, dt), write_output(t): core::Steppable. The coupled loop
    // chooses dt <= stable_time_step() so that the substeps end exactly on the window end, and
    // writes snapshots and probe rows at the case's cadence (and at the start and the end).
    void write_probes(double /*t*/) override {}
    // The run is over (t = t_end): flush and close output.
    virtual void finish(double /*t*/) {}

    // Implicit schemes: save the state at a window start / roll back to it. Announced in
    // Hello through can_checkpoint(); the explicit schemes never call them.
    virtual bool can_checkpoint() const { return false; }
    virtual void checkpoint() {}
    virtual void restore() {}

    // Coordinated checkpoints (docs/coupling.md "Checkpoint and restart"), announced in Hello.
    // write_checkpoint: write the whole state at the end of window loop.window (solver,
    // adapter, output positions, `loop`) to one file, complete (renamed) when it returns; the
    // file's path is returned. keep_checkpoint: the checkpoint of `window` is complete, delete
    // the older ones. read_checkpoint (restart; called after initialize(), whose Welcome has
    // restart_window = window, instead of the initial output): restore the state of that file,
    // continue the outputs after it, and return the loop's state. Errors in it are
    // core::ConfigError naming the file.
    virtual bool can_write_checkpoint() const { return false; }
    virtual std::string write_checkpoint(const LoopState& /*loop*/) { return {}; }
    virtual void keep_checkpoint(std::int64_t /*window*/) {}
    virtual LoopState read_checkpoint(std::int64_t /*window*/) { return {}; }
};

} // namespace fsi::coupling
