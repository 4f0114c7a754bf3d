#include "fsi/core/geometry.hpp"

#include "fsi/core/error.hpp"
#include "fsi/core/neighbour_search.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

namespace fsi::core {

namespace {

using Counts = std::array<std::int64_t, kDim>;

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

// Hard cap on generated points (protects against dx typos such as 1e-9 instead of 1e-3).
constexpr std::int64_t kMaxGeneratedPoints = std::int64_t{1} << 28;

void check_spacing(const char* where, double dx) {
    if (!std::isfinite(dx) || dx <= 0.0) {
        std::ostringstream s;
        s << where << ": particle spacing dx = " << dx << " must be finite and > 0";
        throw ConfigError(s.str());
    }
}

// Number of lattice points across [lower, upper] per axis: round(W / dx), at least 1.
Counts lattice_counts(const char* where, const Vec& lower, const Vec& upper, double dx) {
    check_spacing(where, dx);
    Counts n{};
    std::int64_t total = 1;
    for (int a = 0; a < kDim; ++a) {
        const double cells = (upper[a] - lower[a]) / dx;
        // Relative slack: a width that is dx up to rounding still holds one particle.
        if (!std::isfinite(cells) || cells < 1.0 - 1e-9) {
            std::ostringstream s;
            s << where << ": box " << format_vec(lower) << " - " << format_vec(upper)
              << " is narrower than the particle spacing dx = " << dx << " along axis " << a;
            throw ConfigError(s.str());
        }
        n[a] = std::max<std::int64_t>(1, std::llround(cells));
        total *= n[a];
        if (total > kMaxGeneratedPoints) {
            std::ostringstream s;
            s << where << ": box " << format_vec(lower) << " - " << format_vec(upper)
              << " at dx = " << dx << " would hold more than " << kMaxGeneratedPoints
              << " particles; check dx";
            throw ConfigError(s.str());
        }
    }
    return n;
}

// Calls visit(i) for every integer multi-index with first[a] <= i[a] < last[a], the first
// axis varying fastest.
template <class Visitor>
void for_each_index(const Counts& first, const Counts& last, Visitor&& visit) {
    for (int a = 0; a < kDim; ++a) {
        if (last[a] <= first[a]) {
            return;
        }
    }
    Counts i = first;
    while (true) {
        visit(i);
        int a = 0;
        while (a < kDim) {
            if (++i[a] < last[a]) {
                break;
            }
            i[a] = first[a];
            ++a;
        }
        if (a == kDim) {
            return;
        }
    }
}

Vec lattice_point(const Vec& origin, const Counts& i, double dx) {
    Vec x;
    for (int a = 0; a < kDim; ++a) {
        x[a] = origin[a] + (static_cast<double>(i[a]) + 0.5) * dx;
    }
    return x;
}

// Distance from p to the segment [a, b] (2D).
double distance_to_segment(const Vec& p, const Vec& a, const Vec& b) {
    const Vec ab = b - a;
    const double length2 = ab.squaredNorm();
    const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
    return (p - (a + t * ab)).norm();
}

// Crossing-number point-in-polygon test (2D); points on an edge count as outside.
bool strictly_inside(const Vec& p, std::span<const Vec> polygon, double edge_tolerance) {
    bool inside = false;
    const std::size_t n = polygon.size();
    for (std::size_t k = 0, prev = n - 1; k < n; prev = k++) {
        const Vec& a = polygon[prev];
        const Vec& b = polygon[k];
        if (distance_to_segment(p, a, b) <= edge_tolerance) {
            return false;
        }
        if ((a[1] > p[1]) != (b[1] > p[1])) {
            const double x_cross = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if (p[0] < x_cross) {
                inside = !inside;
            }
        }
    }
    return inside;
}

} // namespace

std::vector<Vec> fill_box(const Vec& lower, const Vec& upper, double dx) {
    const Counts n = lattice_counts("fill_box", lower, upper, dx);
    std::int64_t total = 1;
    for (int a = 0; a < kDim; ++a) {
        total *= n[a];
    }
    std::vector<Vec> points;
    points.reserve(static_cast<std::size_t>(total));
    for_each_index(Counts{}, n,
                   [&](const Counts& i) { points.push_back(lattice_point(lower, i, dx)); });
    return points;
}

std::vector<Vec> fill_polygon(std::span<const Vec> vertices, double dx, const Vec& anchor) {
    if constexpr (kDim != 2) {
        throw ConfigError("fill_polygon: polygons are 2D only (this build has FSI_DIM = 3)");
    }
    check_spacing("fill_polygon", dx);
    if (vertices.size() < 3) {
        std::ostringstream s;
        s << "fill_polygon: a polygon needs at least 3 vertices, got " << vertices.size();
        throw ConfigError(s.str());
    }
    Vec lo = vertices[0];
    Vec hi = vertices[0];
    for (std::size_t k = 0; k < vertices.size(); ++k) {
        if (!vertices[k].allFinite()) {
            std::ostringstream s;
            s << "fill_polygon: vertex " << k << " " << format_vec(vertices[k]) << " is not finite";
            throw ConfigError(s.str());
        }
        lo = lo.cwiseMin(vertices[k]);
        hi = hi.cwiseMax(vertices[k]);
    }
    // Lattice indices whose cell centre anchor + (i + 1/2) dx may fall in the bounding box.
    Counts first{};
    Counts last{};
    std::int64_t total = 1;
    for (int a = 0; a < kDim; ++a) {
        first[a] = static_cast<std::int64_t>(std::floor((lo[a] - anchor[a]) / dx - 0.5));
        last[a] = static_cast<std::int64_t>(std::ceil((hi[a] - anchor[a]) / dx - 0.5)) + 1;
        total *= std::max<std::int64_t>(0, last[a] - first[a]);
        if (total > kMaxGeneratedPoints) {
            std::ostringstream s;
            s << "fill_polygon: bounding box " << format_vec(lo) << " - " << format_vec(hi)
              << " at dx = " << dx << " would hold more than " << kMaxGeneratedPoints
              << " particles; check dx";
            throw ConfigError(s.str());
        }
    }
    const double edge_tolerance = 1e-9 * dx;
    std::vector<Vec> points;
    for_each_index(first, last, [&](const Counts& i) {
        const Vec x = lattice_point(anchor, i, dx);
        if (strictly_inside(x, vertices, edge_tolerance)) {
            points.push_back(x);
        }
    });
    return points;
}

std::vector<Vec> tank_wall_layers(const Vec& inner_lower, const Vec& inner_upper, double dx,
                                  int layers, bool closed_top) {
    if (layers < 1) {
        std::ostringstream s;
        s << "tank_wall_layers: number of wall layers " << layers << " must be >= 1";
        throw ConfigError(s.str());
    }
    const Counts n = lattice_counts("tank_wall_layers", inner_lower, inner_upper, dx);
    Counts first{};
    Counts last{};
    for (int a = 0; a < kDim; ++a) {
        first[a] = -layers;
        last[a] = n[a] + layers;
    }
    // No layers above the tank unless it is closed.
    if (!closed_top) {
        last[kVertical] = n[kVertical];
    }
    std::vector<Vec> points;
    for_each_index(first, last, [&](const Counts& i) {
        bool interior = true;
        for (int a = 0; a < kDim; ++a) {
            interior = interior && i[a] >= 0 && i[a] < n[a];
        }
        if (!interior) {
            points.push_back(lattice_point(inner_lower, i, dx));
        }
    });
    return points;
}

std::vector<Vec> remove_overlapping(std::span<const Vec> points, std::span<const Vec> other,
                                    double tolerance) {
    if (!std::isfinite(tolerance) || tolerance < 0.0) {
        std::ostringstream s;
        s << "remove_overlapping: tolerance " << tolerance << " must be finite and >= 0";
        throw ConfigError(s.str());
    }
    if (points.empty() || other.empty() || tolerance == 0.0) {
        return {points.begin(), points.end()};
    }
    Box domain;
    domain.lower = points[0];
    domain.upper = points[0];
    for (const auto set : {points, other}) {
        for (std::size_t k = 0; k < set.size(); ++k) {
            if (!set[k].allFinite()) {
                std::ostringstream s;
                s << "remove_overlapping: point " << k << " " << format_vec(set[k])
                  << " is not finite";
                throw ConfigError(s.str());
            }
            domain.lower = domain.lower.cwiseMin(set[k]);
            domain.upper = domain.upper.cwiseMax(set[k]);
        }
    }
    domain.lower.array() -= tolerance;
    domain.upper.array() += tolerance;
    // Cells no smaller than the tolerance, and few enough for memory.
    constexpr double kMaxCellsPerAxis = kDim == 2 ? 4096.0 : 256.0;
    const double extent = (domain.upper - domain.lower).maxCoeff();
    const double cell_size = std::max(tolerance, extent / kMaxCellsPerAxis);
    CellList cells(domain, cell_size);
    cells.build(other);
    NeighbourList near;
    cells.query(points, tolerance, false, near);
    std::vector<Vec> kept;
    kept.reserve(points.size());
    for (std::size_t k = 0; k < points.size(); ++k) {
        if (near.count(static_cast<Index>(k)) == 0) {
            kept.push_back(points[k]);
        }
    }
    return kept;
}

std::vector<Index> select_in_box(std::span<const Vec> points, const Vec& lower, const Vec& upper) {
    Box box;
    box.lower = lower;
    box.upper = upper;
    std::vector<Index> selected;
    for (std::size_t k = 0; k < points.size(); ++k) {
        if (box.contains(points[k])) {
            selected.push_back(static_cast<Index>(k));
        }
    }
    return selected;
}

} // namespace fsi::core
