#include "fsi/coupling/interface_energy.hpp"

#include <algorithm>
#include <limits>
#include <string>

namespace fsi::coupling {

using core::Vec;

double displacement_work(std::span<const Vec> forces, std::span<const Vec> x_begin,
                         std::span<const Vec> x_end) {
    FSI_ASSERT(forces.size() == x_begin.size() && forces.size() == x_end.size());
    double work = 0.0;
    for (std::size_t i = 0; i < forces.size(); ++i) { // fixed order: deterministic
        work += forces[i].dot(x_end[i] - x_begin[i]);
    }
    return work;
}

double predicted_work(std::span<const Vec> forces, std::span<const Vec> velocities,
                      std::span<const Vec> accelerations, double dt) {
    FSI_ASSERT(forces.size() == velocities.size() && forces.size() == accelerations.size());
    double work = 0.0;
    for (std::size_t i = 0; i < forces.size(); ++i) {
        work += forces[i].dot(velocities[i] * dt + 0.5 * dt * dt * accelerations[i]);
    }
    return work;
}

double available_energy(std::span<const Vec> x, std::span<const Vec> v, std::span<const double> m,
                        const Vec& g, const core::Box& domain) {
    FSI_ASSERT(x.size() == m.size() && (v.empty() || v.size() == x.size()));
    // Lowest potential height -g . x over the domain's corners (and the particles).
    double lowest = std::numeric_limits<double>::infinity();
    for (unsigned corner = 0; corner < (1u << core::kDim); ++corner) {
        Vec c;
        for (int d = 0; d < core::kDim; ++d) {
            c[d] = ((corner >> d) & 1u) != 0 ? domain.upper[d] : domain.lower[d];
        }
        lowest = std::min(lowest, -g.dot(c));
    }
    for (const Vec& xi : x) {
        lowest = std::min(lowest, -g.dot(xi));
    }
    double energy = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        energy += m[i] * (-g.dot(x[i]) - lowest);
        if (!v.empty()) {
            energy += 0.5 * m[i] * v[i].squaredNorm();
        }
    }
    return energy;
}

bool interface_energy_exceeded(double measure, double bound, double factor) {
    return bound > 0.0 && measure > factor * bound;
}

void InterfaceEnergyMonitor::start(const InterfaceData& solid, const InterfaceData& fluid) {
    x_ = solid.positions;
    v_ = solid.velocities;
    a_ = solid.accelerations;
    force_ = fluid.forces;
    solid_work_ = 0.0;
    fluid_work_ = 0.0;
}

void InterfaceEnergyMonitor::end_window(const InterfaceData& fluid, const InterfaceData& solid,
                                        double dt) {
    const std::size_t n = x_.size();
    if (fluid.forces.size() != n || solid.positions.size() != n || solid.velocities.size() != n ||
        solid.accelerations.size() != n) {
        throw CouplingError("interface energy: the interface data of a window does not have the "
                            "size of the initial data (" +
                            std::to_string(n) + " particles)");
    }
    const std::span<const Vec> applied =
        scheme_ == Scheme::serial_explicit ? std::span<const Vec>(fluid.forces) : force_;
    solid_work_ += displacement_work(applied, x_, solid.positions);
    fluid_work_ += predicted_work(fluid.forces, v_, a_, dt);
    // Same sizes every window: these copies reuse the buffers.
    std::copy(solid.positions.begin(), solid.positions.end(), x_.begin());
    std::copy(solid.velocities.begin(), solid.velocities.end(), v_.begin());
    std::copy(solid.accelerations.begin(), solid.accelerations.end(), a_.begin());
    std::copy(fluid.forces.begin(), fluid.forces.end(), force_.begin());
}

double InterfaceEnergyMonitor::measure() const {
    return std::max(solid_work(), created());
}

} // namespace fsi::coupling
