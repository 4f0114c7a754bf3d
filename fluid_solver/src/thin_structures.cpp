#include "fsi/fluid/thin_structures.hpp"

#include "fsi/fluid/ghost_set.hpp"
#include "fsi/fluid/neighbour_cache.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace fsi::fluid {

void ThinStructures::update(NeighbourCache& points, GhostSet& ghosts, Index fluid_count,
                            bool parallel) {
    compute_side_axes(points, ghosts, fluid_count, parallel);
    block_cross_pairs(points, ghosts, fluid_count, parallel);
}

// Side axis of each external ghost: the eigenvector of the smallest eigenvalue of
// sum_J w (x_J - x_s)(x_J - x_s)^T over its external-ghost neighbours, i.e. the thin direction
// of the solid around it (the normal of a plate, for surface and inner particles alike). Its
// sign is arbitrary: it only labels the two sides.
void ThinStructures::compute_side_axes(const NeighbourCache& points, GhostSet& ghosts, Index nf,
                                       bool parallel) {
    const Index ng = ghosts.count();
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index s = ghosts.wall_count; s < ng; ++s) {
        const Index i = nf + s;
        Mat spread = Mat::Zero();
        int count = 0;
        for (Index q = points.list.offsets[i]; q < points.list.offsets[i + 1]; ++q) {
            const Index o = points.origin[points.list.indices[q]];
            if (o < nf || ghosts.kind[o - nf] != GhostKind::external ||
                !points.within_support(i, q)) {
                continue;
            }
            const Vec xsj = points.x[points.list.indices[q]] - points.x[i];
            spread += points.weight[q] * (xsj * xsj.transpose());
            ++count;
        }
        if (count < core::kDim) {
            ghosts.axis[s].setZero(); // isolated ghost: no side split
            continue;
        }
        Eigen::SelfAdjointEigenSolver<Mat> eigen;
        eigen.computeDirect(spread);
        ghosts.axis[s] = eigen.eigenvectors().col(0).normalized();
    }
}

// A fluid pair (I, J) is blocked when an external ghost s, a neighbour of I, lies within
// 0.6 of its spacing V_s^(1/d) of the segment I-J with I and J strictly on opposite sides of
// its axis. A segment crossing a lattice row of spacing dx passes within dx/2 of one of its
// points, so no pair crosses a plate of one or more rows. Flags found from either end are made
// symmetric, and a blocked pair gets weight 0 (it drops out of every sum).
void ThinStructures::block_cross_pairs(NeighbourCache& points, const GhostSet& ghosts, Index nf,
                                       bool parallel) {
    constexpr double kBlockRadius = 0.6; // > 1/2: a crossing segment passes within dx/2
    const core::NeighbourList& list = points.list;
    const std::vector<Index>& origin = points.origin;
    const std::vector<Vec>& x = points.x;
    pair_blocked.assign(list.indices.size(), 0);
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index i = 0; i < nf; ++i) {
        const Index begin = list.offsets[i];
        const Index end = list.offsets[i + 1];
        bool near_solid = false;
        for (Index q = begin; q < end && !near_solid; ++q) {
            const Index o = origin[list.indices[q]];
            near_solid = o >= nf && ghosts.kind[o - nf] == GhostKind::external &&
                         points.within_support(i, q);
        }
        if (!near_solid) {
            continue;
        }
        const Vec xi = x[i];
        for (Index q = begin; q < end; ++q) {
            const Index k = list.indices[q];
            if (origin[k] >= nf || !points.within_support(i, q)) {
                continue;
            }
            const Vec xij = x[k] - xi;
            const double length2 = xij.squaredNorm();
            for (Index r = begin; r < end; ++r) {
                const Index ks = list.indices[r];
                const Index o = origin[ks];
                if (o < nf || ghosts.kind[o - nf] != GhostKind::external ||
                    !points.within_support(i, r)) {
                    continue;
                }
                const Vec& n = ghosts.axis[o - nf];
                const Vec xis = x[ks] - xi;
                const double side_i = -xis.dot(n);
                const double side_j = (xij - xis).dot(n);
                if (!((side_i > 0.0 && side_j < 0.0) || (side_i < 0.0 && side_j > 0.0))) {
                    continue;
                }
                const double t = length2 > 0.0 ? std::clamp(xis.dot(xij) / length2, 0.0, 1.0) : 0.0;
                const double radius =
                    kBlockRadius * std::pow(ghosts.volume[o - nf], 1.0 / core::kDim);
                if ((t * xij - xis).squaredNorm() < radius * radius) {
                    pair_blocked[q] = 1;
                    break;
                }
            }
        }
    }
    Index blocked = 0;
    for (Index i = 0; i < nf; ++i) {
        for (Index q = list.offsets[i]; q < list.offsets[i + 1]; ++q) {
            if (!pair_blocked[q]) {
                continue;
            }
            const Index j = origin[list.indices[q]];
            for (Index r = list.offsets[j]; r < list.offsets[j + 1]; ++r) {
                if (origin[list.indices[r]] == i) {
                    pair_blocked[r] = 1;
                }
            }
        }
    }
    for (Index i = 0; i < nf; ++i) {
        for (Index q = list.offsets[i]; q < list.offsets[i + 1]; ++q) {
            if (pair_blocked[q]) {
                points.weight[q] = 0.0;
                ++blocked;
            }
        }
    }
    blocked_pairs = blocked / 2;
}

} // namespace fsi::fluid
