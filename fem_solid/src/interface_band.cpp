#include "fsi/fem/interface_band.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fsi::fem {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

bool in_box(const BoxSettings& box, const Vec& X) {
    return (X.array() >= box.lower.array()).all() && (X.array() <= box.upper.array()).all();
}

double distance_to_box(const BoxSettings& box, const Vec& X) {
    const Vec below = (box.lower - X).cwiseMax(0.0);
    const Vec above = (X - box.upper).cwiseMax(0.0);
    return (below + above).norm();
}

// The complement of the body as rectangles: the grid of all box coordinates (extended to
// infinity) has cells wholly inside or outside the body.
std::vector<BoxSettings> outside_cells(const std::vector<BoxSettings>& boxes) {
    std::vector<double> lines[2];
    for (int d = 0; d < 2; ++d) {
        lines[d].push_back(-kInfinity);
        for (const BoxSettings& b : boxes) {
            lines[d].push_back(b.lower[d]);
            lines[d].push_back(b.upper[d]);
        }
        lines[d].push_back(kInfinity);
        std::sort(lines[d].begin(), lines[d].end());
        lines[d].erase(std::unique(lines[d].begin(), lines[d].end()), lines[d].end());
    }
    std::vector<BoxSettings> outside;
    for (std::size_t i = 0; i + 1 < lines[0].size(); ++i) {
        for (std::size_t j = 0; j + 1 < lines[1].size(); ++j) {
            const BoxSettings cell{Vec(lines[0][i], lines[1][j]),
                                   Vec(lines[0][i + 1], lines[1][j + 1])};
            auto mid = [](double a, double b) {
                return std::isinf(a) ? b - 1.0 : std::isinf(b) ? a + 1.0 : 0.5 * (a + b);
            };
            const Vec centre(mid(cell.lower[0], cell.upper[0]), mid(cell.lower[1], cell.upper[1]));
            if (std::none_of(boxes.begin(), boxes.end(),
                             [&](const BoxSettings& b) { return in_box(b, centre); })) {
                outside.push_back(cell);
            }
        }
    }
    return outside;
}

struct Accumulator {
    double area = 0.0;
    Vec moment = Vec::Zero();        // int X dA
    std::vector<BoxSettings> leaves; // the parts of the band, for quadratures
};

// Area and first moment of rect ∩ {depth <= band_depth}, rect inside the body.
void integrate_band(const std::vector<BoxSettings>& outside, const BoxSettings& rect,
                    double band_depth, int level, Accumulator& sum) {
    const Vec centre = 0.5 * (rect.lower + rect.upper);
    const double radius = 0.5 * (rect.upper - rect.lower).norm();
    double depth = kInfinity;
    for (const BoxSettings& cell : outside) {
        depth = std::min(depth, distance_to_box(cell, centre));
    }
    const double area = (rect.upper - rect.lower).prod();
    if (depth + radius <= band_depth || (level == 0 && depth <= band_depth)) {
        sum.area += area;
        sum.moment += area * centre;
        sum.leaves.push_back(rect);
        return;
    }
    if (depth - radius > band_depth || level == 0) {
        return;
    }
    for (int q = 0; q < 4; ++q) {
        BoxSettings part = rect;
        for (int d = 0; d < 2; ++d) {
            ((q >> d) & 1 ? part.lower[d] : part.upper[d]) = centre[d];
        }
        integrate_band(outside, part, band_depth, level - 1, sum);
    }
}

} // namespace

double depth_in_body(const std::vector<BoxSettings>& boxes, const Vec& X) {
    double depth = kInfinity;
    for (const BoxSettings& cell : outside_cells(boxes)) {
        depth = std::min(depth, distance_to_box(cell, X));
    }
    return depth;
}

namespace {

// 2 x 2 Gauss points of `leaf` split at the element lines of `box` (element_size > 0).
void add_quadrature(const BoxSettings& box, const BoxSettings& leaf, double element_size,
                    std::vector<std::pair<Vec, double>>& points) {
    std::vector<double> cuts[2];
    for (int d = 0; d < 2; ++d) {
        cuts[d].push_back(leaf.lower[d]);
        const double size = box.upper[d] - box.lower[d];
        const double cells = std::max(1.0, std::round(size / element_size));
        const double h = size / cells;
        for (int k = 1; k < static_cast<int>(cells); ++k) {
            const double line = box.lower[d] + k * h;
            if (line > leaf.lower[d] && line < leaf.upper[d]) {
                cuts[d].push_back(line);
            }
        }
        cuts[d].push_back(leaf.upper[d]);
    }
    const double g = 0.5 / std::sqrt(3.0);
    for (std::size_t i = 0; i + 1 < cuts[0].size(); ++i) {
        for (std::size_t j = 0; j + 1 < cuts[1].size(); ++j) {
            const Vec lo(cuts[0][i], cuts[1][j]), hi(cuts[0][i + 1], cuts[1][j + 1]);
            const Vec centre = 0.5 * (lo + hi), size = hi - lo;
            for (int q = 0; q < 4; ++q) {
                const Vec offset((q & 1 ? g : -g) * size[0], (q & 2 ? g : -g) * size[1]);
                points.emplace_back(centre + offset, 0.25 * size.prod());
            }
        }
    }
}

} // namespace

BandPoints band_points(const std::vector<BoxSettings>& boxes,
                       const std::optional<BoxSettings>& wetted, double spacing, double band_depth,
                       const Vec& lattice_origin, double element_size) {
    const std::vector<BoxSettings> outside = outside_cells(boxes);
    BoxSettings bounds{Vec::Constant(kInfinity), Vec::Constant(-kInfinity)};
    for (const BoxSettings& b : boxes) {
        bounds.lower = bounds.lower.cwiseMin(b.lower);
        bounds.upper = bounds.upper.cwiseMax(b.upper);
    }
    if (wetted) {
        bounds.lower = bounds.lower.cwiseMax(wetted->lower);
        bounds.upper = bounds.upper.cwiseMin(wetted->upper);
    }
    BandPoints points;
    if (!((bounds.upper - bounds.lower).array() >= 0.0).all()) {
        return points;
    }
    const int first[2] = {
        static_cast<int>(std::floor((bounds.lower[0] - lattice_origin[0]) / spacing - 0.5)),
        static_cast<int>(std::floor((bounds.lower[1] - lattice_origin[1]) / spacing - 0.5))};
    const int last[2] = {
        static_cast<int>(std::ceil((bounds.upper[0] - lattice_origin[0]) / spacing + 0.5)),
        static_cast<int>(std::ceil((bounds.upper[1] - lattice_origin[1]) / spacing + 0.5))};
    const double tiny = 1e-12 * spacing * spacing;
    for (int j = first[1]; j <= last[1]; ++j) {
        for (int i = first[0]; i <= last[0]; ++i) {
            const Vec site = lattice_origin + spacing * Vec(i, j);
            const BoxSettings cell{site - Vec::Constant(0.5 * spacing),
                                   site + Vec::Constant(0.5 * spacing)};
            Accumulator sum;
            std::vector<std::pair<Vec, double>> quadrature;
            for (const BoxSettings& box : boxes) {
                sum.leaves.clear();
                BoxSettings part{cell.lower.cwiseMax(box.lower), cell.upper.cwiseMin(box.upper)};
                if (wetted) {
                    part.lower = part.lower.cwiseMax(wetted->lower);
                    part.upper = part.upper.cwiseMin(wetted->upper);
                }
                if (((part.upper - part.lower).array() > 0.0).all()) {
                    integrate_band(outside, part, band_depth, 8, sum);
                }
                if (element_size > 0.0) {
                    for (const BoxSettings& leaf : sum.leaves) {
                        add_quadrature(box, leaf, element_size, quadrature);
                    }
                }
            }
            if (sum.area <= tiny) {
                continue;
            }
            const bool site_in_body = std::any_of(
                boxes.begin(), boxes.end(), [&](const BoxSettings& b) { return in_box(b, site); });
            const bool site_in_band = site_in_body && (!wetted || in_box(*wetted, site)) &&
                                      depth_in_body(boxes, site) <= band_depth;
            points.positions.push_back(site_in_band ? site : Vec(sum.moment / sum.area));
            points.volumes.push_back(sum.area);
            points.centroids.push_back(sum.moment / sum.area);
            points.quadrature.push_back(std::move(quadrature));
        }
    }
    return points;
}

} // namespace fsi::fem
