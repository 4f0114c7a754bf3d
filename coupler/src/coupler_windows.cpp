// The window loop of the explicit schemes (serial, parallel), the checks of each Advanced and
// the stops of the interface monitors (coupler_impl.hpp, docs/coupling.md).

#include "coupler_impl.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace fsi::coupler {

// Interface measure / bound (NaN when the fluid announced no bound).
double Coupler::Impl::energy_ratio() const {
    return energy_bound > 0.0 ? energy.measure() / energy_bound
                              : std::numeric_limits<double>::quiet_NaN();
}

// After window n: stop the run if the interface created more energy than the case holds.
void Coupler::Impl::check_energy(std::int64_t n) const {
    if (!settings.energy_check || !coupling::interface_energy_exceeded(
                                      energy.measure(), energy_bound, settings.energy_factor)) {
        return;
    }
    std::ostringstream what;
    what << std::setprecision(4) << "coupler: interface energy in window " << n
         << " (t = " << schedule.end(n) << " s): work on the solid " << energy.solid_work() << " "
         << kEnergyUnit << ", of the fluid " << energy.fluid_work() << " " << kEnergyUnit
         << ", created by the interface " << energy.created() << " " << kEnergyUnit
         << "; max(work on the solid, created) = " << energy_ratio()
         << " x the energy the fluid can supply (" << energy_bound << " " << kEnergyUnit
         << ") exceeds coupling.energy_factor = " << settings.energy_factor
         << ": explicit coupling unstable - reduce coupling.window"
         << (settings.scheme == coupling::Scheme::parallel_explicit
                 ? " or use scheme = \"serial\""
                 : " (below the added-mass limit no window is stable: a heavier solid or an "
                   "implicit scheme is needed)")
         << "; coupling.energy_check = false runs on regardless";
    throw CouplingError(what.str());
}

// After window n: stop the run if the interface residual has grown while alternating
// for coupling.residual_windows windows (the added-mass mode).
void Coupler::Impl::check_residual(std::int64_t n) const {
    const double factor = residual.amplification();
    if (!settings.residual_check || !(factor > settings.residual_growth)) {
        return;
    }
    std::ostringstream what;
    what << std::setprecision(4) << "coupler: interface residual in window " << n
         << " (t = " << schedule.end(n) << " s): the residual between the solid's motion and "
         << "the fluid's prediction of it (" << residual.residual()
         << " m) has flipped direction in each of the last " << residual.estimate().windows()
         << " windows and grown by a factor of " << factor
         << " per window (geometric mean), above coupling.residual_growth = "
         << settings.residual_growth
         << ": added-mass instability of the explicit coupling - reduce coupling.window"
         << (settings.scheme == coupling::Scheme::parallel_explicit
                 ? " or use scheme = \"serial\""
                 : " (below the added-mass limit no window is stable: a heavier solid or an "
                   "implicit scheme is needed)")
         << "; coupling.residual_check = false runs on regardless";
    throw CouplingError(what.str());
}

// Wait for `role`'s Advanced of window `window_index`.
Advanced Coupler::Impl::receive_advanced(Role role, std::int64_t window_index) {
    return check_advanced(role, receive_from(role, window_index, "its Advanced"), window_index);
}

Advanced Coupler::Impl::check_advanced(Role role, Envelope envelope, std::int64_t window_index) {
    Peer& p = peer(role);
    auto* advanced = std::get_if<Advanced>(&envelope.body);
    if (advanced == nullptr || envelope.window != window_index) {
        throw CouplingError("coupler: protocol error: expected Advanced of window " +
                            std::to_string(window_index) + " from " + p.name + ", got " +
                            std::string(coupling::body_name(envelope.body)) + " of window " +
                            std::to_string(envelope.window));
    }
    if (window_index > 0) {
        // Both sides land on the window end exactly (equal substeps); allow round-off.
        const double t_expected = schedule.end(window_index);
        if (std::abs(advanced->t - t_expected) > 1e-9 * schedule.size(window_index)) {
            std::ostringstream what;
            what << std::setprecision(17) << "coupler: " << p.name << " reports t = " << advanced->t
                 << " s at the end of window " << window_index << ", expected t = " << t_expected
                 << " s";
            throw CouplingError(what.str());
        }
    }
    const std::size_t n = solid_interface.size();
    const coupling::InterfaceData& data = advanced->data;
    auto require = [&](std::size_t size, std::string_view field) {
        if (size != n) {
            throw CouplingError("coupler: " + p.name + " sent " + std::to_string(size) + " " +
                                std::string(field) + " in window " + std::to_string(window_index) +
                                ", the interface has " + std::to_string(n) + " particles");
        }
    };
    if (role == Role::solid) {
        require(data.positions.size(), "positions");
        require(data.velocities.size(), "velocities");
        require(data.accelerations.size(), "accelerations");
    } else {
        require(data.forces.size(), "forces");
        if (!data.pressures.empty()) {
            require(data.pressures.size(), "pressures");
        }
    }
    return std::move(*advanced);
}

CouplerSummary Coupler::Impl::run_windows() {
    CouplerSummary summary = restored_summary;
    check_checkpoint_support();
    // Initial data (window 0): solid state and fluid forces at t_begin; on a restart the
    // data of the restored window, the monitors coming from the checkpoint.
    Advanced fluid = receive_advanced(Role::fluid, restart_window);
    Advanced solid = receive_advanced(Role::solid, restart_window);
    if (restart_window == 0) {
        energy.start(solid.data, fluid.data);
        residual.start(solid.data);
    } else {
        continue_windows_csv();
    }
    core::Progress progress("coupler", settings.t_end, options.quiet);
    const Clock::time_point started = Clock::now();
    const bool serial = settings.scheme == coupling::Scheme::serial_explicit;
    for (std::int64_t n = restart_window + 1; n <= schedule.count(); ++n) {
        window = n;
        const Clock::time_point window_started = Clock::now();
        const double t_begin = schedule.begin(n);
        const double dt = schedule.size(n);
        if (serial) {
            send(Role::fluid, n, AdvanceRequest{t_begin, dt, std::move(solid.data)});
            fluid = receive_advanced(Role::fluid, n);
            send(Role::solid, n, AdvanceRequest{t_begin, dt, fluid.data});
            solid = receive_advanced(Role::solid, n);
        } else {
            send(Role::fluid, n, AdvanceRequest{t_begin, dt, std::move(solid.data)});
            send(Role::solid, n, AdvanceRequest{t_begin, dt, std::move(fluid.data)});
            fluid = receive_advanced(Role::fluid, n);
            solid = receive_advanced(Role::solid, n);
        }
        energy.end_window(fluid.data, solid.data, dt);
        residual.end_window(solid.data, dt);
        log_window(n, fluid, solid, seconds_since(window_started));
        check_energy(n);
        check_residual(n);
        summary.max_amplification = std::fmax(summary.max_amplification, residual.amplification());
        summary.max_energy_ratio = std::fmax(summary.max_energy_ratio, energy_ratio());
        summary.windows = n;
        summary.fluid_substeps += fluid.substeps;
        summary.solid_substeps += solid.substeps;
        summary.fluid_wall_seconds += fluid.wall_seconds;
        summary.solid_wall_seconds += solid.wall_seconds;
        summary.critical_compute_seconds += serial
                                                ? fluid.wall_seconds + solid.wall_seconds
                                                : std::max(fluid.wall_seconds, solid.wall_seconds);
        progress.update(schedule.end(n), n);
        if (settings.checkpoint_interval > 0 && n % settings.checkpoint_interval == 0 &&
            n < schedule.count()) {
            summary.wall_seconds = restored_summary.wall_seconds + seconds_since(started);
            write_checkpoint(n, summary);
        }
    }
    for (Role role : {Role::fluid, Role::solid}) {
        send(role, schedule.count(), coupling::Finish{settings.t_end});
    }
    summary.wall_seconds = restored_summary.wall_seconds + seconds_since(started);
    progress.finish(settings.t_end, schedule.count());
    return summary;
}

} // namespace fsi::coupler
