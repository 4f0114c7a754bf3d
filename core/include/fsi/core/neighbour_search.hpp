#pragma once
// Cell-linked-list neighbour search, O(N), shared by both solvers (STYLE.md rule 6).
// One search serves fluid-fluid, fluid-ghost and solid-solid pairs: build a CellList over the
// "source" points, then query it with any set of "target" points.
//
// Results are neighbour lists in compressed-row form (CSR): the neighbours of target i are
// indices[offsets[i] .. offsets[i+1]), sorted ascending, so that runs are deterministic.
// Neighbours are the sources with |x_j - x_i| < radius (strict), excluding i itself when the
// target and source sets are the same (exclude_self). Coincident particles (distance 0) are
// neighbours of each other.

#include "fsi/core/types.hpp"

#include <span>
#include <vector>

namespace fsi::core {

struct NeighbourList {
    std::vector<Index> offsets; // size n_targets + 1
    std::vector<Index> indices; // source indices
    Index count(Index i) const { return offsets[i + 1] - offsets[i]; }
    std::span<const Index> of(Index i) const {
        return {indices.data() + offsets[i], static_cast<std::size_t>(count(i))};
    }
    std::size_t pair_count() const { return indices.size(); }
};

class CellList {
public:
    // domain: every source and target must lie inside it, otherwise build()/query throws a
    // SimulationError naming the particle index and its position. cell_size >= search radius.
    CellList(const Box& domain, double cell_size);

    // Bin the source points (no allocation after the first call with the same size).
    void build(std::span<const Vec> sources);

    // Neighbour lists of targets among the sources built above.
    void query(std::span<const Vec> targets, double radius, bool exclude_self,
               NeighbourList& out) const;

    // Convenience: self search (targets == sources, exclude_self = true).
    void self_query(double radius, NeighbourList& out) const;

    const Box& domain() const { return domain_; }
    double cell_size() const { return cell_size_; }

private:
    Box domain_;
    double cell_size_;
    Eigen::Matrix<Index, kDim, 1> cells_per_axis_;
    std::span<const Vec> sources_;
    std::vector<Index> cell_start_;   // CSR over cells
    std::vector<Index> sorted_index_; // source indices sorted by cell
    std::vector<Index> cell_of_;      // cell of each source
};

// Brute-force reference (O(N^2)), used by tests only.
void brute_force_neighbours(std::span<const Vec> targets, std::span<const Vec> sources,
                            double radius, bool exclude_self, NeighbourList& out);

} // namespace fsi::core
