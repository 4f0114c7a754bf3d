// Check 3 (points): the InterfaceDefinition against the ghost requirements of the Welcome
// (obligations 3 and 4).
#include "fsi/conformance/kit.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace fsi::conformance {
namespace {

using core::Vec;

// Relative slack on the spacing: the points may be placed by sums of the spacing.
constexpr double kSpacingSlack = 1e-9;
// [m] a point may lie this far outside the body (round-off of its placement).
constexpr double kInsideTolerance = 1e-9;
// Relative tolerance of the volume sum when the band is the body whole: the volumes then tile
// the body, and only the round-off of their sum remains.
constexpr double kWholeVolumeTolerance = 1e-9;

std::string point_text(const coupling::InterfaceDescription& points, std::size_t i) {
    std::ostringstream out;
    out << std::setprecision(9) << "point " << points.ids[i] << " at ("
        << points.reference_positions[i][0] << ", " << points.reference_positions[i][1] << ")";
    return out.str();
}

Verdict check_ids_and_volumes(const coupling::InterfaceDescription& points) {
    if (points.size() == 0) {
        return {Status::fail, "points.ids",
                "the InterfaceDefinition holds no points (obligation 3)"};
    }
    std::vector<core::ParticleId> ids = points.ids;
    std::sort(ids.begin(), ids.end());
    if (const auto twin = std::adjacent_find(ids.begin(), ids.end()); twin != ids.end()) {
        return {Status::fail, "points.ids",
                "point id " + std::to_string(*twin) + " appears twice (obligation 3)"};
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!(points.volumes[i] > 0.0) || !std::isfinite(points.volumes[i])) {
            std::ostringstream what;
            what << point_text(points, i) << " has volume " << points.volumes[i]
                 << " m^2, expected finite and > 0 (obligation 3)";
            return {Status::fail, "points.ids", what.str()};
        }
    }
    return {Status::pass, "points.ids",
            std::to_string(points.size()) +
                " points after the Welcome, ids unique, volumes > 0 (obligation 3)"};
}

Verdict check_spacing(const coupling::InterfaceDescription& points, double spacing) {
    const auto& x = points.reference_positions;
    double widest = 0.0;
    std::size_t worst = 0;
    for (std::size_t i = 0; i < x.size() && x.size() > 1; ++i) {
        double nearest = std::numeric_limits<double>::infinity();
        for (std::size_t j = 0; j < x.size(); ++j) {
            if (j != i) {
                nearest = std::min(nearest, (x[i] - x[j]).squaredNorm());
            }
        }
        if (nearest > widest) {
            widest = nearest;
            worst = i;
        }
    }
    widest = std::sqrt(widest);
    std::ostringstream what;
    what << std::setprecision(6);
    if (widest > spacing * (1.0 + kSpacingSlack)) {
        what << "the nearest neighbour of " << point_text(points, worst) << " is " << widest
             << " m away, more than the requested spacing " << spacing << " m (obligation 4)";
        return {Status::fail, "points.spacing", what.str()};
    }
    what << "largest nearest-neighbour distance " << widest << " m <= spacing " << spacing
         << " m (obligation 4)";
    return {Status::pass, "points.spacing", what.str()};
}

Verdict check_inside(const coupling::InterfaceDescription& points, const BodyGeometry& body) {
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!body.contains(points.reference_positions[i], kInsideTolerance)) {
            return {Status::fail, "points.inside",
                    point_text(points, i) + " lies outside the body (the [[solid.body]] boxes, " +
                        "tolerance 1e-9 m) (obligation 4)"};
        }
    }
    return {Status::pass, "points.inside",
            "every point lies inside the body (tolerance 1e-9 m) (obligation 4)"};
}

Verdict check_coverage(const coupling::InterfaceDescription& points, const BodyGeometry& body,
                       double spacing, double band_depth, const Vec& origin) {
    const double reach = spacing * std::sqrt(2.0) / 2.0;
    const double tolerance = 1e-12 * (1.0 + body.band_bounds().upper.cwiseAbs().maxCoeff());
    const core::Box bounds = body.band_bounds();
    const Vec first = ((bounds.lower - origin) / spacing).array().floor();
    const Vec last = ((bounds.upper - origin) / spacing).array().ceil();
    std::size_t sites = 0;
    for (double i = first[0]; i <= last[0]; i += 1.0) {
        for (double j = first[1]; j <= last[1]; j += 1.0) {
            const Vec site = origin + spacing * Vec(i, j);
            if (!body.in_band(site, band_depth, tolerance)) {
                continue;
            }
            ++sites;
            double nearest = std::numeric_limits<double>::infinity();
            for (const Vec& x : points.reference_positions) {
                nearest = std::min(nearest, (x - site).norm());
            }
            if (nearest > reach * (1.0 + kSpacingSlack)) {
                std::ostringstream what;
                what << std::setprecision(9) << "the lattice site (" << site[0] << ", " << site[1]
                     << ") of the band region (depth " << body.depth(site)
                     << " m) has no point within spacing*sqrt(2)/2 = " << reach
                     << " m (nearest: " << nearest << " m) (obligation 4)";
                return {Status::fail, "points.coverage", what.str()};
            }
        }
    }
    std::ostringstream what;
    what << "each of the " << sites << " lattice sites of the band region has a point within "
         << std::setprecision(4) << reach << " m (obligation 4)";
    return {Status::pass, "points.coverage", what.str()};
}

Verdict check_volume(const coupling::InterfaceDescription& points, const BodyGeometry& body,
                     double spacing, double band_depth) {
    double sum = 0.0;
    for (double v : points.volumes) {
        sum += v;
    }
    const double raster = spacing / 32.0;
    const bool whole = body.largest_depth(raster) + raster <= band_depth;
    const double area = body.band_area(band_depth, raster);
    // Whole band: round-off only. Partial band: the solid discretises the band's inner edge
    // at its own resolution, up to the fluid's spacing, along about the body's perimeter.
    const double tolerance = whole ? kWholeVolumeTolerance * area : spacing * body.perimeter();
    std::ostringstream what;
    what << std::setprecision(6) << "the volumes sum to " << sum << " m^2, the band's area is "
         << area << " m^2 (" << (whole ? "the body whole" : "raster estimate") << "; tolerance "
         << (whole ? "1e-9 relative" : "spacing x perimeter") << ")";
    const bool ok = std::abs(sum - area) <= tolerance;
    return {ok ? Status::pass : Status::fail, "points.volume", what.str() + " (obligation 4)"};
}

} // namespace

std::vector<Verdict> check_point_set(const coupling::InterfaceDescription& points,
                                     const BodyGeometry& body, double spacing, double band_depth,
                                     const Vec& lattice_origin) {
    std::vector<Verdict> verdicts{check_ids_and_volumes(points)};
    if (verdicts.front().status == Status::fail) {
        return verdicts;
    }
    verdicts.push_back(check_spacing(points, spacing));
    verdicts.push_back(check_inside(points, body));
    verdicts.push_back(check_coverage(points, body, spacing, band_depth, lattice_origin));
    verdicts.push_back(check_volume(points, body, spacing, band_depth));
    return verdicts;
}

void Kit::check_points() {
    Session session(options_.command, "points");
    try {
        const DrivenRun run = start(session, welcome({1e-3}));
        for (Verdict& v : check_point_set(run.points, body_, options_.spacing, options_.band_depth,
                                          options_.lattice_origin)) {
            add(std::move(v));
        }
    } catch (const CheckFailure& failure) {
        add(Status::fail, "points", failure.what());
    }
}

} // namespace fsi::conformance
