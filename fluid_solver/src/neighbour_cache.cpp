#include "fsi/fluid/neighbour_cache.hpp"

#include "fsi/core/error.hpp"
#include "fsi/fluid/fluid_particles.hpp"
#include "fsi/fluid/ghost_set.hpp"
#include "simd_kernels.hpp"

#include <algorithm>
#include <cstdint>
#include <utility>

#include <omp.h>

namespace fsi::fluid {

void NeighbourCache::update(const FluidParticles& particles, const GhostSet& ghosts,
                            const FluidParameters& parameters, const core::GaussianKernel& kernel,
                            bool ghost_pairs, bool parallel) {
    place_points(particles, ghosts, parameters, parallel);
    search_if_needed(parameters, particles.count() + ghosts.count(), parallel);
    if (parameters.periodic_x) {
        pairs = Pairs{};
        filter_each_row(particles.count(), kernel, ghost_pairs, parallel);
    } else {
        if (!candidate_pairs_valid_ || built_fluid_count_ != particles.count() ||
            built_ghost_pairs_ != ghost_pairs) {
            build_candidate_pairs(particles.count(), ghost_pairs, parallel);
        }
        weigh_pairs(kernel, parallel);
    }
}

void NeighbourCache::place_points(const FluidParticles& particles, const GhostSet& ghosts,
                                  const FluidParameters& parameters, bool parallel) {
    const Index nf = particles.count();
    const Index ng = ghosts.count();
    const Index n = nf + ng;
    x.resize(n);
    origin.resize(n);
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index i = 0; i < nf; ++i) {
        x[i] = particles.x[i];
        origin[i] = i;
    }
    for (Index s = 0; s < ng; ++s) {
        x[nf + s] = ghosts.x[s];
        origin[nf + s] = nf + s;
    }
    if (parameters.periodic_x) {
        const double lower = parameters.periodic_lower;
        const double length = parameters.periodic_length;
        for (Index k = 0; k < n; ++k) {
            const Vec xk = x[k];
            if (xk(0) < lower + support) {
                x.push_back(xk + length * Vec::UnitX());
                origin.push_back(k);
            } else if (xk(0) >= lower + length - support) {
                x.push_back(xk - length * Vec::UnitX());
                origin.push_back(k);
            }
        }
    }
}

// Candidate pairs within support + skin (a Verlet list), searched again only when a point has
// moved by more than 0.45 skin since the last search: then every pair now within the support
// was a candidate (|x_IJ| grew or shrank by less than 0.9 skin).
void NeighbourCache::search_if_needed(const FluidParameters& parameters, Index rows,
                                      bool parallel) {
    const double search_radius = support + skin;
    if (!cells) {
        Box box = parameters.domain;
        const double margin = 2.0 * search_radius;
        box.lower.array() -= margin;
        box.upper.array() += margin;
        cells = std::make_unique<core::CellList>(box, search_radius);
    }
    bool search = parameters.periodic_x || !candidates_valid || candidate_x.size() != x.size();
    if (!search) {
        const Index n = point_count();
        double moved2 = 0.0;
#pragma omp parallel for if (parallel) schedule(runtime) reduction(max : moved2)
        for (Index k = 0; k < n; ++k) {
            moved2 = std::max(moved2, core::squared_distance(x[k], candidate_x[k]));
        }
        const double limit = 0.45 * skin;
        search = !(moved2 < limit * limit);
    }
    if (search) {
        cells->build(x);
        // Lists in cell-visit order (not ascending): the fluid is in Z-order, not in the
        // cell list's order, and sorting each list would cost several times the search.
        // Rows for the particles and ghosts only: images are listed as neighbours.
        cells->query(std::span<const Vec>(x.data(), static_cast<std::size_t>(rows)), search_radius,
                     true, candidates, false);
        candidate_x.assign(x.begin(), x.end());
        candidates_valid = true;
        candidate_pairs_valid_ = false;
        ++searches;
    }
}

// The neighbour list proper: candidates with |x_IJ| < support (the same test as the cell
// list's, so the lists are those of a fresh search, in the same order), and the kernel weight
// of every listed pair, computed once per evaluation.
//
// With periodic images (an image is listed but has no row, so the lists are not symmetric):
// two passes over the candidates, with no candidate-sized buffers: pass 1 counts the kept
// candidates of each row (the CSR offsets), pass 2 recomputes the same test and writes the kept
// indices and their weights straight into the CSR rows. Per listed pair and evaluation that
// streams 8 bytes per candidate (its index, twice) and 12 per pair (index and weight, written
// once), against 16 and 24 with kept/r2 copies and a copy pass.
void NeighbourCache::filter_each_row(Index n_fluid, const core::GaussianKernel& kernel,
                                     bool ghost_pairs, bool parallel) {
    const Index n = static_cast<Index>(candidates.offsets.size()) - 1;
    const double support2 = support * support;
    const Index* const candidate = candidates.indices.data();
    const Index* const candidate_offset = candidates.offsets.data();
    const Vec* const xp = x.data();
    const Index* const o = origin.data();
    list.offsets.resize(static_cast<std::size_t>(n) + 1);
    list.offsets[0] = 0;
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index i = 0; i < n; ++i) {
        const Vec xi = xp[i];
        Index count = 0;
        if (i < n_fluid || ghost_pairs) {
#pragma omp simd reduction(+ : count)
            for (Index q = candidate_offset[i]; q < candidate_offset[i + 1]; ++q) {
                count += core::squared_distance(xp[candidate[q]], xi) < support2;
            }
        } else {
            for (Index q = candidate_offset[i]; q < candidate_offset[i + 1]; ++q) {
                const Index k = candidate[q];
                count += (core::squared_distance(xp[k], xi) < support2) & (o[k] < n_fluid);
            }
        }
        list.offsets[i + 1] = count;
    }
    for (Index i = 0; i < n; ++i) {
        list.offsets[i + 1] += list.offsets[i];
    }
    list.indices.resize(static_cast<std::size_t>(list.offsets[n]));
    weight.resize(list.indices.size());
    Index* const listed = list.indices.data();
    double* const w = weight.data();
    const Index* const offset = list.offsets.data();
    // Pass 2: chunks of a row's candidates are compacted in small stack buffers (branch-free:
    // the cursor advances by the test), then copied to the row with their weights, an exp per
    // pair in a vectorised loop. A row whose count differs from pass 1 (impossible unless the
    // compiler evaluates the same expression differently twice) is reported, not written out
    // of bounds.
    constexpr Index kChunk = 128;
    bool mismatch = false;
#pragma omp parallel for if (parallel) schedule(runtime) reduction(|| : mismatch)
    for (Index i = 0; i < n; ++i) {
        const Vec xi = xp[i];
        const bool fluid_row = i < n_fluid || ghost_pairs;
        Index out = offset[i];
        for (Index q0 = candidate_offset[i]; q0 < candidate_offset[i + 1]; q0 += kChunk) {
            const Index q1 = std::min(q0 + kChunk, candidate_offset[i + 1]);
            Index kept[kChunk];
            double r2[kChunk];
            Index m = 0;
            for (Index q = q0; q < q1; ++q) {
                const Index k = candidate[q];
                const double d2 = core::squared_distance(xp[k], xi);
                kept[m] = k;
                r2[m] = d2;
                m += (d2 < support2) & (fluid_row | (o[k] < n_fluid));
            }
            if (m > offset[i + 1] - out) {
                mismatch = true;
                m = offset[i + 1] - out;
            }
#pragma omp simd
            for (Index c = 0; c < m; ++c) {
                listed[out + c] = kept[c];
                w[out + c] = kernel.value_squared_in_support(r2[c]);
            }
            out += m;
        }
        mismatch = mismatch || out != offset[i + 1];
    }
    if (mismatch) {
        throw core::SimulationError("fluid: the neighbour filter counted a different number of "
                                    "pairs in its two passes (inconsistent floating-point "
                                    "evaluation; build without -ffast-math)");
    }
    support_count.resize(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) {
        support_count[i] = offset[i + 1] - offset[i];
    }
}

// The lists and their pairs, once per search. Row i lists its candidates in candidate order,
// without the ghost ones when i is a ghost (unless ghost_pairs); the pairs are its entries (i, k)
// with k > i. The mirror of a candidate comes from the transpose of the candidate lists: row i
// of the transpose holds the candidates (j, i) of the other rows, by ascending j (rows are
// visited in order), so the mirror of candidate (i, k) is found by a binary search for k in row
// i of the transpose. O(candidates), the transpose serial, the rest parallel. Throws when the
// candidates are not symmetric (they are, with the one distance expression of the search; this
// guards the assumption of weigh_pairs): every candidate (i, k), k > i, must find its mirror,
// and there must be as many of them as of the others.
void NeighbourCache::build_candidate_pairs(Index n_fluid, bool ghost_pairs, bool parallel) {
    const Index n = static_cast<Index>(candidates.offsets.size()) - 1;
    const Index* const offset = candidates.offsets.data();
    const Index* const candidate = candidates.indices.data();
    const std::size_t total = candidates.indices.size();
    // Entry (i, k) listed: not two ghosts, unless ghost_pairs.
    const auto listed_entry = [&](Index i, Index k) {
        return i < n_fluid || k < n_fluid || ghost_pairs;
    };
    transposed_row_.resize(total);
    transposed_candidate_.resize(total);
    cursor_.assign(candidates.offsets.begin(), candidates.offsets.end() - 1);
    bool symmetric = true;
    for (Index i = 0; i < n && symmetric; ++i) {
        for (Index c = offset[i]; c < offset[i + 1]; ++c) {
            const Index k = candidate[c];
            if (k >= n || cursor_[k] >= offset[k + 1]) {
                symmetric = false;
                break;
            }
            const Index p = cursor_[k]++;
            transposed_row_[p] = i;
            transposed_candidate_[p] = c;
        }
    }
    pairs.row_offsets.resize(static_cast<std::size_t>(n) + 1);
    pairs.row_offsets[0] = 0;
    pairs.lowest_candidate.resize(static_cast<std::size_t>(n));
    list.offsets.resize(static_cast<std::size_t>(n) + 1);
    list.offsets[0] = 0;
    Index* const row_offset = pairs.row_offsets.data();
    Index* const entry_offset = list.offsets.data();
    Index upper_candidates = 0;
#pragma omp parallel for if (parallel) schedule(runtime) reduction(+ : upper_candidates)
    for (Index i = 0; i < n; ++i) {
        Index upper = 0;
        Index entries = 0;
        Index lowest = i;
        for (Index c = offset[i]; c < offset[i + 1]; ++c) {
            const Index k = candidate[c];
            const bool listed = listed_entry(i, k);
            upper_candidates += k > i;
            upper += (k > i) & listed;
            entries += listed;
            lowest = std::min(lowest, k);
        }
        row_offset[i + 1] = upper;
        entry_offset[i + 1] = entries;
        pairs.lowest_candidate[i] = lowest;
    }
    for (Index i = 0; i < n; ++i) {
        row_offset[i + 1] += row_offset[i];
        entry_offset[i + 1] += entry_offset[i];
    }
    symmetric = symmetric && 2 * static_cast<std::size_t>(upper_candidates) == total;
    if (!symmetric) {
        throw core::SimulationError("fluid: the Verlet candidate lists are not symmetric (a pair "
                                    "listed from one end only)");
    }
    if (row_offset[n] >= Pairs::kUpperEnd) {
        throw core::SimulationError("fluid: more than 2^30 candidate pairs in one process");
    }
    const std::size_t pair_count = static_cast<std::size_t>(row_offset[n]);
    const std::size_t entry_count = static_cast<std::size_t>(entry_offset[n]);
    pairs.neighbour.resize(pair_count);
    pairs.weight.resize(pair_count);
    pair_in_support_.resize(pair_count);
    candidate_pair_.resize(total);
    list.indices.resize(entry_count);
    pairs.of_entry.resize(entry_count);
    weight.resize(entry_count);
    support_count.resize(static_cast<std::size_t>(n));
    const Index* const row = transposed_row_.data();
    const Index* const transposed = transposed_candidate_.data();
    Index* const neighbour = pairs.neighbour.data();
    Index* const pair_of = candidate_pair_.data();
    // Each row numbers its pairs and writes the pair of both of their candidates (the mirror in
    // another row: every listed candidate is written once).
#pragma omp parallel for if (parallel) schedule(runtime) reduction(&& : symmetric)
    for (Index i = 0; i < n; ++i) {
        const Index* const begin = row + offset[i];
        const Index* const end = row + offset[i + 1];
        Index u = row_offset[i];
        for (Index c = offset[i]; c < offset[i + 1]; ++c) {
            const Index k = candidate[c];
            if (k > i) {
                const Index* const p = std::lower_bound(begin, end, k);
                const bool found = p != end && *p == k;
                symmetric = symmetric && found;
                if (listed_entry(i, k)) {
                    neighbour[u] = k;
                    pair_of[c] = u;
                    pair_of[found ? transposed[p - row] : c] = u | Pairs::kUpperEnd;
                    ++u;
                }
            }
        }
    }
    if (!symmetric) {
        throw core::SimulationError("fluid: the Verlet candidate lists are not symmetric (a pair "
                                    "listed from one end only)");
    }
    Index* const indices = list.indices.data();
    Index* const of_entry = pairs.of_entry.data();
#pragma omp parallel for if (parallel) schedule(runtime)
    for (Index i = 0; i < n; ++i) {
        Index q = entry_offset[i];
        for (Index c = offset[i]; c < offset[i + 1]; ++c) {
            const Index k = candidate[c];
            if (listed_entry(i, k)) {
                indices[q] = k;
                of_entry[q] = pair_of[c];
                ++q;
            }
        }
    }
    candidate_pairs_valid_ = true;
    built_fluid_count_ = n_fluid;
    built_ghost_pairs_ = ghost_pairs;
}

// Without images: each pair weighed once per evaluation. Pass 1 computes |x_k - x_i|^2 of every
// pair (i, k), k > i, from the row of its lower index (into the weight array, in pair order);
// pass 2 turns blocks of them into weights and flags (the run-time selected
// simd::masked_kernel_weights: the kernel within the support, 0 beyond it); pass 3 gives every
// entry the weight of its pair and counts each row's entries within the support. The weights
// are the bits of a fresh search's (filter_each_row): the same test and, as |x_k - x_i|^2 =
// |x_i - x_k|^2 bit for bit, the same decision and weight from either end.
void NeighbourCache::weigh_pairs(const core::GaussianKernel& kernel, bool parallel) {
    const Index n = static_cast<Index>(list.offsets.size()) - 1;
    const double support2 = support * support;
    const Index* const row_offset = pairs.row_offsets.data();
    const Index* const neighbour = pairs.neighbour.data();
    double* const pair_weight = pairs.weight.data();
    std::uint8_t* const in_support = pair_in_support_.data();
    const Index* const offsets = list.offsets.data();
    const Index* const of_entry = pairs.of_entry.data();
    double* const w = weight.data();
    Index* const count = support_count.data();
    const Vec* const xp = x.data();
    const Index pair_count = row_offset[n];
    constexpr Index kMask = Pairs::kUpperEnd - 1;
    constexpr Index kBlock = 512;
    const Index blocks = (pair_count + kBlock - 1) / kBlock;
    const core::SimdLevel level = core::simd_level();
    // Rows split between the threads by their pairs (pass 1) and entries (pass 3), not by
    // their number (balanced_rows).
#pragma omp parallel if (parallel)
    {
        const Index threads = omp_get_num_threads();
        const Index thread = omp_get_thread_num();
        const auto [first_pair_row, last_pair_row] = balanced_rows(row_offset, n, thread, threads);
        for (Index i = first_pair_row; i < last_pair_row; ++i) {
            const Vec xi = xp[i];
            for (Index u = row_offset[i]; u < row_offset[i + 1]; ++u) {
                pair_weight[u] = core::squared_distance(xp[neighbour[u]], xi);
            }
        }
#pragma omp barrier
#pragma omp for schedule(static)
        for (Index b = 0; b < blocks; ++b) {
            const Index u0 = b * kBlock;
            const Index m = std::min(kBlock, pair_count - u0);
            simd::masked_kernel_weights(level, kernel, support2, pair_weight + u0, pair_weight + u0,
                                        in_support + u0, m); // in place
        }
        const auto [first_row, last_row] = balanced_rows(offsets, n, thread, threads);
        for (Index i = first_row; i < last_row; ++i) {
            Index inside = 0;
            for (Index q = offsets[i]; q < offsets[i + 1]; ++q) {
                const Index p = of_entry[q] & kMask;
                w[q] = pair_weight[p];
                inside += in_support[p];
            }
            count[i] = inside;
        }
    }
}

} // namespace fsi::fluid
