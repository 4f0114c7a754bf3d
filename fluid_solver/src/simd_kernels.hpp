#pragma once
// The vector kernels of the fluid's pair loops, compiled for SSE2, AVX2 and AVX-512 and chosen
// at run time (core::simd_level(), FSI_SIMD). Private to the fluid library.
//
// Each kernel is a loop over the pairs or weights of one row (or of a queue of them), called
// from the OpenMP loops: the target attributes of the versions apply to these functions, not
// to the outlined bodies of the parallel loops. The data are read as arrays of doubles (Vec
// and Mat are plain arrays of 2 and 4 doubles), so that GCC vectorises across pairs, a pair
// per lane, with gathers. Every lane does the operations of the scalar (Eigen) expressions in
// the same order, and the file is compiled without contraction into fused multiply-adds
// (-ffp-contract=off): all versions give the bits of the scalar code, pair by pair.

#include "fsi/core/kernel.hpp"
#include "fsi/core/types.hpp"
#include "pair_forces.hpp"

#include <cstdint>

namespace fsi::fluid::simd {

// w[t] = kernel.value_squared_in_support(r2[t]) for t < n.
void kernel_weights(const core::GaussianKernel& kernel, const double* r2, double* w, Index n);

// r2[t] = core::squared_distance(x[neighbour[t]], xi) for t < n.
void squared_distances(const Vec* x, const Index* neighbour, Index n, const Vec& xi, double* r2);

// The pair test of the filter for the candidate pairs u in [u0, u1), u1 - u0 <= kTestChunk, of
// row i at xi: r2 = core::squared_distance(x[neighbour[u]], xi), keep = (r2 < support2) & kinds,
// listed[u] = keep, and the kept u appended to row_listed and queue_pair, their r2 to queue_r2
// (each array from its element 0, with room for u1 - u0 entries). Returns the number kept.
inline constexpr Index kTestChunk = 64;
Index test_pairs(const Vec* x, const Index* neighbour, Index u0, Index u1, const Vec& xi,
                 double support2, bool kinds, std::uint8_t* listed, Index* row_listed,
                 Index* queue_pair, double* queue_r2);

// The rows of the filter's lists, for the candidates c in [c0, c1) of a row, each with its pair
// p = pair_of[c] (kUpperEnd bit included; mask = kUpperEnd - 1) and the pair's flag
// listed[p & mask]. listed must have 3 readable bytes past its last flag (the AVX-512 versions
// read the flags as 4-byte words).
// count_listed: the number of listed candidates.
Index count_listed(const Index* pair_of, Index c0, Index c1, const std::uint8_t* listed,
                   Index mask);
// write_row: the listed candidates in order: indices[t] = candidate[c], w[t] =
// pair_weight[p & mask], of_entry[t] = p; returns their number.
Index write_row(const Index* candidate, const Index* pair_of, Index c0, Index c1,
                const std::uint8_t* listed, Index mask, const double* pair_weight, Index* indices,
                double* w, Index* of_entry);

// The plain pair forces of row i: for t < n, with u = pairs[t] and k = neighbour[u],
// force[u] = detail::plain_pair_force<kArtificialViscosity, kLaplacian>(d, i, k, x_k - x_i,
// weight[u]).
template <bool kArtificialViscosity, bool kLaplacian>
void row_pair_forces(const detail::PlainPairData& d, Index i, const Index* pairs, Index n,
                     const Index* neighbour, const double* weight, Vec* force);

} // namespace fsi::fluid::simd
