#include "fsi/core/neighbour_search.hpp"

#include "fsi/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace fsi::core {

namespace {

// Below this many particles per thread, a parallel region costs more than it saves.
constexpr Index kParallelGrain = 4096;

std::string format_vec(const Vec& x) {
    std::ostringstream s;
    s.precision(12);
    s << '(';
    for (int a = 0; a < kDim; ++a) {
        s << (a ? ", " : "") << x[a];
    }
    s << ')';
    return s.str();
}

std::string format_box(const Box& b) {
    std::ostringstream s;
    s << '[' << format_vec(b.lower) << ", " << format_vec(b.upper) << ']';
    return s.str();
}

[[noreturn]] void throw_outside(const char* role, Index i, const Vec& x, const Box& domain) {
    std::ostringstream s;
    if (!x.allFinite()) {
        s << "neighbour search: " << role << " particle " << i << " has a non-finite position "
          << format_vec(x) << " (the simulation has become unstable)";
    } else {
        s << "neighbour search: " << role << " particle " << i << " at " << format_vec(x)
          << " lies outside the domain " << format_box(domain);
    }
    throw SimulationError(s.str());
}

void check_radius(double radius, double cell_size) {
    if (!std::isfinite(radius) || radius < 0.0) {
        std::ostringstream s;
        s.precision(12);
        s << "neighbour search: search radius " << radius << " must be finite and >= 0";
        throw ConfigError(s.str());
    }
    if (radius > cell_size) {
        std::ostringstream s;
        s.precision(12);
        s << "neighbour search: search radius " << radius << " exceeds the cell size " << cell_size
          << "; build the CellList with cell_size >= radius";
        throw ConfigError(s.str());
    }
}

// Index of the first point (smallest index) outside the domain or not finite, or -1.
Index first_outside(std::span<const Vec> points, const Box& domain) {
    const Index n = static_cast<Index>(points.size());
    Index bad = std::numeric_limits<Index>::max();
#pragma omp parallel for schedule(static) reduction(min : bad) if (n >= kParallelGrain)
    for (Index i = 0; i < n; ++i) {
        // contains() is false for NaN coordinates as well.
        if (!domain.contains(points[i])) {
            bad = std::min(bad, i);
        }
    }
    return bad == std::numeric_limits<Index>::max() ? Index{-1} : bad;
}

// offsets[1..n] hold counts on entry; turned into CSR offsets. Returns the total.
Index exclusive_scan_counts(std::vector<Index>& offsets) {
    std::int64_t total = 0;
    offsets[0] = 0;
    for (std::size_t i = 1; i < offsets.size(); ++i) {
        total += offsets[i];
        if (total > std::numeric_limits<Index>::max()) {
            throw SimulationError("neighbour search: more than 2^31 neighbour pairs; the "
                                  "resolution is beyond what one process can hold");
        }
        offsets[i] = static_cast<Index>(total);
    }
    return static_cast<Index>(total);
}

} // namespace

CellList::CellList(const Box& domain, double cell_size) : domain_(domain), cell_size_(cell_size) {
    if (!std::isfinite(cell_size) || cell_size <= 0.0) {
        std::ostringstream s;
        s.precision(12);
        s << "neighbour search: cell size " << cell_size << " must be finite and > 0";
        throw ConfigError(s.str());
    }
    if (!domain.lower.allFinite() || !domain.upper.allFinite() ||
        !(domain.upper.array() > domain.lower.array()).all()) {
        std::ostringstream s;
        s << "neighbour search: domain " << format_box(domain)
          << " must be finite with upper > lower on every axis";
        throw ConfigError(s.str());
    }
    // Grid cells at least cell_size / kSubdivision wide (slightly more, so that rounding in
    // the cell index of a point never puts two points closer than cell_size more than
    // kSubdivision cells apart).
    const double width = cell_size / kSubdivision * (1.0 + 1e-10);
    std::int64_t total = 1;
    for (int a = 0; a < kDim; ++a) {
        const double extent = domain.upper[a] - domain.lower[a];
        const double n = std::max(1.0, std::floor(extent / width));
        if (n > static_cast<double>(kMaxCells)) {
            total = std::int64_t{kMaxCells} + 1;
            break;
        }
        cells_per_axis_[a] = static_cast<Index>(n);
        inverse_cell_width_[a] = cells_per_axis_[a] / extent;
        total *= cells_per_axis_[a];
        if (total > kMaxCells) {
            break;
        }
    }
    if (total > kMaxCells) {
        std::ostringstream s;
        s.precision(12);
        s << "neighbour search: domain " << format_box(domain) << " with cell size " << cell_size
          << " needs more than " << kMaxCells
          << " cells; enlarge the cell size or shrink the domain";
        throw ConfigError(s.str());
    }
    cell_count_ = static_cast<Index>(total);
    cell_start_.assign(static_cast<std::size_t>(cell_count_) + 1, 0);
}

CellList::CellCoords CellList::cell_coords(const Vec& x) const {
    CellCoords c;
    for (int a = 0; a < kDim; ++a) {
        const Index i = static_cast<Index>((x[a] - domain_.lower[a]) * inverse_cell_width_[a]);
        c[a] = std::clamp(i, Index{0}, cells_per_axis_[a] - 1);
    }
    return c;
}

Index CellList::linear_cell(const CellCoords& c) const {
    if constexpr (kDim == 2) {
        return c[0] + cells_per_axis_[0] * c[1];
    } else {
        return c[0] + cells_per_axis_[0] * (c[1] + cells_per_axis_[1] * c[2]);
    }
}

template <class Visitor>
void CellList::visit_cell_ranges(const CellCoords& c, Visitor&& visit) const {
    // Cells are numbered x-fastest, so the cells cx-s..cx+s of a row (s = kSubdivision) are
    // one contiguous range of the sorted arrays.
    constexpr Index s = kSubdivision;
    const Index nx = cells_per_axis_[0];
    const Index x_lo = std::max(c[0] - s, Index{0});
    const Index x_hi = std::min(c[0] + s, nx - 1);
    const Index y_lo = std::max(c[1] - s, Index{0});
    const Index y_hi = std::min(c[1] + s, cells_per_axis_[1] - 1);
    if constexpr (kDim == 2) {
        for (Index y = y_lo; y <= y_hi; ++y) {
            const Index row = y * nx;
            visit(cell_start_[row + x_lo], cell_start_[row + x_hi + 1]);
        }
    } else {
        const Index z_lo = std::max(c[2] - s, Index{0});
        const Index z_hi = std::min(c[2] + s, cells_per_axis_[2] - 1);
        for (Index z = z_lo; z <= z_hi; ++z) {
            for (Index y = y_lo; y <= y_hi; ++y) {
                const Index row = (z * cells_per_axis_[1] + y) * nx;
                visit(cell_start_[row + x_lo], cell_start_[row + x_hi + 1]);
            }
        }
    }
}

void CellList::build(std::span<const Vec> sources) {
    if (sources.size() > static_cast<std::size_t>(std::numeric_limits<Index>::max())) {
        throw SimulationError("neighbour search: more than 2^31 particles in one process");
    }
    const Index n = static_cast<Index>(sources.size());
    if (const Index bad = first_outside(sources, domain_); bad >= 0) {
        throw_outside("source", bad, sources[bad], domain_);
    }
    sources_ = sources;
    cell_of_.resize(n);
    sorted_index_.resize(n);
    sorted_position_.resize(n);

#pragma omp parallel for schedule(static) if (n >= kParallelGrain)
    for (Index i = 0; i < n; ++i) {
        cell_of_[i] = linear_cell(cell_coords(sources[i]));
    }
    // Counting sort by cell; stable, so indices are ascending inside each cell.
    std::fill(cell_start_.begin(), cell_start_.end(), 0);
    for (Index i = 0; i < n; ++i) {
        ++cell_start_[cell_of_[i] + 1];
    }
    for (Index c = 0; c < cell_count_; ++c) {
        cell_start_[c + 1] += cell_start_[c];
    }
    // cell_start_[c] is used as the fill cursor of cell c, then restored.
    for (Index i = 0; i < n; ++i) {
        const Index k = cell_start_[cell_of_[i]]++;
        sorted_index_[k] = i;
    }
    for (Index c = cell_count_; c > 0; --c) {
        cell_start_[c] = cell_start_[c - 1];
    }
    cell_start_[0] = 0;
#pragma omp parallel for schedule(static) if (n >= kParallelGrain)
    for (Index k = 0; k < n; ++k) {
        sorted_position_[k] = sources[sorted_index_[k]];
    }
}

namespace {

struct Target {
    const Vec& position;
    Index self; // source index to skip, or -1
    Index slot; // row of the output list
};

} // namespace

template <class TargetAt>
void CellList::gather(Index n, TargetAt&& target_at, double radius, NeighbourList& out,
                      bool sort_lists) const {
    const double r2 = radius * radius;
    out.offsets.resize(static_cast<std::size_t>(n) + 1);
    out.offsets[0] = 0;
#ifdef _OPENMP
    const int blocks = std::max(1, std::min(omp_get_max_threads(), n / kParallelGrain + 1));
#else
    const int blocks = 1;
#endif
    if (out.scratch.size() < static_cast<std::size_t>(blocks)) {
        out.scratch.resize(static_cast<std::size_t>(blocks));
    }
    auto block_begin = [&](int b) {
        return static_cast<Index>(static_cast<std::int64_t>(n) * b / blocks);
    };

    // Pass 1: each block gathers its targets' lists into its own buffer. Candidates are
    // appended unconditionally and kept by advancing the cursor (no branch on the distance).
    bool failed = false;
#pragma omp parallel for schedule(static, 1) num_threads(blocks) reduction(|| : failed)
    for (int b = 0; b < blocks; ++b) {
        try {
            std::vector<Index>& buffer = out.scratch[b];
            std::size_t used = 0;
            for (Index k = block_begin(b); k < block_begin(b + 1); ++k) {
                const Target t = target_at(k);
                const CellCoords c = cell_coords(t.position);
                std::size_t candidates = 0;
                visit_cell_ranges(c, [&](Index begin, Index end) { candidates += end - begin; });
                if (buffer.size() < used + candidates) {
                    buffer.resize(std::max(2 * buffer.size(), used + candidates + 1024));
                }
                Index* const first = buffer.data() + used;
                Index* cursor = first;
                visit_cell_ranges(c, [&](Index begin, Index end) {
                    for (Index m = begin; m < end; ++m) {
                        const Index j = sorted_index_[m];
                        *cursor = j;
                        cursor += (squared_distance(sorted_position_[m], t.position) < r2) &
                                  (j != t.self);
                    }
                });
                if (sort_lists && !std::is_sorted(first, cursor)) {
                    std::sort(first, cursor);
                }
                out.offsets[t.slot + 1] = static_cast<Index>(cursor - first);
                used += static_cast<std::size_t>(cursor - first);
            }
        } catch (...) {
            failed = true;
        }
    }
    if (failed) {
        throw SimulationError("neighbour search: out of memory while gathering neighbour lists");
    }
    out.indices.resize(exclusive_scan_counts(out.offsets));

    // Pass 2: copy each block's lists to their CSR rows.
#pragma omp parallel for schedule(static, 1) num_threads(blocks)
    for (int b = 0; b < blocks; ++b) {
        const Index* from = out.scratch[b].data();
        for (Index k = block_begin(b); k < block_begin(b + 1); ++k) {
            const Index slot = target_at(k).slot;
            const Index count = out.offsets[slot + 1] - out.offsets[slot];
            std::copy(from, from + count, out.indices.data() + out.offsets[slot]);
            from += count;
        }
    }
}

void CellList::query(std::span<const Vec> targets, double radius, bool exclude_self,
                     NeighbourList& out, bool sort_lists) const {
    check_radius(radius, cell_size_);
    if (targets.size() > static_cast<std::size_t>(std::numeric_limits<Index>::max())) {
        throw SimulationError("neighbour search: more than 2^31 targets in one process");
    }
    const Index n = static_cast<Index>(targets.size());
    if (const Index bad = first_outside(targets, domain_); bad >= 0) {
        throw_outside("target", bad, targets[bad], domain_);
    }
    gather(
        n,
        [&](Index k) {
            return Target{targets[k], exclude_self ? k : Index{-1}, k};
        },
        radius, out, sort_lists);
}

void CellList::self_query(double radius, NeighbourList& out) const {
    check_radius(radius, cell_size_);
    // Targets visited in cell order (k), each written to its own row (sorted_index_[k]).
    gather(
        static_cast<Index>(sources_.size()),
        [&](Index k) {
            return Target{sorted_position_[k], sorted_index_[k], sorted_index_[k]};
        },
        radius, out);
}

std::vector<Index> spatial_sort_permutation(std::span<const Vec> positions, double cell_size,
                                            const Box& domain) {
    CellList cells(domain, cell_size);
    cells.build(positions);
    return cells.spatial_order();
}

namespace {

// Bits of c spread to every kDim-th bit (c < 2^(32 / kDim)).
std::uint64_t spread_bits(std::uint64_t c) {
    std::uint64_t out = 0;
    for (int b = 0; b < 32 / kDim; ++b) {
        out |= ((c >> b) & 1u) << (kDim * b);
    }
    return out;
}

} // namespace

void morton_order(std::span<const Vec> positions, const Box& domain, double cell_size,
                  std::vector<Index>& order, std::vector<std::uint64_t>& keys) {
    if (!std::isfinite(cell_size) || cell_size <= 0.0) {
        std::ostringstream s;
        s.precision(12);
        s << "morton_order: cell size " << cell_size << " must be finite and > 0";
        throw ConfigError(s.str());
    }
    if (!domain.lower.allFinite() || !domain.upper.allFinite() ||
        !(domain.upper.array() > domain.lower.array()).all()) {
        throw ConfigError("morton_order: domain " + format_box(domain) +
                          " must be finite with upper > lower on every axis");
    }
    if (positions.size() > static_cast<std::size_t>(std::numeric_limits<Index>::max())) {
        throw SimulationError("morton_order: more than 2^31 points");
    }
    const Index n = static_cast<Index>(positions.size());
    if (const Index bad = first_outside(positions, domain); bad >= 0) {
        throw_outside("source", bad, positions[bad], domain);
    }
    // The key is (Morton code of the cell) << 32 | index: the code has 32 / kDim bits per
    // axis, so the cells are widened until every axis fits.
    constexpr double kMaxCellsPerAxis = static_cast<double>(std::uint64_t{1} << (32 / kDim));
    double width = cell_size;
    for (int a = 0; a < kDim; ++a) {
        while ((domain.upper[a] - domain.lower[a]) / width >= kMaxCellsPerAxis) {
            width *= 2.0;
        }
    }
    const double inverse_width = 1.0 / width;
    const std::uint64_t max_cell = static_cast<std::uint64_t>(kMaxCellsPerAxis) - 1;
    keys.resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static) if (n >= kParallelGrain)
    for (Index i = 0; i < n; ++i) {
        std::uint64_t code = 0;
        for (int a = 0; a < kDim; ++a) {
            const double cell = std::floor((positions[i][a] - domain.lower[a]) * inverse_width);
            const std::uint64_t c =
                std::min(static_cast<std::uint64_t>(std::max(cell, 0.0)), max_cell);
            code |= spread_bits(c) << a;
        }
        keys[i] = (code << 32) | static_cast<std::uint64_t>(static_cast<std::uint32_t>(i));
    }
    std::sort(keys.begin(), keys.end());
    order.resize(static_cast<std::size_t>(n));
    for (Index k = 0; k < n; ++k) {
        order[k] = static_cast<Index>(keys[k] & 0xffffffffu);
    }
}

std::vector<Index> inverse_permutation(std::span<const Index> order) {
    std::vector<Index> position(order.size(), Index{-1});
    for (std::size_t k = 0; k < order.size(); ++k) {
        const Index old_index = order[k];
        if (old_index < 0 || static_cast<std::size_t>(old_index) >= order.size() ||
            position[static_cast<std::size_t>(old_index)] >= 0) {
            std::ostringstream s;
            s << "inverse_permutation: entry " << k << " = " << old_index
              << " is out of range or repeated; not a permutation of 0.." << order.size() - 1;
            throw SimulationError(s.str());
        }
        position[static_cast<std::size_t>(old_index)] = static_cast<Index>(k);
    }
    return position;
}

void brute_force_neighbours(std::span<const Vec> targets, std::span<const Vec> sources,
                            double radius, bool exclude_self, NeighbourList& out) {
    const double r2 = radius * radius;
    const Index n_targets = static_cast<Index>(targets.size());
    const Index n_sources = static_cast<Index>(sources.size());
    out.offsets.assign(static_cast<std::size_t>(n_targets) + 1, 0);
    out.indices.clear();
    for (Index i = 0; i < n_targets; ++i) {
        for (Index j = 0; j < n_sources; ++j) {
            if (squared_distance(sources[j], targets[i]) < r2 && !(exclude_self && i == j)) {
                out.indices.push_back(j);
            }
        }
        out.offsets[i + 1] = static_cast<Index>(out.indices.size());
    }
}

} // namespace fsi::core
