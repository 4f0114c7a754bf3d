#include "fsi/solid/bond_family.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/neighbour_search.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace fsi::solid {

double influence_weight(Influence influence, double distance, double horizon) {
    switch (influence) {
    case Influence::constant:
        return 1.0;
    case Influence::gaussian: {
        const double s = 2.0 * distance / horizon;
        return std::exp(-s * s);
    }
    }
    return 1.0;
}

BondFamily build_bond_family(std::span<const Vec> X, std::span<const double> volumes,
                             double horizon, Influence influence) {
    FSI_ASSERT(X.size() == volumes.size());
    BondFamily bonds;
    const Index n = static_cast<Index>(X.size());
    if (n == 0) {
        bonds.offsets.assign(1, 0);
        return bonds;
    }
    core::Box domain;
    domain.lower = X[0];
    domain.upper = X[0];
    for (const Vec& x : X) {
        domain.lower = domain.lower.cwiseMin(x);
        domain.upper = domain.upper.cwiseMax(x);
    }
    domain.lower.array() -= horizon;
    domain.upper.array() += horizon;
    core::CellList cells(domain, horizon);
    cells.build(X);
    core::NeighbourList list;
    cells.self_query(horizon, list);

    bonds.offsets.assign(list.offsets.begin(), list.offsets.end());
    const std::size_t m = list.indices.size();
    bonds.neighbour.assign(list.indices.begin(), list.indices.end());
    bonds.xi.resize(m);
    bonds.weighted_volume.resize(m);
    bonds.intact.assign(m, 1);
    bonds.mirror.assign(m, -1);
    for (Index i = 0; i < n; ++i) {
        if (bonds.end(i) - bonds.begin(i) < kDim) {
            std::ostringstream message;
            message << "solid particle " << i << " at (" << X[i].transpose() << ") has only "
                    << bonds.end(i) - bonds.begin(i) << " neighbours within the horizon " << horizon
                    << " m: increase the horizon or refine the body";
            throw core::ConfigError(message.str());
        }
        for (Index b = bonds.begin(i); b < bonds.end(i); ++b) {
            const Index j = bonds.neighbour[b];
            bonds.xi[b] = X[j] - X[i];
            bonds.weighted_volume[b] =
                influence_weight(influence, bonds.xi[b].norm(), horizon) * volumes[j];
        }
    }
    // Mirror bonds: neighbour lists are sorted ascending, so a binary search finds i in J's row.
    for (Index i = 0; i < n; ++i) {
        for (Index b = bonds.begin(i); b < bonds.end(i); ++b) {
            const Index j = bonds.neighbour[b];
            const auto first = bonds.neighbour.begin() + bonds.begin(j);
            const auto last = bonds.neighbour.begin() + bonds.end(j);
            const auto it = std::lower_bound(first, last, i);
            FSI_ASSERT(it != last && *it == i);
            bonds.mirror[b] = static_cast<Index>(it - bonds.neighbour.begin());
        }
    }
    return bonds;
}

namespace {
double cross2(const Vec& a, const Vec& b) {
    return a[0] * b[1] - a[1] * b[0];
}

// Proper intersection of segments [p, p + r] and [q, q + s] (2D).
bool segments_intersect(const Vec& p, const Vec& r, const Vec& q, const Vec& s) {
    const double denom = cross2(r, s);
    if (std::abs(denom) < 1e-300) {
        return false;
    }
    const Vec qp = q - p;
    const double t = cross2(qp, s) / denom;
    const double u = cross2(qp, r) / denom;
    return t >= 0.0 && t <= 1.0 && u >= 0.0 && u <= 1.0;
}
} // namespace

std::size_t break_bonds_crossing(BondFamily& bonds, std::span<const Vec> X, const Vec& a,
                                 const Vec& b) {
    if constexpr (kDim != 2) {
        throw core::ConfigError("pre-notches (segments) are implemented for 2D builds only");
    }
    std::size_t broken = 0;
    for (Index i = 0; i < bonds.size(); ++i) {
        for (Index k = bonds.begin(i); k < bonds.end(i); ++k) {
            if (bonds.intact[k] && segments_intersect(X[i], bonds.xi[k], a, b - a)) {
                bonds.intact[k] = 0;
                ++broken;
            }
        }
    }
    return broken;
}

Mat shape_tensor(const BondFamily& bonds, Index i) {
    Mat K = Mat::Zero();
    for (Index b = bonds.begin(i); b < bonds.end(i); ++b) {
        if (bonds.intact[b]) {
            K.noalias() += bonds.weighted_volume[b] * bonds.xi[b] * bonds.xi[b].transpose();
        }
    }
    return K;
}

Mat deformation_gradient(const BondFamily& bonds, Index i, std::span<const Vec> y,
                         const Mat& K_inverse) {
    Mat N = Mat::Zero();
    const Vec yi = y[i];
    for (Index b = bonds.begin(i); b < bonds.end(i); ++b) {
        if (bonds.intact[b]) {
            const Vec Y = y[bonds.neighbour[b]] - yi;
            N.noalias() += bonds.weighted_volume[b] * Y * bonds.xi[b].transpose();
        }
    }
    return N * K_inverse;
}

bool shape_tensor_usable(const Mat& K, Index intact_bonds, double min_conditioning) {
    if (intact_bonds < kDim) {
        return false;
    }
    const double mean = K.trace() / kDim;
    if (!(mean > 0.0)) {
        return false;
    }
    const double normalised = K.determinant() / std::pow(mean, kDim);
    return std::isfinite(normalised) && normalised > min_conditioning;
}

} // namespace fsi::solid
