#include "fsi/fluid/fluid_probes.hpp"

#include <algorithm>
#include <limits>

namespace fsi::fluid {

FluidProbes::FluidProbes(std::vector<ProbeSpec> probes, const Box& tank_inner,
                         const WallMotion& motion, bool closed_top)
    : probes_(std::move(probes)), tank_inner_(tank_inner), motion_(motion),
      closed_top_(closed_top) {
    for (const ProbeSpec& probe : probes_) {
        switch (probe.type) {
        case ProbeType::wave_gauge:
            columns_.push_back(probe.name + ".elevation");
            break;
        case ProbeType::pressure:
            columns_.push_back(probe.name + ".pressure");
            break;
        case ProbeType::surge_front:
            columns_.push_back(probe.name + ".x");
            break;
        case ProbeType::column_height:
            columns_.push_back(probe.name + ".height");
            break;
        case ProbeType::kinetic_energy:
            columns_.push_back(probe.name + ".energy");
            break;
        }
    }
    columns_.push_back("diagnostics.shape_fallbacks");
    columns_.push_back("diagnostics.wall_penetration");
    columns_.push_back("diagnostics.wall_guard_events");
    columns_.push_back("diagnostics.wall_guard_depth");
    columns_.push_back("diagnostics.dt");
    columns_.push_back("diagnostics.removed_particles");
}

void FluidProbes::evaluate(const FluidModel& solver, double dt, std::vector<double>& values) const {
    values.clear();
    const double dx = solver.parameters().dx;
    const auto x = solver.positions();
    const Index n = solver.fluid_count();
    const Vec tank_offset = motion_.displacement(solver.time());
    const double lowest = -std::numeric_limits<double>::infinity();
    for (const ProbeSpec& probe : probes_) {
        const Vec offset = probe.tank_frame ? tank_offset : Vec::Zero();
        const double floor = tank_inner_.lower(core::kVertical) + offset(core::kVertical);
        switch (probe.type) {
        case ProbeType::wave_gauge:
        case ProbeType::column_height: {
            const double xg = probe.x + offset(0);
            const double band = probe.type == ProbeType::wave_gauge ? dx : 2.0 * dx;
            double top = lowest;
            for (Index i = 0; i < n; ++i) {
                if (std::abs(x[i](0) - xg) < band) {
                    top = std::max(top, x[i](core::kVertical));
                }
            }
            values.push_back(top == lowest ? floor : top + 0.5 * dx);
            break;
        }
        case ProbeType::surge_front: {
            double front = lowest;
            for (Index i = 0; i < n; ++i) {
                if (x[i](core::kVertical) < floor + 2.0 * dx) {
                    front = std::max(front, x[i](0));
                }
            }
            values.push_back(front == lowest ? tank_inner_.lower(0) + offset(0) : front + 0.5 * dx);
            break;
        }
        case ProbeType::pressure: {
            // Same interpolation as a wall ghost (2-42): Shepard average with the hydrostatic
            // correction, so that a probe on a wall reads the wall pressure.
            const Vec point = probe.position + offset;
            const Vec a = probe.tank_frame ? motion_.acceleration(solver.time()) : Vec::Zero();
            double sum_w = 0.0;
            double sum_pw = 0.0;
            Vec sum_rho_xw = Vec::Zero();
            for (Index i = 0; i < n; ++i) {
                const Vec xpf = x[i] - point;
                const double w = solver.kernel().value_squared(xpf.squaredNorm());
                if (w > 0.0) {
                    sum_w += w;
                    sum_pw += w * solver.pressures()[i];
                    sum_rho_xw += (w * solver.densities()[i]) * xpf;
                }
            }
            values.push_back(
                wall_pressure(sum_pw, sum_rho_xw, sum_w, solver.parameters().gravity, a));
            break;
        }
        case ProbeType::kinetic_energy: {
            double energy = 0.0;
            for (Index i = 0; i < n; ++i) {
                energy += 0.5 * solver.masses()[i] * solver.velocities()[i].squaredNorm();
            }
            values.push_back(energy);
            break;
        }
        }
    }
    values.push_back(static_cast<double>(solver.fallback_count()));
    // Deepest fluid particle beyond the tank's inner faces (the open top excluded) [m].
    double depth = 0.0;
    const Vec lower = tank_inner_.lower + tank_offset;
    const Vec upper = tank_inner_.upper + tank_offset;
    for (Index i = 0; i < n; ++i) {
        for (int d = 0; d < core::kDim; ++d) {
            if (d == 0 && solver.parameters().periodic_x) {
                continue;
            }
            depth = std::max(depth, lower(d) - x[i](d));
            if (d != core::kVertical || closed_top_) {
                depth = std::max(depth, x[i](d) - upper(d));
            }
        }
    }
    values.push_back(depth);
    values.push_back(static_cast<double>(solver.guard_events()));
    values.push_back(solver.guard_depth());
    values.push_back(dt);
    values.push_back(static_cast<double>(solver.removed_count()));
}

} // namespace fsi::fluid
