#pragma once
// The points of an evaluation and their neighbour lists. Points: [0, nf) the fluid particles,
// [nf, nf + ng) the ghosts, then the periodic images (origin[k] is the particle point k stands
// for). Candidate pairs within support + skin are kept between searches (a Verlet list) and
// searched again only when a point has moved by 0.45 skin; every update keeps the candidates
// within the support, so the lists are those of a fresh search, in the same order, with the
// kernel weight of every listed pair.
//
// Without periodic images the lists are symmetric (k is listed by i exactly when i is listed
// by k: one distance test from both ends), and each pair is handled once: its weight is
// computed by the row of its lower index and written to both entries, and the half list gives
// the pair forces of the fluid rows once each, with the list position of both ends.

#include "fsi/core/kernel.hpp"
#include "fsi/core/neighbour_search.hpp"
#include "fsi/core/types.hpp"
#include "fsi/fluid/fluid_parameters.hpp"

#include <cstdint>
#include <memory>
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
    std::vector<double> weight; // kernel weight per listed pair
    // The pairs, each once (without periodic images; empty with them). The candidates (i, k)
    // with k > i of every row are numbered at each search, row by row in candidate order: the
    // candidate pairs of row i are u in [row_offsets[i], row_offsets[i + 1]), with neighbour[u]
    // = k. At each update, the listed ones among them come first in that range, in list
    // order (listed_count[i] of them), each with its weight; every list entry q names its pair
    // (of_entry[q], with kUpperEnd set in the row of k for the entry (k, i)).
    struct Pairs {
        static constexpr Index kUpperEnd = Index{1} << 30;
        std::vector<Index> row_offsets;  // rows + 1
        std::vector<Index> neighbour;    // per candidate pair
        std::vector<Index> listed;       // per candidate pair: listed pairs, compacted per row
        std::vector<Index> listed_count; // per row
        std::vector<double> weight;      // per candidate pair (listed ones)
        std::vector<Index> of_entry;     // per list entry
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
    // Without images: each pair once, from the row of its lower index.
    void filter_pairs(Index fluid_count, const core::GaussianKernel& kernel, bool ghost_pairs,
                      bool parallel);
    void build_candidate_pairs(bool parallel);

    // Per candidate: its pair, with Pairs::kUpperEnd when it is the candidate (k, i) of the
    // pair (i, k); built with the pairs at each search.
    std::vector<Index> candidate_pair_;
    bool candidate_pairs_valid_ = false;
    // Scratch: per candidate pair, listed (1) or not; the transposed candidates (row of the
    // other end, candidate index) while the pairs are built.
    std::vector<std::uint8_t> pair_listed_;
    std::vector<Index> transposed_row_;
    std::vector<Index> transposed_candidate_;
    std::vector<Index> cursor_;
};

// Calls f(s, position) for every external ghost s among point i's listed neighbours, at the
// position of the image listed (a periodic image is shifted by the period).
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
        const Index s = o - fluid_count;
        f(s, Vec(ghost_x[s] + (points.x[k] - points.x[o])));
    }
}

} // namespace fsi::fluid
