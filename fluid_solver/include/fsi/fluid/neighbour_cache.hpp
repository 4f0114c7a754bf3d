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
    // The half list: for each fluid row i, the listed entries (i, k) with k > i (fluid
    // particles and ghosts), in list order, as the list position of (i, k) and of its mirror
    // entry (k, i) in row k. Every pair of a fluid particle is in exactly one half row. Empty
    // with periodic images (an image has no row of its own).
    struct HalfPair {
        Index entry;
        Index mirror;
    };
    std::vector<Index> half_offsets; // fluid rows + 1
    std::vector<HalfPair> half_pairs;
    bool has_half_list() const { return !half_offsets.empty(); }
    // Verlet candidates: pairs within support + skin at the last search, and the positions
    // of that search.
    std::unique_ptr<core::CellList> cells;
    core::NeighbourList candidates;
    std::vector<Vec> candidate_x;
    bool candidates_valid = false;
    std::int64_t searches = 0;
    // The candidates were replaced from outside (a restart): their mirror is rebuilt.
    void candidates_restored() { candidate_mirror_valid_ = false; }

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
    void build_candidate_mirror(bool parallel);

    // Per candidate c = (i, k): the index of the candidate (k, i) in row k. Built once per
    // search (the candidate lists are symmetric without images).
    std::vector<Index> candidate_mirror_;
    bool candidate_mirror_valid_ = false;
    // Scratch: per candidate, its position within its row of the list, or -1 (not kept); the
    // transposed candidates (row of the other end, candidate index) while the mirror is built.
    std::vector<Index> candidate_rank_;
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
