#pragma once
// Thin structures (FluidParameters::one_sided_external; DESIGN.md §4, docs/fsi.md): external
// ghosts get a side axis n_s (the thin direction of their external-ghost neighbourhood), and
// fluid-fluid pairs whose segment passes a ghost closer than 0.6 of its spacing with the two
// particles on opposite sides of it are blocked (weight 0), so no pair acts across a plate.
// The two one-sided ghost pressures are evaluated by the scheme.

#include "fsi/core/types.hpp"

#include <cstdint>
#include <vector>

namespace fsi::fluid {

using core::Index;
using core::Mat;
using core::Vec;

struct GhostSet;
class NeighbourCache;

struct ThinStructures {
    // Side axes of the external ghosts (into ghosts.axis), then the blocked pairs (weight 0
    // in points.weight).
    void update(NeighbourCache& points, GhostSet& ghosts, Index fluid_count, bool parallel);

    std::vector<std::uint8_t> pair_blocked; // per listed pair
    Index blocked_pairs = 0;                // fluid-fluid pairs (counted once) blocked

  private:
    void compute_side_axes(const NeighbourCache& points, GhostSet& ghosts, Index fluid_count,
                           bool parallel);
    void block_cross_pairs(NeighbourCache& points, const GhostSet& ghosts, Index fluid_count,
                           bool parallel);
};

} // namespace fsi::fluid
