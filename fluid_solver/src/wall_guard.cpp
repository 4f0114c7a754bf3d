#include "fsi/fluid/wall_guard.hpp"

#include "fsi/fluid/fluid_particles.hpp"

#include <algorithm>

namespace fsi::fluid {

void WallGuard::apply(FluidParticles& particles, const FluidParameters& parameters,
                      const WallMotion& motion, double t) {
    if (!parameters.guard_walls) {
        return;
    }
    const Vec offset = motion.displacement(t);
    const Vec wall_velocity = motion.velocity(t);
    const Vec lower = parameters.guard_box.lower + offset;
    const Vec upper = parameters.guard_box.upper + offset;
    const Index n = particles.count();
    for (Index i = 0; i < n; ++i) {
        Vec& x = particles.x[i];
        Vec& v = particles.v[i];
        for (int d = 0; d < core::kDim; ++d) {
            if (d == 0 && parameters.periodic_x) {
                continue;
            }
            if (x(d) < lower(d)) {
                depth = std::max(depth, lower(d) - x(d));
                x(d) = 2.0 * lower(d) - x(d);
                v(d) = wall_velocity(d);
                ++events;
            } else if ((d != core::kVertical || parameters.guard_top) && x(d) > upper(d)) {
                depth = std::max(depth, x(d) - upper(d));
                x(d) = 2.0 * upper(d) - x(d);
                v(d) = wall_velocity(d);
                ++events;
            }
        }
    }
}

} // namespace fsi::fluid
