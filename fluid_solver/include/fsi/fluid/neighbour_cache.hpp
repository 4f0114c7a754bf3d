#pragma once
// The points of an evaluation and their neighbour lists. Points: [0, nf) the fluid particles,
// [nf, nf + ng) the ghosts, then the periodic images (origin[k] is the particle point k stands
// for). Candidate pairs within support + skin are kept between searches (a Verlet list) and
// searched again only when a point has moved by 0.45 skin.
//
// Without periodic images the lists ARE the candidates (ghost rows without their ghost
// neighbours unless ghost_pairs), fixed from one search to the next, and each evaluation only
// weighs them: an entry within the support has the kernel weight of a fresh search, an entry
// beyond it weight 0 (so it adds an exact zero to every weighted sum; support_count[i] is the
// number of row i's entries within the support, the neighbour count of a fresh search, and
// within_support() the test of one entry for the sums that are not weighted). The lists are
// symmetric (k is listed by i exactly when i is listed by k), and each pair is handled once: its
// weight is computed by the row of its lower index and read by both entries, and the half list
// gives the pair forces of the fluid rows once each, with the list position of both ends.
//
// With periodic images an image is listed but has no row, so the lists are not symmetric: each
// evaluation keeps the candidates within the support, in candidate order (the lists of a fresh
// search), with their weights.

#include "fsi/core/kernel.hpp"
#include "fsi/core/neighbour_search.hpp"
#include "fsi/core/types.hpp"
#include "fsi/fluid/fluid_parameters.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace fsi::fluid {

struct FluidParticles;
struct GhostSet;

class NeighbourCache {
  public:
    NeighbourCache(double support, double skin) : support(support), skin(skin) {}

    // Points at the current positions, candidates searched again when needed, and the lists.
    // Ghost rows keep only their fluid neighbours unless ghost_pairs (a ghost-ghost sum needs
    // the others: own-kind shape tensors, side axes of one-sided ghosts).
    void update(const FluidParticles& particles, const GhostSet& ghosts,
                const FluidParameters& parameters, const core::GaussianKernel& kernel,
                bool ghost_pairs, bool parallel);
    void invalidate() { candidates_valid = false; }
    Index point_count() const { return static_cast<Index>(x.size()); }

    double support = 0.0;
    double skin = 0.0; // Verlet skin [m]
    std::vector<Vec> x;
    std::vector<Index> origin;
    core::NeighbourList list;
    std::vector<double> weight;       // kernel weight per entry (0 beyond the support)
    std::vector<Index> support_count; // per row: its entries within the support
    // Entry q of row i lies within the support: the test of the search, bit for bit.
    bool within_support(Index i, Index q) const {
        return core::squared_distance(x[list.indices[q]], x[i]) < support * support;
    }
    // The pairs, each once (without periodic images; empty with them). The listed pairs (i, k)
    // with k > i of every row are numbered at each search, row by row in list order: the pairs
    // of row i are u in [row_offsets[i], row_offsets[i + 1]), with neighbour[u] = k and the
    // weight of the last evaluation (0 beyond the support); every list entry q names its pair
    // (of_entry[q], with kUpperEnd set in the row of k for the entry (k, i)).
    struct Pairs {
        static constexpr Index kUpperEnd = Index{1} << 30;
        std::vector<Index> row_offsets; // rows + 1
        std::vector<Index> neighbour;   // per pair
        std::vector<double> weight;     // per pair
        std::vector<Index> of_entry;    // per list entry
        // Per row, the lowest index among its candidates (the row itself if none is lower): no
        // listed neighbour of row i has a lower index, until the next search.
        std::vector<Index> lowest_candidate;
    };
    Pairs pairs;
    bool has_pairs() const { return !pairs.row_offsets.empty(); }
    // Verlet candidates: pairs within support + skin at the last search, and the positions
    // of that search.
    std::unique_ptr<core::CellList> cells;
    core::NeighbourList candidates;
    std::vector<Vec> candidate_x;
    bool candidates_valid = false;
    std::int64_t searches = 0;
    // The candidates were replaced from outside (a restart): their pairs are rebuilt.
    void candidates_restored() { candidate_pairs_valid_ = false; }

  private:
    void place_points(const FluidParticles& particles, const GhostSet& ghosts,
                      const FluidParameters& parameters, bool parallel);
    void search_if_needed(const FluidParameters& parameters, Index rows, bool parallel);
    // With images: every row filtered from its own end.
    void filter_each_row(Index fluid_count, const core::GaussianKernel& kernel, bool ghost_pairs,
                         bool parallel);
    // Without images: the lists of the candidates and their pairs, once per search, and each
    // pair weighed once per evaluation, from the row of its lower index.
    void build_candidate_pairs(Index fluid_count, bool ghost_pairs, bool parallel);
    void weigh_pairs(const core::GaussianKernel& kernel, bool parallel);

    // Scratch of build_candidate_pairs (kept to reuse its memory at the next search): per
    // candidate, its pair, with Pairs::kUpperEnd when it is the candidate (k, i) of the pair
    // (i, k); read once into Pairs::of_entry.
    std::vector<Index> candidate_pair_;
    bool candidate_pairs_valid_ = false;
    Index built_fluid_count_ = -1; // the fluid count and ghost_pairs the lists were built for
    bool built_ghost_pairs_ = false;
    // Per pair: within the support (1) or not, at the last evaluation; scratch: the transposed
    // candidates (row of the other end, candidate index) while the pairs are built.
    std::vector<std::uint8_t> pair_in_support_;
    std::vector<Index> transposed_row_;
    std::vector<Index> transposed_candidate_;
    std::vector<Index> cursor_;
};

// The block of rows [first, last) of thread `thread` of `threads` when rows [0, rows) are split
// so that each block holds about the same share of prefix[rows] (prefix: the CSR offsets of the
// rows' entries or pairs, prefix[0] = 0): a ghost row has a few entries, a fluid row inside the
// water ~45, a row at the free surface half that. The blocks are contiguous and in row order.
inline std::pair<Index, Index> balanced_rows(const Index* prefix, Index rows, Index thread,
                                             Index threads) {
    const std::int64_t total = prefix[rows];
    const auto begin = [&](Index t) {
        if (t == threads) {
            return rows;
        }
        const std::int64_t target = total * t / threads;
        return static_cast<Index>(std::lower_bound(prefix, prefix + rows, target) - prefix);
    };
    return {begin(thread), begin(thread + 1)};
}

// Calls f(s, position) for every external ghost s among point i's neighbours within the support,
// at the position of the image listed (a periodic image is shifted by the period).
template <class F>
void for_each_external_neighbour(const NeighbourCache& points, const std::vector<Vec>& ghost_x,
                                 const std::vector<GhostKind>& ghost_kind, Index fluid_count,
                                 Index i, F&& f) {
    for (Index q = points.list.offsets[i]; q < points.list.offsets[i + 1]; ++q) {
        const Index k = points.list.indices[q];
        const Index o = points.origin[k];
        if (o < fluid_count || ghost_kind[o - fluid_count] != GhostKind::external) {
            continue;
        }
        if (!points.within_support(i, q)) {
            continue;
        }
        const Index s = o - fluid_count;
        f(s, Vec(ghost_x[s] + (points.x[k] - points.x[o])));
    }
}

} // namespace fsi::fluid
