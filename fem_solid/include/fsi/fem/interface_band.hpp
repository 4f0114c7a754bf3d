#pragma once
// Interface sample points of a mesh solid on the fluid's particle lattice (docs/coupling.md §7,
// obligation 4; docs/fem_solid.md §5).
//
// Band region B = body ∩ wetted box ∩ {depth <= band_depth}, the body the union of the
// [[solid.body]] boxes and depth(X) the distance from X to the complement of the body. Each
// lattice site p = lattice_origin + spacing (i, j) owns the cell [p - spacing/2, p +
// spacing/2]^2; a cell that meets B gives one point with the volume |cell ∩ B| [m^2], at p if
// p lies in B, else at the centroid of cell ∩ B. So the volumes sum to |B|. The areas are exact
// where a cell's part of a box lies wholly inside or outside the band (always when the band is
// the whole body); across the band's inner edge they are resolved by bisection down to
// spacing / 2^8 (depth is 1-Lipschitz, so a square of half-diagonal r around a centre of depth
// d0 lies wholly in the band if d0 + r <= band_depth and wholly out if d0 - r > band_depth).

#include "fsi/core/types.hpp"
#include "fsi/fem/fem_settings.hpp"

#include <optional>
#include <utility>
#include <vector>

namespace fsi::fem {

struct BandPoints {
    std::vector<Vec> positions;  // [m] reference configuration
    std::vector<double> volumes; // [m^2]
    std::vector<Vec> centroids;  // [m] of each point's cell ∩ band
    // Per point, a quadrature of its cell ∩ band: (position, weight [m^2]); the band's parts
    // split at the element lines of a mesh of `element_size` (as build_mesh makes it), 2 x 2
    // Gauss points in each part: exact for the integral of any Q1/Q2 shape function.
    std::vector<std::vector<std::pair<Vec, double>>> quadrature;
};

// Distance from X to the complement of the union of (non-overlapping) boxes (0 outside).
double depth_in_body(const std::vector<BoxSettings>& boxes, const Vec& X);

BandPoints band_points(const std::vector<BoxSettings>& boxes,
                       const std::optional<BoxSettings>& wetted, double spacing, double band_depth,
                       const Vec& lattice_origin, double element_size = 0.0);

} // namespace fsi::fem
