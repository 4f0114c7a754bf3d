#pragma once
// What the conformance kit knows of the solid under test: the part every solid case shares
// ([[solid.body]] boxes, [solid.material] density, optional [solid.coupling] wetted box), and
// the band region the kit's ghost requirements ask for:
//
//   band region = body ∩ wetted box ∩ { x : depth(x) <= band_depth },
//   depth(x)    = distance from x to the complement of the body (the union of the boxes).
//
// The depth is exact for any union of axis-aligned boxes: the box coordinates cut the plane
// into a grid of cells, each wholly inside or wholly outside the body, and the depth is the
// distance to the nearest outside cell (a box).

#include "fsi/core/config.hpp"
#include "fsi/core/types.hpp"

#include <optional>
#include <vector>

namespace fsi::conformance {

struct BodyGeometry {
    std::vector<core::Box> boxes;         // [[solid.body]] lower, upper [m]
    double density = 0.0;                 // [solid.material] density [kg/m^3]
    std::optional<core::Box> wetted;      // [solid.coupling] wetted_lower, wetted_upper
    std::vector<core::Box> outside_cells; // cells of the cut grid outside the body

    // Reads the shared keys of `solid` ([solid]); throws core::ConfigError naming the key.
    static BodyGeometry read(const core::ConfigTable& solid);

    // x lies in one of the boxes, `tolerance` [m] beyond its faces allowed.
    bool contains(const core::Vec& x, double tolerance = 0.0) const;
    // Distance from x to the complement of the body (0 outside) [m].
    double depth(const core::Vec& x) const;
    // x in body ∩ wetted box (tolerance [m] on every face) with depth <= band_depth.
    bool in_band(const core::Vec& x, double band_depth, double tolerance) const;
    // Bounding box of body ∩ wetted box.
    core::Box band_bounds() const;
    // Area of body ∩ wetted box, exact (cut grid) [m^2].
    double wetted_area() const;
    // Largest depth over body ∩ wetted box, sampled on a raster of cell size `cell` [m]
    // (depth is 1-Lipschitz: the error is below cell / sqrt(2)).
    double largest_depth(double cell) const;
    // Area of the band region: exact when it is body ∩ wetted box whole, else a raster of
    // cell size `cell` (error about the band's inner perimeter x cell / 2) [m^2].
    double band_area(double band_depth, double cell) const;
    // Perimeter of the union of the boxes (cut grid, exact) [m].
    double perimeter() const;
};

} // namespace fsi::conformance
