#include "fsi/fluid/neighbour_cache.hpp"

#include "fsi/core/error.hpp"
#include "fsi/fluid/fluid_particles.hpp"
#include "fsi/fluid/ghost_set.hpp"

#include <algorithm>

namespace fsi::fluid {

void NeighbourCache::update(const FluidParticles& particles, const GhostSet& ghosts,
                            const FluidParameters& parameters, const core::GaussianKernel& kernel,
                            bool ghost_pairs, bool parallel) {
    place_points(particles, ghosts, parameters, parallel);
    search_if_needed(parameters, particles.count() + ghosts.count(), parallel);
    if (parameters.periodic_x) {
        half_offsets.clear();
        half_pairs.clear();
        filter_each_row(particles.count(), kernel, ghost_pairs, parallel);
    } else {
        if (!candidate_mirror_valid_) {
            build_candidate_mirror(parallel);
        }
        filter_pairs(particles.count(), kernel, ghost_pairs, parallel);
    }
}

void NeighbourCache::place_points(const FluidParticles& particles, const GhostSet& ghosts,
                                  const FluidParameters& parameters, bool parallel) {
    const Index nf = particles.count();
    const Index ng = ghosts.count();
    const Index n = nf + ng;
    x.resize(n);
    origin.resize(n);
#pragma omp parallel for if (parallel) schedule(static)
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
#pragma omp parallel for if (parallel) schedule(static) reduction(max : moved2)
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
        candidate_mirror_valid_ = false;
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
#pragma omp parallel for if (parallel) schedule(static)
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
#pragma omp parallel for if (parallel) schedule(static) reduction(|| : mismatch)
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
}

// The mirror of every candidate, through the transpose of the candidate lists: row i of the
// transpose holds the candidates (j, i) of the other rows, by ascending j (rows are visited in
// order), so the mirror of candidate (i, k) is found by a binary search for k in row i of the
// transpose. Once per search: O(candidates), the transpose serial, the searches parallel.
// Throws when the lists are not symmetric (they are, with the one distance expression of the
// search; this guards the assumption of filter_pairs).
void NeighbourCache::build_candidate_mirror(bool parallel) {
    const Index n = static_cast<Index>(candidates.offsets.size()) - 1;
    const Index* const offset = candidates.offsets.data();
    const Index* const candidate = candidates.indices.data();
    const std::size_t total = candidates.indices.size();
    transposed_row_.resize(total);
    transposed_candidate_.resize(total);
    candidate_mirror_.resize(total);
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
    const Index* const row = transposed_row_.data();
    const Index* const transposed = transposed_candidate_.data();
    Index* const mirror = candidate_mirror_.data();
#pragma omp parallel for if (parallel && symmetric) schedule(static) reduction(&& : symmetric)
    for (Index i = 0; i < n; ++i) {
        const Index* const begin = row + offset[i];
        const Index* const end = row + offset[i + 1];
        for (Index c = offset[i]; c < offset[i + 1]; ++c) {
            const Index* const p = std::lower_bound(begin, end, candidate[c]);
            const bool found = p != end && *p == candidate[c];
            symmetric = symmetric && found;
            mirror[c] = found ? transposed[p - row] : c;
        }
    }
    if (!symmetric) {
        throw core::SimulationError("fluid: the Verlet candidate lists are not symmetric (a pair "
                                    "listed from one end only)");
    }
    candidate_mirror_valid_ = true;
}

// Without images: each pair once. Pass 1 tests every candidate and gives each kept one its
// position within its row (the CSR offsets follow, and the half-list offsets: the kept
// candidates (i, k) with k > i of the fluid rows). Pass 2 takes the kept candidates (i, k) with
// k > i of every row, computes the weight once and writes k and i, and the weight, at both
// entries (i, k) and (k, i) (the position of (k, i) is the rank of the mirror candidate); every
// entry is written by exactly one row, so the rows can run in parallel. The lists and weights
// are the bits of filter_each_row: the same test and, as |x_k - x_i|^2 = |x_i - x_k|^2 bit for
// bit, the same weight from either end.
void NeighbourCache::filter_pairs(Index n_fluid, const core::GaussianKernel& kernel,
                                  bool ghost_pairs, bool parallel) {
    const Index n = static_cast<Index>(candidates.offsets.size()) - 1;
    const double support2 = support * support;
    const Index* const candidate = candidates.indices.data();
    const Index* const candidate_offset = candidates.offsets.data();
    const Index* const mirror_candidate = candidate_mirror_.data();
    const Vec* const xp = x.data();
    candidate_rank_.resize(candidates.indices.size());
    Index* const rank = candidate_rank_.data();
    list.offsets.resize(static_cast<std::size_t>(n) + 1);
    list.offsets[0] = 0;
    half_offsets.resize(static_cast<std::size_t>(n_fluid) + 1);
    half_offsets[0] = 0;
#pragma omp parallel for if (parallel) schedule(static)
    for (Index i = 0; i < n; ++i) {
        const Vec xi = xp[i];
        const bool all_kinds = i < n_fluid || ghost_pairs; // else fluid neighbours only
        Index count = 0;
        Index upper = 0;
        for (Index c = candidate_offset[i]; c < candidate_offset[i + 1]; ++c) {
            const Index k = candidate[c];
            const bool keep =
                (core::squared_distance(xp[k], xi) < support2) & (all_kinds | (k < n_fluid));
            rank[c] = keep ? count : Index{-1};
            count += keep;
            upper += keep & (k > i);
        }
        list.offsets[i + 1] = count;
        if (i < n_fluid) {
            half_offsets[i + 1] = upper;
        }
    }
    for (Index i = 0; i < n; ++i) {
        list.offsets[i + 1] += list.offsets[i];
    }
    for (Index i = 0; i < n_fluid; ++i) {
        half_offsets[i + 1] += half_offsets[i];
    }
    list.indices.resize(static_cast<std::size_t>(list.offsets[n]));
    weight.resize(list.indices.size());
    half_pairs.resize(static_cast<std::size_t>(half_offsets[n_fluid]));
    Index* const listed = list.indices.data();
    double* const w = weight.data();
    const Index* const offset = list.offsets.data();
    HalfPair* const half = half_pairs.data();
    // Pass 2 in chunks of a row's candidates: the selected ones compacted in stack buffers
    // (branch-free), their weights in a vectorised loop, then the stores at both ends. A
    // mirror not kept (impossible: the test is symmetric) is reported, not written.
    constexpr Index kChunk = 128;
    bool asymmetric = false;
#pragma omp parallel for if (parallel) schedule(static) reduction(|| : asymmetric)
    for (Index i = 0; i < n; ++i) {
        const Vec xi = xp[i];
        Index h = i < n_fluid ? half_offsets[i] : 0;
        for (Index c0 = candidate_offset[i]; c0 < candidate_offset[i + 1]; c0 += kChunk) {
            const Index c1 = std::min(c0 + kChunk, candidate_offset[i + 1]);
            Index selected[kChunk];
            Index m = 0;
            for (Index c = c0; c < c1; ++c) {
                selected[m] = c;
                m += (rank[c] >= 0) & (candidate[c] > i);
            }
            Index entry[kChunk];
            Index mirror[kChunk];
            double r2[kChunk];
            for (Index t = 0; t < m; ++t) {
                const Index c = selected[t];
                const Index k = candidate[c];
                const Index mirror_rank = rank[mirror_candidate[c]];
                asymmetric = asymmetric || mirror_rank < 0;
                entry[t] = offset[i] + rank[c];
                mirror[t] = offset[k] + std::max(mirror_rank, Index{0});
                r2[t] = core::squared_distance(xp[k], xi);
            }
            double value[kChunk];
#pragma omp simd
            for (Index t = 0; t < m; ++t) {
                value[t] = kernel.value_squared_in_support(r2[t]);
            }
            for (Index t = 0; t < m; ++t) {
                listed[entry[t]] = candidate[selected[t]];
                listed[mirror[t]] = i;
                w[entry[t]] = value[t];
                w[mirror[t]] = value[t];
            }
            if (i < n_fluid) {
                for (Index t = 0; t < m; ++t) {
                    half[h + t] = HalfPair{entry[t], mirror[t]};
                }
                h += m;
            }
        }
    }
    if (asymmetric) {
        throw core::SimulationError("fluid: the neighbour filter kept a pair from one end only "
                                    "(inconsistent floating-point evaluation; build without "
                                    "-ffast-math)");
    }
}

} // namespace fsi::fluid
