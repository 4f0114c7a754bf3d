#include "fsi/conformance/body_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fsi::conformance {
namespace {

using core::Box;
using core::Vec;

double distance_to_box(const Vec& x, const Box& box) {
    const Vec below = (box.lower - x).cwiseMax(0.0);
    const Vec above = (x - box.upper).cwiseMax(0.0);
    return (below + above).norm();
}

// Sorted distinct coordinates of axis d of the boxes, plus a frame far outside them.
std::vector<double> cuts(const std::vector<Box>& boxes, int d, bool frame) {
    std::vector<double> c;
    for (const Box& b : boxes) {
        c.push_back(b.lower[d]);
        c.push_back(b.upper[d]);
    }
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
    if (frame && !c.empty()) {
        const double span = c.back() - c.front() + 1.0;
        c.insert(c.begin(), c.front() - 10.0 * span);
        c.push_back(c.back() + 10.0 * span);
    }
    return c;
}

// Calls visit(cell, inside_body) for every cell of the grid cut by `boxes` (and `extra`).
template <typename Visit>
void for_each_cell(const std::vector<Box>& body, const std::vector<Box>& extra, bool frame,
                   Visit&& visit) {
    static_assert(core::kDim == 2, "the conformance kit is two-dimensional");
    std::vector<Box> all = body;
    all.insert(all.end(), extra.begin(), extra.end());
    const std::vector<double> xs = cuts(all, 0, frame);
    const std::vector<double> ys = cuts(all, 1, frame);
    for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
        for (std::size_t j = 0; j + 1 < ys.size(); ++j) {
            Box cell;
            cell.lower = Vec(xs[i], ys[j]);
            cell.upper = Vec(xs[i + 1], ys[j + 1]);
            const Vec centre = 0.5 * (cell.lower + cell.upper);
            const bool inside = std::any_of(body.begin(), body.end(),
                                            [&](const Box& b) { return b.contains(centre); });
            visit(cell, inside);
        }
    }
}

} // namespace

BodyGeometry BodyGeometry::read(const core::ConfigTable& solid) {
    BodyGeometry g;
    for (const core::ConfigTable& body : solid.tables("body")) {
        Box box;
        box.lower = body.vector("lower");
        box.upper = body.vector("upper");
        if ((box.upper - box.lower).minCoeff() <= 0.0) {
            body.fail("upper", "must exceed lower in every component");
        }
        g.boxes.push_back(box);
    }
    if (g.boxes.empty()) {
        solid.fail("body", "the conformance kit needs at least one [[solid.body]] box");
    }
    g.density = solid.table("material").number("density", core::positive("kg/m^3"));
    if (const auto coupling = solid.optional_table("coupling")) {
        if (coupling->has("wetted_lower") || coupling->has("wetted_upper")) {
            Box box;
            box.lower = coupling->vector("wetted_lower");
            box.upper = coupling->vector("wetted_upper");
            g.wetted = box;
        }
    }
    for_each_cell(g.boxes, {}, true, [&](const Box& cell, bool inside) {
        if (!inside) {
            g.outside_cells.push_back(cell);
        }
    });
    return g;
}

bool BodyGeometry::contains(const Vec& x, double tolerance) const {
    return std::any_of(boxes.begin(), boxes.end(), [&](const Box& b) {
        return (x.array() >= b.lower.array() - tolerance).all() &&
               (x.array() <= b.upper.array() + tolerance).all();
    });
}

double BodyGeometry::depth(const Vec& x) const {
    double d = std::numeric_limits<double>::infinity();
    for (const Box& cell : outside_cells) {
        d = std::min(d, distance_to_box(x, cell));
    }
    return d;
}

bool BodyGeometry::in_band(const Vec& x, double band_depth, double tolerance) const {
    if (!contains(x, tolerance)) {
        return false;
    }
    if (wetted && !((x.array() >= wetted->lower.array() - tolerance).all() &&
                    (x.array() <= wetted->upper.array() + tolerance).all())) {
        return false;
    }
    return depth(x) <= band_depth + tolerance;
}

Box BodyGeometry::band_bounds() const {
    Box bounds = boxes.front();
    for (const Box& b : boxes) {
        bounds.lower = bounds.lower.cwiseMin(b.lower);
        bounds.upper = bounds.upper.cwiseMax(b.upper);
    }
    if (wetted) {
        bounds.lower = bounds.lower.cwiseMax(wetted->lower);
        bounds.upper = bounds.upper.cwiseMin(wetted->upper);
    }
    return bounds;
}

double BodyGeometry::wetted_area() const {
    std::vector<Box> extra;
    if (wetted) {
        extra.push_back(*wetted);
    }
    double area = 0.0;
    for_each_cell(boxes, extra, false, [&](const Box& cell, bool inside) {
        const Vec centre = 0.5 * (cell.lower + cell.upper);
        if (inside && (!wetted || wetted->contains(centre))) {
            area += (cell.upper - cell.lower).prod();
        }
    });
    return area;
}

double BodyGeometry::largest_depth(double cell) const {
    const Box bounds = band_bounds();
    const Vec extent = bounds.upper - bounds.lower;
    const int nx = std::max(1, static_cast<int>(std::ceil(extent[0] / cell)));
    const int ny = std::max(1, static_cast<int>(std::ceil(extent[1] / cell)));
    double largest = 0.0;
    for (int i = 0; i < nx; ++i) {
        for (int j = 0; j < ny; ++j) {
            const Vec x =
                bounds.lower + Vec((i + 0.5) * extent[0] / nx, (j + 0.5) * extent[1] / ny);
            if (in_band(x, std::numeric_limits<double>::infinity(), 0.0)) {
                largest = std::max(largest, depth(x));
            }
        }
    }
    return largest;
}

double BodyGeometry::band_area(double band_depth, double cell) const {
    if (largest_depth(cell) + cell <= band_depth) {
        return wetted_area(); // the band is body ∩ wetted box whole
    }
    const Box bounds = band_bounds();
    const Vec extent = bounds.upper - bounds.lower;
    const int nx = std::max(1, static_cast<int>(std::ceil(extent[0] / cell)));
    const int ny = std::max(1, static_cast<int>(std::ceil(extent[1] / cell)));
    const double cell_area = extent[0] / nx * extent[1] / ny;
    double area = 0.0;
    for (int i = 0; i < nx; ++i) {
        for (int j = 0; j < ny; ++j) {
            const Vec x =
                bounds.lower + Vec((i + 0.5) * extent[0] / nx, (j + 0.5) * extent[1] / ny);
            if (in_band(x, band_depth, 0.0)) {
                area += cell_area;
            }
        }
    }
    return area;
}

double BodyGeometry::perimeter() const {
    // Every edge of an inside cell that borders an outside cell (or the frame).
    double length = 0.0;
    for_each_cell(boxes, {}, true, [&](const Box& cell, bool inside) {
        if (!inside) {
            return;
        }
        const Vec size = cell.upper - cell.lower;
        const Vec centre = 0.5 * (cell.lower + cell.upper);
        for (int d = 0; d < core::kDim; ++d) {
            for (double side : {-1.0, 1.0}) {
                Vec probe = centre;
                probe[d] += side * (0.5 * size[d] + 1e-12 * (1.0 + std::abs(centre[d])));
                if (!contains(probe)) {
                    length += size[1 - d];
                }
            }
        }
    });
    return length;
}

} // namespace fsi::conformance
