#pragma once
// Cell-linked-list neighbour search, O(N), shared by both solvers (STYLE.md rule 6).
// One search serves fluid-fluid, fluid-ghost and solid-solid pairs: build a CellList over the
// "source" points, then query it with any set of "target" points.
//
// Results are neighbour lists in compressed-row form (CSR): the neighbours of target i are
// indices[offsets[i] .. offsets[i+1]), sorted ascending, so that runs are deterministic.
// Neighbours are the sources with |x_j - x_i| < radius (strict), excluding i itself when the
// target and source sets are the same (exclude_self). Coincident particles (distance 0) are
// neighbours of each other. The distance test is squared_distance(source, target) < radius^2,
// the same expression in the cell list and in the brute-force reference, so that both agree
// bit for bit even for pairs at exactly the radius (regular lattices).
//
// Cost: build is a counting sort of the sources by cell (O(N + cells)); query loops over the
// 5^d grid cells (of half the cell size) around each target, reading positions stored contiguously
// in cell order. The result does not depend on the number of OpenMP threads: each thread gathers
// the lists of a contiguous block of targets into its own buffer, then the blocks are copied to
// their CSR offsets. Buffers live in the NeighbourList, so repeated queries into the same list do
// not allocate once it has reached its size, and concurrent queries into different lists are safe.
//
// Locality: solvers whose particles drift apart in memory as they move can reorder their
// arrays with spatial_order() (or spatial_sort_permutation) every few hundred steps, so that
// particles close in space are close in memory.

#include "fsi/core/error.hpp"
#include "fsi/core/types.hpp"

#include <cstdint>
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

    // Working memory of CellList::query (one buffer per thread block); not part of the result.
    std::vector<std::vector<Index>> scratch;
};

// |a - b|^2, the one distance expression used by every neighbour test.
inline double squared_distance(const Vec& a, const Vec& b) {
    return (a - b).squaredNorm();
}

class CellList {
  public:
    // domain: every source and target must lie inside it, otherwise build()/query throws a
    // SimulationError naming the particle index and its position. cell_size >= search radius.
    // Throws ConfigError for a non-positive/non-finite cell size, an empty or inverted domain,
    // or a domain so large for the cell size that the grid would exceed kMaxCells cells.
    CellList(const Box& domain, double cell_size);

    // Bin the source points (no allocation after the first call with the same size). The
    // CellList keeps a view of `sources`: they must stay alive and unchanged until the next
    // build() for self_query() to be meaningful.
    void build(std::span<const Vec> sources);

    // Neighbour lists of targets among the sources built above. Throws ConfigError when
    // radius is negative, not finite or larger than cell_size(); SimulationError when a
    // target lies outside the domain or is not finite. exclude_self drops source i from the
    // list of target i (use it when the targets are the sources). sort_lists = false leaves
    // each list in the order of the cells visited (still deterministic and independent of the
    // thread count, but not ascending): for sources in an order other than the cell order
    // (e.g. morton_order), where sorting the lists would cost several times the search.
    void query(std::span<const Vec> targets, double radius, bool exclude_self, NeighbourList& out,
               bool sort_lists = true) const;

    // Convenience: self search (targets == sources, exclude_self = true). Visits the targets
    // in cell order, which keeps memory access local even when the input is not sorted.
    void self_query(double radius, NeighbourList& out) const;

    // Permutation that sorts the sources by cell (cell index ascending, then source index):
    // order[k] is the source index of the k-th particle in cell order, so reordering an array
    // as new_a[k] = old_a[order[k]] puts particles close in space close in memory.
    std::vector<Index> spatial_order() const { return sorted_index_; }

    const Box& domain() const { return domain_; }
    double cell_size() const { return cell_size_; }
    Index cell_count() const { return cell_count_; }
    Index source_count() const { return static_cast<Index>(sources_.size()); }

    // Upper bound on the number of cells of one grid (memory guard: 4 bytes per cell).
    static constexpr Index kMaxCells = Index{1} << 27;
    // The grid cells are cell_size / kSubdivision wide and a query visits the (2 kSubdivision
    // + 1)^d cells around the target: with 2, the candidates cover (5/2)^d cell_size^d instead
    // of 3^d cell_size^d, i.e. 30 % fewer distance tests in 2D than plain 3 x 3 cells.
    static constexpr Index kSubdivision = 2;

  private:
    using CellCoords = Eigen::Matrix<Index, kDim, 1>;
    CellCoords cell_coords(const Vec& x) const;
    Index linear_cell(const CellCoords& c) const;
    // Calls visit(begin, end) for the ranges of sorted_position_ covering the (2 kSubdivision +
    // 1)^d cells around cell c (in 2D three ranges: one per row of cells).
    template <class Visitor> void visit_cell_ranges(const CellCoords& c, Visitor&& visit) const;
    // Lists of n targets; target(k) gives {position, own source index or -1, output row}.
    template <class TargetAt>
    void gather(Index n, TargetAt&& target, double radius, NeighbourList& out,
                bool sort_lists = true) const;

    Box domain_;
    double cell_size_;
    Eigen::Matrix<Index, kDim, 1> cells_per_axis_;
    Vec inverse_cell_width_;
    Index cell_count_ = 0;
    std::span<const Vec> sources_;
    std::vector<Index> cell_start_;    // CSR over cells
    std::vector<Index> sorted_index_;  // source indices sorted by cell
    std::vector<Index> cell_of_;       // cell of each source
    std::vector<Vec> sorted_position_; // source positions in cell order (contiguous per cell)
};

// Permutation sorting `positions` by the cells of a grid of `cell_size` over `domain` (see
// CellList::spatial_order). Throws like CellList::build for points outside the domain.
std::vector<Index> spatial_sort_permutation(std::span<const Vec> positions, double cell_size,
                                            const Box& domain);

// Permutation that sorts `positions` along a Z-order (Morton) curve over a grid of cells of
// `cell_size` (or a multiple of it, when the grid would need more than 2^(32/d) cells per
// axis) covering `domain`: order[k] is the index of the k-th point; ties (one cell) keep
// the input order. Unlike the row-major cell order of spatial_order(), whose sweep touches a
// few whole rows of the domain at a time, the points near any point lie in a bounded window
// of the Z-order whatever the size of the set, so pair loops over arrays reordered by it reuse
// the caches at any N. `keys` is working memory (reused: no allocation after the first call
// with the same size). Deterministic (a sort of unique keys). Throws like CellList::build for
// a point outside the domain or not finite, and ConfigError for a bad cell size or domain.
void morton_order(std::span<const Vec> positions, const Box& domain, double cell_size,
                  std::vector<Index>& order, std::vector<std::uint64_t>& keys);

// Reorders `values` in place by a permutation from spatial_order(): afterwards
// values[k] = (old values)[order[k]]. `scratch` is working memory (reused, so that periodic
// reordering inside a time loop does not allocate). Apply the same order to every per-particle
// array of a solver, and remap stored particle indices with inverse_permutation().
template <class T, class Allocator>
void apply_permutation(std::span<const Index> order, std::vector<T, Allocator>& values,
                       std::vector<T, Allocator>& scratch) {
    FSI_ASSERT(order.size() == values.size());
    scratch.resize(values.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
        scratch[k] = values[static_cast<std::size_t>(order[k])];
    }
    values.swap(scratch);
}

// Inverse of a permutation: position[order[k]] = k, i.e. the new index of old particle i.
std::vector<Index> inverse_permutation(std::span<const Index> order);

// Brute-force reference (O(N^2)), used by tests only.
void brute_force_neighbours(std::span<const Vec> targets, std::span<const Vec> sources,
                            double radius, bool exclude_self, NeighbourList& out);

} // namespace fsi::core
