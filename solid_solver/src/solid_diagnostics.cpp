// Diagnostics of the current state of a SolidModel: damage, broken bonds, energies, the
// hourglass indicator, the static residual, ramps and reactions (solid_model.hpp).

#include "fsi/solid/solid_model.hpp"

#include "fsi/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace fsi::solid {

void SolidModel::damage(std::span<double> out) const {
    FSI_ASSERT(out.size() == reference_.size());
    for (Index i = 0; i < size(); ++i) {
        double all = 0.0;
        double intact = 0.0;
        for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
            const double v = volume_[bonds_.neighbour[b]];
            all += v;
            intact += bonds_.intact[b] ? v : 0.0;
        }
        out[i] = all > 0.0 ? 1.0 - intact / all : 0.0;
    }
}

std::size_t SolidModel::broken_bond_count() const {
    std::size_t broken = 0;
    for (Index i = 0; i < size(); ++i) {
        for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
            // Count a pair once: from the lower index, broken in either direction.
            if (bonds_.neighbour[b] > i && !(bonds_.intact[b] && bonds_.intact[bonds_.mirror[b]])) {
                ++broken;
            }
        }
    }
    return broken;
}

SolidEnergies SolidModel::energies() const {
    SolidEnergies e = work_;
    const double G = stabilisation_modulus_;
    e.strain = 0.0;
    e.stabilisation = 0.0;
    e.kinetic = 0.0;
    for (Index i = 0; i < size(); ++i) {
        e.kinetic += 0.5 * mass_[i] * velocity_[i].squaredNorm();
        if (released_[i]) {
            continue;
        }
        e.strain += volume_[i] * energy_density_[i];
        if (G > 0.0) {
            double w = 0.0;
            const Coefficients& C = fit_[i];
            for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
                if (bonds_.intact[b]) {
                    const Vec z = current_[bonds_.neighbour[b]] - current_[i] -
                                  C * taylor_basis(bonds_.xi[b], parameters_.horizon);
                    w += bonds_.weighted_volume[b] * z.squaredNorm();
                }
            }
            e.stabilisation += 0.5 * G * volume_[i] * w;
        }
    }
    e.strain += e.stabilisation;
    return e;
}

double SolidModel::hourglass_indicator() const {
    double non_affine = 0.0;
    double relative = 0.0;
    for (Index i = 0; i < size(); ++i) {
        if (released_[i]) {
            continue;
        }
        const Coefficients& C = fit_[i];
        for (Index b = bonds_.begin(i); b < bonds_.end(i); ++b) {
            if (!bonds_.intact[b]) {
                continue;
            }
            const Vec Y = current_[bonds_.neighbour[b]] - current_[i];
            non_affine += (Y - C * taylor_basis(bonds_.xi[b], parameters_.horizon)).squaredNorm();
            relative += (Y - bonds_.xi[b]).squaredNorm();
        }
    }
    return relative > 0.0 ? std::sqrt(non_affine / relative) : 0.0;
}

double SolidModel::out_of_balance_force() const {
    const Vec& b = parameters_.body_acceleration;
    double sum = 0.0;
    for (Index i = 0; i < size(); ++i) {
        if (mirror_of_[i] != -1 || released_[i]) {
            continue;
        }
        Vec r = internal_force_[i] + load_force_[i] + coupling_force_[i] + mass_[i] * b;
        if (velocity_region_of_[i] >= 0) {
            r = (Vec::Ones() - velocity_regions_[velocity_region_of_[i]].constrained)
                    .cwiseProduct(r);
        }
        sum += r.squaredNorm();
    }
    return std::sqrt(sum);
}

double SolidModel::relative_residual() const {
    double scale = 0.0;
    for (Index i = 0; i < size(); ++i) {
        scale += (load_force_[i] + coupling_force_[i]).squaredNorm();
        if (mirror_of_[i] != -1) {
            scale += internal_force_[i].squaredNorm();
        } else if (velocity_region_of_[i] >= 0) {
            scale += velocity_regions_[velocity_region_of_[i]]
                         .constrained.cwiseProduct(internal_force_[i])
                         .squaredNorm();
        }
    }
    const double r = out_of_balance_force();
    return scale > 0.0 ? r / std::sqrt(scale) : (r > 0.0 ? 1.0 : 0.0);
}

double SolidModel::last_ramp_time() const {
    double t = 0.0;
    for (const Load& load : loads_) {
        t = std::max(t, load.ramp_time);
    }
    for (double r : displacement_ramp_) {
        t = std::max(t, r);
    }
    for (const VelocityRegion& region : velocity_regions_) {
        t = std::max(t, region.ramp_time);
    }
    return t;
}

Vec SolidModel::reaction(std::span<const Index> particles) const {
    Vec sum = Vec::Zero();
    for (Index i : particles) {
        sum -= internal_force_[i] + load_force_[i] + coupling_force_[i];
    }
    return sum;
}

} // namespace fsi::solid
