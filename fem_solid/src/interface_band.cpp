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
    Vec moment = Vec::Zero(); // int X dA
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

BandPoints band_points(const std::vector<BoxSettings>& boxes,
                       const std::optional<BoxSettings>& wetted, double spacing, double band_depth,
                       const Vec& lattice_origin) {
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
            for (const BoxSettings& box : boxes) {
                BoxSettings part{cell.lower.cwiseMax(box.lower), cell.upper.cwiseMin(box.upper)};
                if (wetted) {
                    part.lower = part.lower.cwiseMax(wetted->lower);
                    part.upper = part.upper.cwiseMin(wetted->upper);
                }
                if (((part.upper - part.lower).array() > 0.0).all()) {
                    integrate_band(outside, part, band_depth, 8, sum);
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
        }
    }
    return points;
}

} // namespace fsi::fem
