#include "fsi/fluid/ghost_set.hpp"

#include "fsi/core/error.hpp"

#include <string>

namespace fsi::fluid {

void GhostSet::set_walls(const WallInit& walls, double wall_volume) {
    wall_count = static_cast<Index>(walls.position.size());
    x_ref = walls.position;
    kind.assign(wall_count, walls.moving ? GhostKind::moving_wall : GhostKind::fixed_wall);
    no_slip = walls.no_slip.empty() ? std::vector<std::uint8_t>(wall_count, 0) : walls.no_slip;
    group.assign(wall_count, kWallGroup);
    volume.assign(wall_count, wall_volume);
    v_ref.assign(wall_count, Vec::Zero());
    a_ref.assign(wall_count, Vec::Zero());
}

void GhostSet::add_external(std::span<const Vec> positions, std::span<const double> volumes,
                            bool external_no_slip, double rest_density) {
    if (positions.size() != volumes.size()) {
        throw core::Error("fluid: external ghost positions and volumes differ in count");
    }
    for (std::size_t k = 0; k < positions.size(); ++k) {
        x_ref.push_back(positions[k]);
        v_ref.push_back(Vec::Zero());
        a_ref.push_back(Vec::Zero());
        volume.push_back(volumes[k]);
        kind.push_back(GhostKind::external);
        no_slip.push_back(external_no_slip ? 1 : 0);
        group.push_back(kExternalGroup);
    }
    const Index n = count();
    x = x_ref;
    v.assign(n, Vec::Zero());
    a.assign(n, Vec::Zero());
    visc.assign(n, Vec::Zero());
    reaction.assign(n, Vec::Zero());
    impulse.assign(n, Vec::Zero());
    p.assign(n, 0.0);
    axis.assign(n, Vec::Zero());
    p_plus.assign(n, 0.0);
    p_minus.assign(n, 0.0);
    sigma_plus.assign(n, Mat::Zero());
    sigma_minus.assign(n, Mat::Zero());
    p_over_rho2_plus.assign(n, 0.0);
    p_over_rho2_minus.assign(n, 0.0);
    rho.assign(n, rest_density);
    m.resize(n);
    for (Index s = 0; s < n; ++s) {
        m[s] = rest_density * volume[s];
    }
}

void GhostSet::set_external_state(double time, std::span<const Vec> positions,
                                  std::span<const Vec> velocities,
                                  std::span<const Vec> accelerations) {
    const std::size_t n = static_cast<std::size_t>(external_count());
    if (positions.size() != n || velocities.size() != n || accelerations.size() != n) {
        throw core::Error("fluid: external ghost state has " + std::to_string(positions.size()) +
                          " entries, expected " + std::to_string(n));
    }
    external_time = time;
    for (std::size_t k = 0; k < n; ++k) {
        x_ref[wall_count + k] = positions[k];
        v_ref[wall_count + k] = velocities[k];
        a_ref[wall_count + k] = accelerations[k];
    }
}

void GhostSet::update_kinematics(double t, const WallMotion& motion) {
    const Vec d = motion.displacement(t);
    const Vec u = motion.velocity(t);
    const Vec acceleration = motion.acceleration(t);
    for (Index s = 0; s < wall_count; ++s) {
        if (kind[s] == GhostKind::moving_wall) {
            x[s] = x_ref[s] + d;
            v[s] = u;
            a[s] = acceleration;
        } else {
            x[s] = x_ref[s];
            v[s].setZero();
            a[s].setZero();
        }
    }
    const double tau = t - external_time;
    const Index n = count();
    for (Index s = wall_count; s < n; ++s) {
        x[s] = x_ref[s] + v_ref[s] * tau + 0.5 * tau * tau * a_ref[s];
        v[s] = v_ref[s] + a_ref[s] * tau;
        a[s] = a_ref[s];
    }
}

} // namespace fsi::fluid
